"""`simgen show DIR --index N --out x.png`: draw one frame with its persons' skeletons, boxes and orientations."""

from __future__ import annotations

import argparse

MAX_SCALE = 16.0  # a larger drawing than 16x the frame is a typo, not a wish (and would not fit in memory)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "show",
        help="draw the frame of a record with skeletons, boxes and body/head orientation arrows",
        description="Draw the frame that record N belongs to, with every person in it: limbs and joints "
        "(hidden joints hollow and dimmed), visible box (solid), full box (dashed), body and head orientation "
        "arrows (3D arrows projected through K), track id and action.",
    )
    p.add_argument("dataset", help="dataset directory (with manifest.json and shards/)")
    p.add_argument("--index", type=int, required=True, help="record (person-frame) index")
    p.add_argument("--out", required=True, help="output image (.png, or .jpg)")
    p.add_argument("--scale", type=float, default=1.0, help="resize the frame by this factor before drawing")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from simgen.show import show

    if not 0 < args.scale <= MAX_SCALE:
        raise ValueError(f"--scale must be in (0, {MAX_SCALE:g}], got {args.scale}")
    path = show(args.dataset, args.index, args.out, scale=args.scale)
    print(f"wrote {path}")
    return 0
