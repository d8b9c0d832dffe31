"""`pedrec sim2real --checkpoint CKPT --data DATA_DIR --out DIR`: how a checkpoint does on real photographs.

DATA_DIR is the shared/data folder (coco_sample/, real_persons/). Writes sim2real.json (2D OKS AP and PCK@0.2 on
the real persons with keypoints; body phi Acc(22.5), Acc(45), MAE and errors > 90 deg against the orientation
labels, beside constant guesses; every person's prediction), real_persons_orientation.md (the per-person table)
and real_persons_orientation.png (the contact sheet, label and error under each labelled person).
"""

from __future__ import annotations

import argparse

from pedrec.atomic import check_output_dir
from pedrec.commands.predictor_options import add_predictor_options, check_predictor_options, load_args_predictor


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("sim2real", help="score a checkpoint on real photographs (2D, body orientation)")
    add_predictor_options(p)
    p.add_argument("--data", required=True, metavar="DATA_DIR",
                   help="the shared data folder (with coco_sample/ and real_persons/)")
    p.add_argument("--labels", metavar="FILE", default=None,
                   help="body-phi labels by person id (default: DATA_DIR/real_persons/body_phi_dev.json if present)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pedrec.dataset.real_persons import read_phi_labels
    from pedrec.eval.sim2real import sim2real_check, sim2real_files

    check_predictor_options(args)
    check_output_dir(args.out, "sim-to-real folder")
    sim2real_files(args.data)  # inputs checked before the model is loaded
    if args.labels is not None:
        read_phi_labels(args.labels)
    r = sim2real_check(load_args_predictor(args), args.data, args.out, flip_test=args.flip_test,
                       batch_size=args.batch_size, labels_file=args.labels)
    print(f"real 2D: OKS AP {r['real_2d_ap']:.3f}, PCK@0.2 {100 * r['real_pck02']:.1f} % "
          f"({r['n_coco_sample']} + {r['n_real_persons']} persons)")
    if r.get("real_body_phi_n"):
        g = r["constant_guesses"]["270"]
        acc, acc45, mae = 100 * r["real_body_phi_acc22_5"], 100 * r["real_body_phi_acc45"], r["real_body_phi_mae"]
        print(f"real body phi ({r['real_body_phi_n']} labelled persons): Acc(22.5) {acc:.1f} %, Acc(45) {acc45:.1f} %, "
              f"MAE {mae:.1f} deg, "
              f"{r['real_body_phi_gross90']} errors > 90 deg (constant 270: {100 * g['acc22_5']:.1f} / "
              f"{100 * g['acc45']:.1f} % / {g['mae']:.1f} deg / {g['gross']})")
    print(f"wrote {args.out}/sim2real.json, real_persons_orientation.md, {r['contact_sheet']}")
    return 0
