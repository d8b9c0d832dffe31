"""`simgen render --scenario NAME`: render a labelled dataset (the toolkit's main job)."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("render", help="render a labelled pedestrian dataset from a scenario (scenes/*.yaml)")
    p.add_argument("--scenario", required=True, help="scenario name (rom, circle, c01) or a YAML file")
    p.add_argument("--out", help="output directory (default: out/<scenario>-seed<seed>)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario value, e.g. --set render.width=640 (repeatable)",
    )
    p.add_argument("--workers", type=int, default=0, help="worker processes (default: one per CPU core)")
    p.add_argument("--shard", help="render only the shards s with s %% N == i, given as i/N (cluster jobs)")
    p.add_argument("--backend", choices=["local", "ray"], default="local", help="where the jobs run")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import os

    from simgen.generate.job import ShardSlice, run_render
    from simgen.scene.scenario_config import load_scenario

    cfg = load_scenario(args.scenario, args.overrides)
    out = Path(args.out) if args.out else Path("out") / f"{cfg.name}-seed{args.seed}"
    workers = args.workers or min(os.cpu_count() or 1, cfg.shards)
    shard_slice = ShardSlice.parse(args.shard) if args.shard else None
    summary = run_render(
        cfg, args.seed, out, workers=workers, shard_slice=shard_slice, backend=args.backend, quiet=args.quiet
    )
    fps = summary["person_frames"] / summary["seconds"] if summary["seconds"] > 0 and summary["shards_rendered"] else 0
    print(f"simgen render: {cfg.name} (seed {args.seed}) -> {summary['out']}")
    print(
        f"  {summary['shards_done']}/{summary['shards_total']} shards, {summary['frames']} frames, "
        f"{summary['person_frames']} person-frames; rendered {summary['shards_rendered']} shards in "
        f"{summary['seconds']:.1f} s ({fps:.1f} person-frames/s) with {summary['backend']} "
        f"[{summary['gl_renderer']}]"
    )
    if summary["manifest"]:
        print(f"  manifest: {summary['manifest']}")
        print(
            f"  next: simgen validate {summary['out']}  |  simgen show {summary['out']} --index 0 --out frame.png"
            f"  |  simgen stats {summary['out']} --out {summary['out']}/stats"
        )
    else:
        print(
            "  manifest not written yet: other shards of this job are still missing (run the remaining --shard "
            "slices, or the same command again to resume)"
        )
    return 0
