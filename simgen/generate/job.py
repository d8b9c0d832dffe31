"""Running render jobs: local worker processes, one slice of a cluster (--shard i/N) or Ray; resume.

The output directory holds one job: job.json pins the scenario config and seed, so a re-run with the same
arguments resumes (completed shards are kept, missing ones rendered) and a different job is refused.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import queue
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from pedrec.config import to_dict
from pedrec.dataset.writer import ShardInfo, atomic_write_json, completed_shards, sha256_file, write_manifest
from simgen.scene.scenario_config import ScenarioConfig

JOB_FILE = "job.json"


@dataclass(frozen=True)
class ShardSlice:
    """`--shard i/N`: this process renders the shards s with s % N == i."""

    index: int
    count: int

    @staticmethod
    def parse(text: str) -> ShardSlice:
        try:
            i, n = (int(v) for v in text.split("/"))
        except ValueError:
            raise ValueError(f"--shard: expected i/N such as 0/4, got {text!r}") from None
        if not (n >= 1 and 0 <= i < n):
            raise ValueError(f"--shard: need 0 <= i < N, got {text!r}")
        return ShardSlice(i, n)

    def shards(self, total: int) -> list[int]:
        return [s for s in range(total) if s % self.count == self.index]


def _version() -> str:
    from simgen import __version__

    return __version__


def prepare_output(out_dir: Path, cfg: ScenarioConfig, seed: int) -> dict:
    """Create `out_dir` with job.json, or check that an existing one describes the same job."""
    job = {"generator": "simgen", "version": _version(), "seed": int(seed), "config": to_dict(cfg)}
    path = out_dir / JOB_FILE
    if path.is_file():
        old = json.loads(path.read_text())
        if old.get("seed") != job["seed"] or old.get("config") != job["config"]:
            raise ValueError(
                f"{out_dir} already holds a different render job (other seed or config); "
                "use another --out directory or delete it"
            )
        return old
    if out_dir.exists() and any(out_dir.iterdir()):
        raise ValueError(f"{out_dir} exists and is not a simgen output directory (no {JOB_FILE}); use another --out")
    out_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_json(path, job)
    return job


def done_shards(out_dir: Path, verify: bool = True) -> dict[int, ShardInfo]:
    """Shards already written completely (sidecar present; with `verify`, checksum matching too)."""
    done = {}
    for info in completed_shards(out_dir):
        if not verify or sha256_file(out_dir / info.name) == info.sha256:
            done[int(Path(info.name).stem)] = info
    return done


def _worker_init(env: dict[str, str]) -> None:
    os.environ.update(env)


def _worker(args: tuple) -> ShardInfo:
    cfg_dict, seed, shard, out_dir, ticks = args
    from simgen.generate.shard import render_shard

    return render_shard(cfg_dict, seed, shard, out_dir, on_frame=lambda n: ticks.put(n))


def _progress(total: int, desc: str):
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="frame", dynamic_ncols=True, disable=None, file=sys.stderr)


def run_render(
    cfg: ScenarioConfig,
    seed: int,
    out_dir: str | os.PathLike,
    *,
    workers: int = 1,
    shard_slice: ShardSlice | None = None,
    backend: str = "local",
    quiet: bool = False,
) -> dict:
    """Render the scenario's shards that are missing in `out_dir`; write the manifest when all exist.

    Returns a summary dict (counts, timings, manifest path or None).
    """
    from simgen.render.backend import configure_backend

    out = Path(out_dir)
    if cfg.environment.backgrounds_dir:  # a missing or empty photo folder is refused before anything is written
        from simgen.scene.photos import load_photo_set

        load_photo_set(str(cfg.environment.backgrounds_dir))
    prepare_output(out, cfg, seed)
    gl = configure_backend(require_gpu=cfg.render.require_gpu) if cfg.render.backend == "auto" else None
    if gl is None:
        os.environ["MUJOCO_GL"] = cfg.render.backend
        gl = configure_backend(require_gpu=cfg.render.require_gpu)
    mine = (shard_slice or ShardSlice(0, 1)).shards(cfg.shards)
    done = done_shards(out)
    pending = [s for s in mine if s not in done]
    frames_per_shard = cfg.episodes_per_shard * cfg.frames_per_episode
    t0 = time.perf_counter()
    env = {"MUJOCO_GL": os.environ["MUJOCO_GL"], "LP_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    if env["MUJOCO_GL"] in ("egl", "osmesa"):
        env["PYOPENGL_PLATFORM"] = env["MUJOCO_GL"]
    records = 0
    if pending:
        bar = _progress(len(pending) * frames_per_shard, f"render {cfg.name}") if not quiet else None
        if backend == "ray":
            records = _run_ray(cfg, seed, out, pending, env, bar)
        elif workers <= 1 or len(pending) == 1:
            from simgen.generate.shard import render_shard

            def tick(n: int) -> None:
                nonlocal records
                records += n
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(persons=records)

            for s in pending:
                render_shard(cfg, seed, s, out, on_frame=tick)
        else:
            records = _run_pool(cfg, seed, out, pending, workers, env, bar)
        if bar is not None:
            bar.close()
    elapsed = time.perf_counter() - t0
    done = done_shards(out, verify=False)  # verified above or just written
    manifest_path = None
    if all(s in done for s in range(cfg.shards)):
        from simgen.generate.plan import ACTIONS

        render_info = dict(
            gl.to_manifest(),
            width=cfg.render.width,
            height=cfg.render.height,
            msaa_samples=cfg.render.msaa_samples,
            shadow_size=cfg.render.shadow_size,
        )
        write_manifest(
            out,
            generator="simgen",
            generator_version=_version(),
            config=to_dict(cfg),
            seeds={"seed": int(seed)},
            render=render_info,
            actions=list(ACTIONS),
            extra={"scenario": cfg.name, "expected_shards": cfg.shards},
        )
        manifest_path = out / "manifest.json"
    return {
        "out": str(out),
        "shards_total": cfg.shards,
        "shards_done": len(done),
        "shards_rendered": len(pending),
        "frames": sum(i.frames for i in done.values()),
        "person_frames": sum(i.records for i in done.values()),
        "seconds": elapsed,
        "gl_renderer": gl.renderer,
        "backend": gl.backend,
        "manifest": str(manifest_path) if manifest_path else None,
    }


def _run_pool(cfg, seed, out, pending, workers, env, bar) -> int:
    ctx = mp.get_context("spawn")
    manager = ctx.Manager()
    ticks = manager.Queue()
    cfg_dict = to_dict(cfg)
    records = 0
    with ctx.Pool(processes=min(workers, len(pending)), initializer=_worker_init, initargs=(env,)) as pool:
        result = pool.map_async(_worker, [(cfg_dict, seed, s, str(out), ticks) for s in pending], chunksize=1)
        while True:
            try:
                n = ticks.get(timeout=0.2)
            except queue.Empty:
                if result.ready():
                    break
                continue
            records += n
            if bar is not None:
                bar.update(1)
                bar.set_postfix(persons=records)
        result.get()  # re-raise a worker's exception
    while not ticks.empty():
        records += ticks.get()
    manager.shutdown()
    return records


def _run_ray(cfg, seed, out, pending, env, bar) -> int:
    try:
        import ray
    except ImportError:
        raise ValueError("--backend ray needs the ray package: pip install -e '.[ray]'") from None
    if not ray.is_initialized():
        address = os.environ.get("RAY_ADDRESS")
        ray.init(address=address or None, runtime_env={"env_vars": env}, log_to_driver=False)
    from simgen.generate.shard import render_shard

    @ray.remote(num_cpus=1)
    def task(cfg_dict: dict, shard: int) -> ShardInfo:
        os.environ.update(env)
        return render_shard(cfg_dict, seed, shard, str(out))

    cfg_dict = to_dict(cfg)
    refs = [task.remote(cfg_dict, s) for s in pending]
    records = 0
    frames = cfg.episodes_per_shard * cfg.frames_per_episode
    while refs:
        ready, refs = ray.wait(refs, num_returns=1)
        info = ray.get(ready[0])
        records += info.records
        if bar is not None:
            bar.update(frames)
            bar.set_postfix(persons=records)
    return records
