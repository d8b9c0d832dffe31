"""Does a checkpoint know anything about body orientation on the real persons, whatever its read-out?

For the labelled development persons of ../shared/data/real_persons it prints, as one JSON line, the mean softmax
mass of the body phi bins within 45 deg of the label, within 45 deg of the opposite direction and on the two sides
(a flat distribution gives 0.25 / 0.25 / 0.5), and the MAE, Acc(45) and errors > 90 deg of two read-outs: the
model's own (circular expectation) and the arg-max bin. Plain crops, no flip test.

    python experiments/phi_mass.py runs/ladder/d/last.pt [--data ../shared/data]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def main(argv: list[str] | None = None) -> int:
    import torch

    from pedrec.codecs import decode_orientation
    from pedrec.dataset.kinds import open_kind
    from pedrec.dataset.real_persons import read_phi_labels
    from pedrec.eval.inference import crop_box, load_predictor
    from pedrec.geometry import angular_error

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoint")
    ap.add_argument("--data", type=Path, default=Path("../shared/data"))
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    predictor, _ = load_predictor(args.checkpoint)
    labels = read_phi_labels(args.data / "real_persons" / "body_phi_dev.json")
    real = open_kind("real_persons", args.data / "real_persons" / "persons.json")
    crops, y = [], []
    for i in range(len(real)):
        s = real[i]
        if s.key in labels:
            crops.append(crop_box(s.load_image(), s.bbox, predictor.input_size)[0])
            y.append(labels[s.key])
    with torch.no_grad():
        out = predictor.model(torch.from_numpy(np.stack(crops).astype(np.float32)))
    p = torch.softmax(out.body_phi_logits.float(), -1).numpy()
    centres = (np.arange(p.shape[1]) + 0.5) * 360.0 / p.shape[1]
    y = np.asarray(y, dtype=np.float64)
    near = np.array([p[i][angular_error(centres, y[i]) <= 45].sum() for i in range(len(y))])
    opposite = np.array([p[i][angular_error(centres, y[i] + 180) <= 45].sum() for i in range(len(y))])
    result = {"checkpoint": str(args.checkpoint), "persons": len(y), "mass_near_label": float(near.mean()),
              "mass_opposite": float(opposite.mean()), "mass_sides": float(1 - near.mean() - opposite.mean())}
    expectation = decode_orientation(out.orientation.double().numpy())[:, 0, 1]  # [theta/180, phi/360] -> degrees
    for name, phi in (("expectation", expectation), ("argmax", centres[p.argmax(1)])):
        e = angular_error(phi, y)
        result[name] = {"mae": float(e.mean()), "acc45": float((e <= 45).mean()), "gross90": int((e > 90).sum())}
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
