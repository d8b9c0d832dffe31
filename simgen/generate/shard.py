"""One stateless job: (scenario config, seed, shard index) -> one complete shard in the output directory.

A job never reads other shards and writes its shard atomically (pedrec.dataset.writer), so jobs can run in
any order, in parallel processes, on a cluster (--shard i/N) or on Ray, and a killed run resumes by
re-running the jobs whose shards are missing.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from pedrec.config import from_dict
from pedrec.dataset.writer import ShardInfo, ShardWriter
from simgen.scene.scenario_config import ScenarioConfig


def render_settings(cfg: ScenarioConfig):
    from simgen.render.renderer import RenderSettings

    r = cfg.render
    return RenderSettings(
        width=r.width,
        height=r.height,
        msaa_samples=r.msaa_samples,
        shadow_size=r.shadow_size if cfg.environment.shadows else 0,
    )


def render_shard(
    cfg: ScenarioConfig | dict,
    seed: int,
    shard: int,
    out_dir: str | os.PathLike,
    on_frame: Callable[[int], None] | None = None,
) -> ShardInfo:
    """Render all episodes of `shard` and write shards/<shard>.h5 under `out_dir`."""
    if isinstance(cfg, dict):
        cfg = from_dict(cfg, ScenarioConfig, source="job config")
    from simgen.generate.episode import render_episode
    from simgen.generate.plan import ACTIONS, plan_episode
    from simgen.labels.labeler import LabelSettings

    settings = render_settings(cfg)
    labels = LabelSettings(cfg.labels.min_visible_pixels, cfg.labels.min_visible_joints)
    with ShardWriter(Path(out_dir), shard) as writer:
        for episode in range(cfg.episodes_per_shard):
            plan = plan_episode(cfg, seed, shard, episode)
            render_episode(
                plan,
                writer,
                settings,
                labels,
                list(ACTIONS),
                image_format=cfg.render.image_format,
                store_depth=cfg.render.store_depth,
                store_segmentation=cfg.render.store_segmentation,
                on_frame=on_frame,
            )
        return writer.close()
