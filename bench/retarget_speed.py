"""Retargeting speed: solved frames per second of `simgen.retarget.retarget_clip` (targets + IK + ground).

The model of the body is built once before timing (retarget_clip caches it per body, as the render pipeline
would for an actor); each round retargets the same frames again and the best round is reported. Prints JSON with
frames_per_second, clip, frames, rig, mean_joint_error_mm, model_build_s and `env` (CPU, capability, threads, torch,
GPU) as one JSON line; the defaults take a few seconds.

    .venv/bin/python bench/retarget_speed.py --clip builtin:walk --rounds 3
    .venv/bin/python bench/retarget_speed.py --clip ../shared/data/cmu_mocap/mb_friendly/02_01.bvh --every 4
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clip", default="builtin:walk", help="a .bvh/.amc file or builtin:NAME (default builtin:walk)")
    ap.add_argument("--every", type=int, default=None, help="solve every k-th frame (default: ~30 fps)")
    ap.add_argument("--max-frames", type=int, default=300)
    ap.add_argument("--body-seed", type=int, default=0)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--iterations", type=int, default=3, help="IK steps per frame after the first")
    args = ap.parse_args(argv)

    from pedrec.machine import environment_facts
    from simgen.humanoid.bodies.lofted.params import sample_body
    from simgen.mocap.sources import open_clip
    from simgen.retarget import ik, retarget_clip

    clip = open_clip(args.clip)
    every = args.every or max(1, int(round(clip.fps / 30.0)))
    frames = np.arange(0, clip.num_frames, every)[: args.max_frames]
    body = sample_body(args.body_seed)
    t0 = time.perf_counter()
    ik.ik_model(body)
    build = time.perf_counter() - t0
    best = None
    for _ in range(max(1, args.rounds)):
        t = time.perf_counter()
        traj = retarget_clip(clip, body, frames=frames, iterations=args.iterations)
        wall = time.perf_counter() - t
        if best is None or wall < best[0]:
            best = (wall, traj)
    wall, traj = best
    out = {
        "frames_per_second": len(frames) / wall,
        "report_frames_per_second": traj.report["frames_per_second"],
        "clip": args.clip,
        "frames": int(len(frames)),
        "every": int(every),
        "rig": traj.rig,
        "mean_joint_error_mm": traj.report["mean_joint_error_mm"],
        "model_build_s": build,
        "iterations": args.iterations,
        "env": environment_facts(device="cpu (MuJoCo)"),
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
