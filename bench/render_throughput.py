"""Render throughput: the whole simgen pipeline against the bare MuJoCo renderer, measured side by side.

pipeline_fps   labelled person-frames per second of render_shard (plan + retarget + render + label + sensor
               effects + encode + write), one process
renderer_fps   the same person-frames per second when only drawing the same scenes with the same settings:
               compile each episode's model, create the renderer, pose every frame and render RGB,
               segmentation and depth (everything the labels need), one process
ratio          pipeline_fps / renderer_fps (target >= 0.8 with the camera effects and photos on)
ratio_cpu      the same ratio in CPU seconds of this process (time.process_time), which other jobs on a shared
               machine disturb far less than wall time
two_process_speedup   time of 2 shards in one process / time of the same 2 shards in 2 processes (target >= 1.7)
effects_ms_per_frame  camera effects (simgen.render.effects, motion blur included) per frame at the render size,
                      with every effect on at the top of its default range (photos and compositing are part of
                      pipeline_fps)
body_model     the scenario's humanoid.body_model (anny by default; --set humanoid.body_model=lofted)
lofted_pipeline_fps, vs_lofted   with --vs-lofted: the pipeline on the same shards with lofted bodies, measured
               interleaved with the others, and pipeline_fps / lofted_pipeline_fps
old_scale_pipeline_fps, ms_per_person_frame, old_scale_ms_per_person_frame, vs_old_scale   with --vs-old-scale:
               the pipeline on the same shards at the scenes' former scale (480x360 and their former camera
               distances: persons 5x smaller than photographed ones), interleaved; the cost per person-frame
               at both scales and pipeline_fps / old_scale_pipeline_fps

Usage: MUJOCO_GL=egl python bench/render_throughput.py [--scenario circle] [--frames 16] [--set k=v ...]
Prints one JSON line (with `env`: CPU, capability, threads, torch, GPU). The defaults take under a minute on
2 CPU cores; `--frames 48` (or more) gives steadier figures.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import tempfile
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("LP_NUM_THREADS", "1")


def bare_render(cfg, seed: int, shard: int) -> int:
    """Draw the shard's episodes with the bare renderer; returns the number of rendered frames."""
    import mujoco

    from simgen.generate.episode import CAMERA_NAME, build_scene, pose_frame
    from simgen.generate.plan import plan_episode
    from simgen.generate.shard import render_settings
    from simgen.render.renderer import FrameRenderer

    plans = [plan_episode(cfg, seed, shard, e) for e in range(cfg.episodes_per_shard)]  # not timed
    t0, c0 = time.perf_counter(), time.process_time()
    frames = 0
    for plan in plans:
        model = build_scene(plan)
        data = mujoco.MjData(model)
        with FrameRenderer(model, render_settings(cfg)) as r:
            for t in range(plan.num_frames):
                pose_frame(model, data, plan, t)
                r.render(data, CAMERA_NAME)
                frames += 1
    return frames, time.perf_counter() - t0, time.process_time() - c0


#: The scenes' former render size and camera distances (before photo scale), per scenario.
OLD_SCALE: dict[str, list[str]] = {
    "circle": ["render.width=480", "render.height=360", "camera.distance_m=[2.0, 26.0]"],
    "rom": ["render.width=480", "render.height=360", "camera.distance_m=[2.0, 14.0]"],
    "c01": ["render.width=480", "render.height=360"],
}


def _shard_job(args) -> float:
    cfg_dict, seed, shard, out = args
    os.environ["LP_NUM_THREADS"] = "1"
    from simgen.generate.shard import render_shard

    t0 = time.perf_counter()
    render_shard(cfg_dict, seed, shard, out)
    return time.perf_counter() - t0


