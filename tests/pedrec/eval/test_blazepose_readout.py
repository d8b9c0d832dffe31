"""Off-the-shelf BlazePose (builtin:blazepose) as a predictor: a real pose read-out, scored like a checkpoint."""

from __future__ import annotations

import numpy as np
import pytest

from pedrec.eval.inference import load_predictor
from pedrec.eval.sim2real import sim2real_check


@pytest.mark.slow
def test_blazepose_readout_scores_real_photographs(shared_data, tmp_path):
    predictor, extra = load_predictor("builtin:blazepose")
    assert extra == {} and predictor.input_size == (256, 256) and predictor.orientation_frame == "allocentric"
    raw = predictor(np.zeros((2, 3, 256, 256), np.float32))
    assert raw["joints_2d"].shape == (2, 26, 2) and raw["joints_3d"].shape == (2, 26, 3)
    assert raw["orientation"].shape == (2, 2, 2) and ((raw["orientation"] >= 0) & (raw["orientation"] <= 1)).all()
    r = sim2real_check(predictor, shared_data, tmp_path / "s2r", flip_test=False, batch_size=16)
    # a pose network trained on real photographs: far above the random-init ladder's 0.15 AP and its ~70 deg
    assert r["real_2d_ap"] > 0.5 and r["real_pck02"] > 0.7
    assert r["real_body_phi_n"] == 49 and r["real_body_phi_mae"] < 60.0
    assert (tmp_path / "s2r" / "real_persons_orientation.png").is_file()
