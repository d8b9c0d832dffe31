"""How much of a model's body phi error is the viewing-ray angle a crop cannot show.

Reads a `pedrec eval` predictions.npz of sim data (GT hip positions known) and prints JSON: the correlation of
the signed camera-frame phi error with the ray azimuth through the hip, and the median error as scored and
after reading the predictions as ray-relative (allocentric) angles (turned back through the GT hip).
    python experiments/ray_error.py runs/sim_to_sim_cpu_c2/eval_c01/predictions.npz
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from pedrec.geometry import allocentric_to_camera_phi, angular_error, ray_azimuth, wrap_degrees


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("predictions", help="predictions.npz written by pedrec eval")
    args = ap.parse_args(argv)
    d = np.load(args.predictions)
    ok = d["gt_has_body_phi"] & d["gt_position_known"]
    pred, gt, pos = d["pred_body"][ok, 1], d["gt_body"][ok, 1], d["gt_position"][ok]
    signed = wrap_degrees(pred - gt + 180.0) - 180.0
    ray = ray_azimuth(pos) - 90.0
    near = np.abs(signed) < 60  # leave front/back flips out of the correlation
    as_allo = angular_error(allocentric_to_camera_phi(pred, pos), gt)
    out = {
        "n": int(ok.sum()),
        "ray_azimuth_p5_p95_deg": np.percentile(ray, [5, 95]).round(1).tolist(),
        "corr_signed_error_vs_ray": round(float(np.corrcoef(signed[near], ray[near])[0, 1]), 3),
        "median_error_deg": round(float(np.median(np.abs(signed))), 1),
        "median_error_read_as_allocentric_deg": round(float(np.median(as_allo)), 1),
        "acc22_5": round(float(np.mean(np.abs(signed) < 22.5)), 4),
        "acc22_5_read_as_allocentric": round(float(np.mean(as_allo < 22.5)), 4),
        "acc45_read_as_allocentric": round(float(np.mean(as_allo < 45.0)), 4),
        "mae_read_as_allocentric": round(float(np.mean(as_allo)), 2),
    }
    hk = d["gt_has_head_phi"] & d["gt_position_known"]
    head = angular_error(allocentric_to_camera_phi(d["pred_head"][hk, 1], d["gt_position"][hk]), d["gt_head"][hk, 1])
    out["head_acc22_5_read_as_allocentric"] = round(float(np.mean(head < 22.5)), 4)
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
