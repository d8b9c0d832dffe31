"""The picture of docs/rendering.md: the same scenes in the old look and in the new look (docs/images/looks.jpg).

One row per scenario (circle, rom, c01), three episodes each (seeds 3, 6, 7: the first frame of shard 0's first
episode), each as a pair: the old look (no photo, the old fixed light, no camera effects, no buildings, the old
props) and the new look (the scenario's defaults; the tile says which photo mode the episode drew).
    MUJOCO_GL=egl python experiments/looks.py [--out docs/images/looks.jpg] [--width 320] [--height 240]
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2
import h5py
import numpy as np

SCENARIOS = ("circle", "rom", "c01")
SEEDS = (3, 6, 7)  # one world and two backdrop episodes in each row, with people in view
#: The props of each scenario before the new street furniture.
OLD_PROPS = {"circle": "{tree: 3, pole: 3, bin: 2}", "rom": "{}",
             "c01": "{car: 8, pole: 6, bin: 3, tree: 4, hydrant: 2}"}
#: The old look: tests/simgen/render/test_photos_effects.py's OFF settings and no buildings.
OLD = [
    "environment.backgrounds_dir=null", "lighting.enabled=false", "environment.buildings=0",
    "sensor.noise_std=[0, 0]", "sensor.shot_noise=[0, 0]", "sensor.blur_share=0", "sensor.exposure_time_s=[0, 0]",
    "sensor.exposure=[1, 1]", "sensor.white_balance=[0, 0]", "sensor.vignetting=[0, 0]", "sensor.gamma=[1, 1]",
    "sensor.tone=[0, 0]", "sensor.chromatic_aberration_px=[0, 0]", "sensor.downscale_share=0",
    "sensor.recompress_share=0",
]


def first_frame(scenario: str, seed: int, sets: list[str], width: int, height: int) -> tuple[np.ndarray, str]:
    """(RGB image, photo mode) of the first frame of shard 0's first episode."""
    from pedrec.dataset.imageio import decode_image
    from simgen.generate.plan import plan_episode
    from simgen.generate.shard import render_shard
    from simgen.scene.scenario_config import load_scenario

    cfg = load_scenario(scenario, [f"render.width={width}", f"render.height={height}", "shards=1",
                                   "episodes_per_shard=1", "frames_per_episode=2", *sets])
    mode = plan_episode(cfg, seed, 0, 0).background_mode or ("world" if cfg.environment.backgrounds_dir else "")
    with tempfile.TemporaryDirectory() as tmp:
        render_shard(cfg, seed, 0, tmp)
        with h5py.File(Path(tmp) / "shards" / "000000.h5") as f:
            return decode_image(bytes(f["frames/image"][0])), mode


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="docs/images/looks.jpg")
    ap.add_argument("--width", type=int, default=320)
    ap.add_argument("--height", type=int, default=240)
    ap.add_argument("--quality", type=int, default=80, help="JPEG quality")
    args = ap.parse_args(argv)
    from pedrec.atomic import atomic_write

    rows = []
    for scenario in SCENARIOS:
        tiles = []
        for seed in SEEDS:
            for label, sets in (("old", OLD + [f"environment.props={OLD_PROPS[scenario]}"]), ("new", [])):
                img, mode = first_frame(scenario, seed, sets, args.width, args.height)
                img = np.ascontiguousarray(img[..., ::-1])  # BGR for OpenCV
                text = label if label == "old" else f"new: {mode or 'no photo'}"
                cv2.putText(img, text, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (0, 0, 0), 3, cv2.LINE_AA)
                cv2.putText(img, text, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (0, 230, 255), 1, cv2.LINE_AA)
                tiles.append(img)
        rows.append(np.hstack(tiles))
    ok, buf = cv2.imencode(".jpg", np.vstack(rows), [cv2.IMWRITE_JPEG_QUALITY, args.quality])
    atomic_write(args.out, buf.tobytes())
    print(f"{args.out}: {len(buf) / 1000:.0f} kB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
