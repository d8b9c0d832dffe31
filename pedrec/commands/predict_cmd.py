"""`pedrec predict INPUT --checkpoint CKPT [--boxes BOXES.json | --detector module:function] --out DIR`."""

from __future__ import annotations

import argparse

from pedrec.cli_common import CliError
from pedrec.commands.predictor_options import add_predictor_options, check_predictor_options, load_args_predictor


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("predict", help="predict persons in an image, a folder of images or a video")
    p.add_argument("input", help="an image, a folder of images or a video file")
    add_predictor_options(p)
    p.add_argument("--boxes", metavar="JSON", help="person boxes: COCO detection results, a COCO annotation file "
                   "or a persons.json")
    p.add_argument("--detector", metavar="MODULE:FUNCTION", help="detector hook: function(rgb image) -> "
                   "[[x, y, w, h(, score)], ...]")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--threshold", type=float, default=0.5, help="draw joints with visibility >= this (default 0.5)")
    p.add_argument("--no-draw", action="store_true", help="write JSON only")
    p.add_argument("--fovy", type=float, default=None, metavar="DEG",
                   help="the camera's vertical field of view; turns an allocentric checkpoint's phi into the camera "
                        "frame (default 55)")
    p.add_argument("--by-id", metavar="FILE", default=None,
                   help="also write {id: {body_phi, head_phi, body_phi_confidence}} of every box with an 'id' in the "
                        "boxes file (a persons.json), phi relative to the viewing ray (what a crop shows), degrees")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pedrec.predict import DEFAULT_FOVY_DEG, load_boxes, load_detector, run_predict

    if (args.boxes is None) == (args.detector is None):
        raise CliError("give exactly one of --boxes JSON or --detector MODULE:FUNCTION")
    check_predictor_options(args)
    boxes = load_boxes(args.boxes) if args.boxes else None
    detector = load_detector(args.detector) if args.detector else None
    if args.fovy is not None and not 1.0 <= args.fovy <= 179.0:
        raise CliError(f"--fovy must be in [1, 179] degrees, got {args.fovy}")
    if not 0.0 <= args.threshold <= 1.0:
        raise CliError(f"--threshold must be in [0, 1], got {args.threshold}")
    s = run_predict(load_args_predictor(args), args.input, args.out, boxes=boxes, detector=detector,
                    flip_test=args.flip_test, batch_size=args.batch_size, draw=not args.no_draw,
                    threshold=args.threshold, fovy_deg=DEFAULT_FOVY_DEG if args.fovy is None else args.fovy,
                    by_id_file=args.by_id)
    pps = s["persons_per_second"]
    print(f"{s['persons']} persons in {s['images']} images: {pps or 0:.1f} persons/s (crop + model), "
          f"{s['wall_persons_per_second'] or 0:.1f} persons/s overall; wrote {args.out}")
    return 0