def _effects_ms(cfg, frames: int = 20) -> float:
    """ms per frame of all camera effects at the top of their ranges on a frame-sized image, with motion blur."""
    import numpy as np

    from simgen.render.effects import CameraEffects, apply_effects

    s = cfg.sensor
    fx = CameraEffects(exposure_time_s=max(s.exposure_time_s[1], 0.01), defocus_sigma=s.blur_sigma_px[1],
                       exposure=s.exposure[1], white_balance=0.05, vignetting=0.3, shot_noise=0.5, read_noise=4.0,
                       gamma=1.1, tone=0.2, chromatic_px=0.8, downscale=0.7, recompress_quality=60)
    rng = np.random.default_rng(0)
    img = rng.integers(0, 255, (cfg.render.height, cfg.render.width, 3), dtype=np.uint8)
    flow = np.full(img.shape[:2] + (2,), 300.0, np.float32)
    apply_effects(img, fx, flow)
    t0 = time.perf_counter()
    for _ in range(frames):
        apply_effects(img, fx, flow)
    return (time.perf_counter() - t0) / frames * 1000.0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="circle")
    ap.add_argument("--frames", type=int, default=16, help="frames per episode")
    ap.add_argument("--episodes", type=int, default=1, help="episodes per shard")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--vs-lofted", action="store_true", help="also time the pipeline with lofted bodies")
    ap.add_argument("--vs-old-scale", action="store_true",
                    help="also time the pipeline at the former 480x360 scale and camera distances")
    args = ap.parse_args(argv)

    from pedrec.config import to_dict
    from pedrec.machine import environment_facts
    from simgen.generate.shard import render_shard
    from simgen.scene.scenario_config import load_scenario

    overrides = [
        f"frames_per_episode={args.frames}",
        f"episodes_per_shard={args.episodes}",
        "shards=4",
        *args.overrides,
    ]
    cfg = load_scenario(args.scenario, overrides)
    with tempfile.TemporaryDirectory() as tmp:
        render_shard(cfg, args.seed, 3, os.path.join(tmp, "warm"))  # imports, caches, GL start-up
        lofted_cfg = (
            load_scenario(args.scenario, [*overrides, "humanoid.body_model=lofted"]) if args.vs_lofted else None
        )
        if lofted_cfg is not None:
            render_shard(lofted_cfg, args.seed, 3, os.path.join(tmp, "warm_lofted"))
        old_cfg = (
            load_scenario(args.scenario, [*overrides, *OLD_SCALE[args.scenario]]) if args.vs_old_scale else None
        )
        if old_cfg is not None:
            render_shard(old_cfg, args.seed, 3, os.path.join(tmp, "warm_old"))
        # pipeline and bare renderer on the same two shards, interleaved to share the machine's noise
        pipe_t = bare_t = pipe_cpu = bare_cpu = lofted_t = old_t = 0.0
        records = frames = lofted_records = old_records = 0
        for shard in (0, 1):
            if old_cfg is not None:
                t0 = time.perf_counter()
                old_records += render_shard(old_cfg, args.seed, shard, os.path.join(tmp, "old")).records
                old_t += time.perf_counter() - t0
            if lofted_cfg is not None:
                t0 = time.perf_counter()
                lofted_records += render_shard(lofted_cfg, args.seed, shard, os.path.join(tmp, "lofted")).records
                lofted_t += time.perf_counter() - t0
            t0, c0 = time.perf_counter(), time.process_time()
            info = render_shard(cfg, args.seed, shard, os.path.join(tmp, "pipe"))
            pipe_t += time.perf_counter() - t0
            pipe_cpu += time.process_time() - c0
            records += info.records
            n, dt, cpu = bare_render(cfg, args.seed, shard)
            bare_t += dt
            bare_cpu += cpu
            frames += n
        # two processes against one, on the same two shards
        ctx = mp.get_context("spawn")
        cfg_dict = to_dict(cfg)
        jobs = [(cfg_dict, args.seed, s, os.path.join(tmp, f"mp{s}")) for s in (0, 1)]
        with ctx.Pool(2) as pool:
            pool.map(_shard_job, [(cfg_dict, args.seed, 3, os.path.join(tmp, "warm2"))] * 2)  # warm both workers
            t0 = time.perf_counter()
            pool.map(_shard_job, jobs, chunksize=1)
            parallel = time.perf_counter() - t0
        sequential = pipe_t  # the same two shards, one process
    result = {
        "effects_ms_per_frame": _effects_ms(cfg),
        "scenario": cfg.name,
        "width": cfg.render.width,
        "height": cfg.render.height,
        "frames": frames,
        "person_frames": records,
        "pipeline_fps": records / pipe_t,
        "renderer_fps": records / bare_t,
        "ratio": bare_t / pipe_t,
        "ratio_cpu": bare_cpu / pipe_cpu,
        "pipeline_frames_per_s": frames / pipe_t,
        "renderer_frames_per_s": frames / bare_t,
        "two_process_speedup": sequential / parallel,
        "gl_threads_per_process": int(os.environ["LP_NUM_THREADS"]),
        "body_model": cfg.humanoid.body_model,
        "env": environment_facts(device="cpu (MuJoCo, EGL)"),
    }
    if lofted_cfg is not None:
        result["lofted_pipeline_fps"] = lofted_records / lofted_t
        result["vs_lofted"] = result["pipeline_fps"] / result["lofted_pipeline_fps"]
    if old_cfg is not None:
        result["old_scale_pipeline_fps"] = old_records / old_t
        result["ms_per_person_frame"] = 1000.0 * pipe_t / records
        result["old_scale_ms_per_person_frame"] = 1000.0 * old_t / old_records
        result["vs_old_scale"] = result["pipeline_fps"] / result["old_scale_pipeline_fps"]
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
