"""`pedrec eval --checkpoint CKPT --data SPEC [--flip-test] --out DIR`: metrics.json, report.md, predictions.npz.

``--sim2real DATA_DIR`` (the shared/data folder) adds the real-data 2D numbers (real_2d_ap, real_pck02) and the
orientation contact sheet of the real persons (sim2real.json, real_persons_orientation.png).
"""

from __future__ import annotations

import argparse

from pedrec.atomic import check_output_dir
from pedrec.cli_common import CliError
from pedrec.commands.predictor_options import add_predictor_options, check_predictor_options, load_args_predictor


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("eval", help="evaluate a checkpoint on a dataset (metrics.json, report.md)")
    add_predictor_options(p)
    p.add_argument("--data", metavar="SPEC", help="dataset spec: a PedRec dataset dir, coco:ANN.json[:IMAGES]"
                   "[,mebow=FILE], h36m:ROOT[,split=test], tud:DIR, real_persons:persons.json")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--workers", type=int, default=0, help="threads decoding and cropping the next batch (default 0)")
    p.add_argument("--limit", type=int, default=None, help="evaluate only the first N samples")
    p.add_argument("--sim2real", metavar="DATA_DIR", help="also run the sim-to-real check on DATA_DIR "
                   "(coco_sample/ and real_persons/ of the shared data)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.data is None and args.sim2real is None:
        raise CliError("give --data SPEC and/or --sim2real DATA_DIR")
    if args.limit is not None and args.limit < 1:
        raise CliError(f"--limit must be >= 1, got {args.limit}")
    if args.workers < 0:
        raise CliError(f"--workers must be >= 0, got {args.workers}")
    check_predictor_options(args)
    check_output_dir(args.out, "evaluation folder")
    if args.sim2real is not None:
        from pedrec.eval.sim2real import sim2real_files

        sim2real_files(args.sim2real)  # checked before the --data evaluation runs
    if args.data is not None:
        from pedrec.eval.evaluate import evaluate

        result = evaluate(args.checkpoint, args.data, args.out, flip_test=args.flip_test, batch_size=args.batch_size,
                          bf16=args.bf16, device=args.device, limit=args.limit, progress=not args.no_progress,
                          workers=args.workers)
        m = result.metrics
        shown = ", ".join(f"{k}={m[k]:.4g}" for k in ("mpjpe_mm", "body_phi_mae", "head_phi_mae", "coco_ap", "pck_0_2")
                          if m.get(k) is not None)
        print(f"evaluated {result.info['n']} persons ({result.info['persons_per_second'] or 0:.1f} persons/s): {shown}")
        print(f"wrote {args.out}/metrics.json, report.md, predictions.npz")
    if args.sim2real is not None:
        from pedrec.eval.sim2real import sim2real_check

        r = sim2real_check(load_args_predictor(args), args.sim2real, args.out, flip_test=args.flip_test,
                           batch_size=args.batch_size)
        print(f"sim2real: real_2d_ap={r['real_2d_ap']:.4f} real_pck02={r['real_pck02']:.4f} "
              f"({r['n_coco_sample']} + {r['n_real_persons']} persons); contact sheet {r['contact_sheet']}")
    return 0
