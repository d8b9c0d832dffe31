import json

import numpy as np
import pytest

from pedrec.cli import main as pedrec_main
from pedrec.train.lr_find import lr_schedule, suggest_lr


def test_schedule_and_suggestion():
    lrs = lr_schedule(1e-5, 1e-1, 5)
    assert lrs.tolist() == pytest.approx([1e-5, 1e-4, 1e-3, 1e-2, 1e-1])
    # steepest fall between 1e-4 and 1e-3
    assert suggest_lr(lrs.tolist(), [5.0, 4.9, 2.0, 1.9, 8.0]) in (1e-4, 1e-3)
    with pytest.raises(ValueError, match="min_lr < max_lr"):
        lr_schedule(1e-2, 1e-3, 4)


@pytest.mark.slow
def test_lr_find_command_writes_png_and_json(tiny_dataset, tmp_path):
    import yaml

    from .conftest import tiny_config_dict

    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(tiny_config_dict(tiny_dataset, lr_find={"min_lr": 1e-5, "max_lr": 10.0,
                                                                           "steps": 6})))
    out = tmp_path / "lr"
    assert pedrec_main(["lr-find", "--config", str(path), "--out", str(out)]) == 0
    png = (out / "lr_find.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000
    rec = json.loads((out / "lr_find.json").read_text())
    assert 2 <= len(rec["lrs"]) <= 6 and len(rec["losses"]) == len(rec["lrs"]) == len(rec["smoothed"])
    assert np.all(np.diff(rec["lrs"]) > 0) and rec["lrs"][0] == pytest.approx(1e-5)
    assert all(np.isfinite(rec["losses"][:-1]))
