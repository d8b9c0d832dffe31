"""Does body phi read off the network's own 3D pose transfer to real photographs better than its orientation head?

The pose read-out is pedrec.geometry.body_phi_from_joints (perpendicular to the hips' and shoulders' left-right
axis); on the street set's ground-truth joints it is also scored against the exact labels, as a check. Prints one
JSON line: for the street set (SIM-C01 validation renders, camera frame) and the real development persons
(crop-relative labels; their 3D joints are taken as they come out of the network, whose axes differ from the
crop's by at most the ray angle) the MAE, Acc(22.5), Acc(45) and errors > 90 deg of the network's orientation head
("orientation_head": its body phi output) and of the pose read-out ("pose").

    python experiments/phi_from_pose.py runs/ladder/f_longer/last.pt --street out/ladder/c01_val [--flip-test]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def main(argv: list[str] | None = None) -> int:
    import torch

    from pedrec.dataset.kinds import open_kind
    from pedrec.dataset.real_persons import read_phi_labels
    from pedrec.eval.inference import load_predictor, predict_samples, predictor_frame
    from pedrec.eval.labels import LabelCollector
    from pedrec.eval.metrics import orientation_scores
    from pedrec.geometry import body_phi_from_joints

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoint")
    ap.add_argument("--street", type=Path, required=True, help="a pedrec dataset with exact labels (c01_val)")
    ap.add_argument("--data", type=Path, default=Path("../shared/data"))
    ap.add_argument("--flip-test", action="store_true")
    args = ap.parse_args(argv)
    torch.set_num_threads(2)
    predictor, _ = load_predictor(args.checkpoint)
    frame = predictor_frame(predictor)

    street = open_kind("pedrec", args.street)
    coll = LabelCollector(frame)
    sp, _ = predict_samples(predictor, [street[i] for i in range(len(street))], args.flip_test, 64,
                            on_sample=coll)
    gt = coll.result()
    ok = gt.has_body_phi.astype(bool)
    y = gt.body[ok, 1]
    result: dict = {"checkpoint": str(args.checkpoint), "flip_test": args.flip_test,
                    "street_gt_joints_readout": orientation_scores(body_phi_from_joints(gt.joints_3d[ok]), y, 90.0),
                    "street": {"orientation_head": orientation_scores(sp.body[ok, 1], y, 90.0),
                               "pose": orientation_scores(body_phi_from_joints(sp.joints_3d[ok]), y, 90.0)}}

    labels = read_phi_labels(args.data / "real_persons" / "body_phi_dev.json")
    real = open_kind("real_persons", args.data / "real_persons" / "persons.json")
    samples = [real[i] for i in range(len(real)) if real[i].key in labels]
    rp, _ = predict_samples(predictor, samples, args.flip_test, 64, keep_model_phi=True)
    ry = np.array([labels[s.key] for s in samples])
    net_phi = rp.model_phi[:, 0] if rp.model_phi is not None else rp.body[:, 1]
    result["real"] = {"persons": len(samples), "orientation_head": orientation_scores(net_phi, ry, 90.0),
                      "pose": orientation_scores(body_phi_from_joints(rp.joints_3d), ry, 90.0)}
    print(json.dumps(result, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
