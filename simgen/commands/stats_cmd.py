"""`simgen stats DATASET [DATASET ...] --out DIR`: statistics, plots and a report for datasets."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "stats",
        help="dataset statistics: report.md/html, stats.json and plots for PedRec and real datasets",
        description=(
            "Each DATASET is [NAME=][KIND:]PATH with KIND one of pedrec, coco, mebow, real_persons, h36m, tud "
            "(guessed when absent: a directory with manifest.json is PedRec; a JSON file is COCO keypoints, "
            "a MEBOW orientation file or a persons.json list). Two or more datasets add comparison figures."
        ),
    )
    p.add_argument("datasets", nargs="+", metavar="DATASET", help="dataset to describe, [NAME=][KIND:]PATH")
    p.add_argument("--out", required=True, help="output directory (created)")
    p.add_argument("--thumbnails", type=int, default=16, help="random samples in the thumbnail grid (0: none)")
    p.add_argument("--seed", type=int, default=0, help="seed of the thumbnail choice")
    p.add_argument("--coco-images", default=None, help="image folder of COCO/MEBOW datasets (default: JSON folder)")
    p.add_argument("--mebow-coco", default=None, help="COCO keypoints JSON that a MEBOW orientation file labels")
    p.add_argument("--h36m-split", default="train", help="split of an H36M root folder (h36m_<split>.npz)")
    p.add_argument("--h36m-fps", type=int, default=10, help="fps folder of an H36M root folder (fps<F>)")
    p.add_argument("--h36m-subsample", type=int, default=1, help="keep every n-th H36M entry")
    p.add_argument("--tud-split", default="test", help="TUD split: train, validate or test")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from simgen.stats.labels import OpenOptions
    from simgen.stats.report import run_stats

    if args.thumbnails < 0:
        raise ValueError(f"--thumbnails must be >= 0, got {args.thumbnails}")
    result = run_stats(
        args.datasets,
        args.out,
        thumbnails=args.thumbnails,
        seed=args.seed,
        options=OpenOptions(
            coco_images=args.coco_images,
            mebow_coco=args.mebow_coco,
            h36m_split=args.h36m_split,
            h36m_fps=args.h36m_fps,
            h36m_subsample=args.h36m_subsample,
            tud_split=args.tud_split,
        ),
    )
    for name, s in result["datasets"].items():
        print(f"{name}: n={s['n']:,} b2d_mean={s['b2d_mean']} body_phi_entropy={s['body_phi_entropy']}")
    print(f"wrote {args.out}/report.md, report.html, stats.json ({result['timing_s']['total']:.2f} s)")
    return 0
