"""Body phi MAE change between pairs of scored runs (street set and real persons), with 95 % paired-bootstrap intervals.

Each run folder needs eval_c01/predictions.npz and sim2real/sim2real.json (as the ladder's `score` step writes).
Used for the training-seed spread on docs/results.md (a run against the same rung at another seed) and the rung
steps at a second seed. Prints a line per pair and set, then one JSON line with every figure.

    python experiments/seed_pairs.py runs/ladder/d:runs/ladder_seed/d_seed1 \
        runs/ladder_seed/c_seed1:runs/ladder_seed/d_seed1
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from write_ladder import paired_difference, real_phi_errors, street_phi_errors

from pedrec.dataset.real_persons import read_phi_labels


def _real_errors(run: Path, labels: dict[str, float]):
    path = run / "sim2real" / "sim2real.json"
    return real_phi_errors(json.loads(path.read_text())["persons"], labels) if path.is_file() else None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pairs", nargs="+", help="RUN_A:RUN_B (the change is B minus A)")
    ap.add_argument("--labels", type=Path, default=Path("../shared/data/real_persons/body_phi_dev.json"))
    args = ap.parse_args(argv)
    labels = read_phi_labels(args.labels)
    out = []
    for pair in args.pairs:
        a, sep, b = pair.partition(":")
        if not sep or not a or not b:
            raise SystemExit(f"{pair}: a pair must be RUN_A:RUN_B")
        ra, rb = Path(a), Path(b)
        row: dict = {"a": a, "b": b}
        for name, ea, eb in (("street", street_phi_errors(ra), street_phi_errors(rb)),
                             ("real", _real_errors(ra, labels), _real_errors(rb, labels))):
            if ea is None or eb is None:
                raise SystemExit(f"{pair}: no {name} predictions in both runs (eval_c01/predictions.npz, "
                                 "sim2real/sim2real.json)")
            mean, lo, hi = paired_difference(ea, eb)
            row[name] = {"mae_a": float(ea.mean()), "mae_b": float(eb.mean()), "change": mean, "lo": lo, "hi": hi}
            print(f"{a} -> {b}: {name} MAE {ea.mean():.1f} -> {eb.mean():.1f} ({mean:+.1f} [{lo:+.1f}, {hi:+.1f}])")
        out.append(row)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
