"""Memory over a long render: resident set size (RSS) of one process rendering N frames of a scenario.

Renders `--frames` frames as shards of one episode of `--episode-frames` frames each (new bodies, textures, model
and GL context every episode; a shard writer holds its shard in memory until it closes, so one long shard would
grow by its own images) in one process, and samples the process's RSS every `--every` frames. Flat means the last
samples are no higher than those after the first tenth (what an episode builds is released with it).

Usage: MUJOCO_GL=egl python bench/render_memory.py [--scenario circle] [--frames 200] [--set k=v ...]
Prints one JSON line (with `env`). The default 200 frames take under a minute on 2 cores; the figure in
docs/benchmarks.md is `--frames 2000 --every 100` (about 7 minutes).
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("LP_NUM_THREADS", "1")


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="circle")
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--episode-frames", type=int, default=40)
    ap.add_argument("--every", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    args = ap.parse_args(argv)

    from pedrec.machine import environment_facts
    from simgen.generate.shard import render_shard
    from simgen.scene.scenario_config import load_scenario

    shards = max(1, args.frames // args.episode_frames)
    cfg = load_scenario(
        args.scenario,
        [f"frames_per_episode={args.episode_frames}", "episodes_per_shard=1", f"shards={shards}", *args.overrides],
    )
    samples: list[tuple[int, float]] = []
    count = [0]

    def on_frame(_people: int) -> None:
        count[0] += 1
        if count[0] % args.every == 0:
            samples.append((count[0], rss_mb()))

    t0 = time.perf_counter()
    records = 0
    with tempfile.TemporaryDirectory() as tmp:
        for shard in range(shards):
            records += render_shard(cfg, args.seed, shard, tmp, on_frame=on_frame).records
    elapsed = time.perf_counter() - t0
    rss = [r for _, r in samples]
    early = rss[len(rss) // 10 : len(rss) // 10 + 3] or rss[:1]
    result = {
        "scenario": cfg.name,
        "body_model": cfg.humanoid.body_model,
        "frames": count[0],
        "person_frames": records,
        "seconds": elapsed,
        "rss_mb_samples": [[n, round(r, 1)] for n, r in samples],
        "rss_mb_after_10pct": round(max(early), 1),
        "rss_mb_last": round(rss[-1], 1),
        "rss_mb_max": round(max(rss), 1),
        "growth_mb_after_10pct": round(rss[-1] - max(early), 1),
        "env": environment_facts(device="cpu (MuJoCo, EGL)"),
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
