"""Scenario configuration: the typed schema of scenes/*.yaml (every value overridable with --set).

Ranges are written as [low, high] pairs and sampled uniformly per episode (or per frame where noted).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from pedrec.config import load_config
from simgen.humanoid.bodies import BODY_MODELS

SCENES_DIR = Path(__file__).resolve().parents[2] / "scenes"
Range = tuple[float, float]
IntRange = tuple[int, int]


def _check_range(name: str, r: tuple, lo: float | None = None, hi: float | None = None) -> None:
    if r[0] > r[1]:
        raise ValueError(f"{name}: low {r[0]} is above high {r[1]}")
    if lo is not None and r[0] < lo:
        raise ValueError(f"{name}: {r[0]} is below the minimum {lo}")
    if hi is not None and r[1] > hi:
        raise ValueError(f"{name}: {r[1]} is above the maximum {hi}")


@dataclass
class RenderConfig:
    width: int = field(default=480, metadata={"min": 32, "max": 4096})
    height: int = field(default=360, metadata={"min": 32, "max": 4096})
    msaa_samples: int = field(default=0, metadata={"min": 0, "max": 16})
    shadow_size: int = field(default=1024, metadata={"min": 0, "max": 8192})
    image_format: Literal["jpg", "png"] = "jpg"
    jpeg_quality: IntRange = (70, 95)  # per frame: JPEG artefacts are part of the realism
    store_depth: bool = False
    store_segmentation: bool = False
    backend: Literal["auto", "egl", "osmesa"] = "auto"
    require_gpu: bool = False

    def validate(self) -> None:
        _check_range("jpeg_quality", self.jpeg_quality, 10, 100)


@dataclass
class CameraConfig:
    mount: Literal["static", "orbit", "car"] = "static"
    height_m: Range = (0.9, 1.6)  # car-height cameras
    distance_m: Range = (2.0, 26.0)  # from the scene centre (static/orbit) or the walkway (car)
    fovy_deg: Range = (40.0, 65.0)  # fixed per camera: distant people really are small
    pitch_deg: Range = (-6.0, 6.0)  # added to looking at the scene centre
    yaw_offset_deg: Range = (-15.0, 15.0)  # so people are off-centre
    speed_mps: Range = (2.0, 8.0)  # car mount only

    def validate(self) -> None:
        _check_range("height_m", self.height_m, 0.1, 50.0)
        _check_range("distance_m", self.distance_m, 0.5, 200.0)
        _check_range("fovy_deg", self.fovy_deg, 5.0, 150.0)
        _check_range("pitch_deg", self.pitch_deg, -89.0, 89.0)
        _check_range("yaw_offset_deg", self.yaw_offset_deg, -90.0, 90.0)
        _check_range("speed_mps", self.speed_mps, 0.0, 40.0)


@dataclass
class ActorsConfig:
    count: IntRange = (1, 3)
    motions: list[str] = field(default_factory=lambda: ["walk"])  # built-in names (simgen.mocap.procedural)
    clips: list[str] = field(default_factory=list)  # BVH / ASF+AMC files or folders; mixed with motions
    clip_share: float = field(default=0.5, metadata={"min": 0.0, "max": 1.0})  # share of actors on clips
    body_seeds: IntRange = (0, 100_000)  # body shapes drawn from this seed range (disjoint train/val)
    appearance_seeds: IntRange = (0, 100_000)
    circle_radius_m: Range = (1.5, 6.0)
    # circle: "lap" spreads an episode's frames evenly over one lap (uniform body phi per actor),
    # "video" renders consecutive frames every `frame_stride` motion frames.
    circle_sampling: Literal["lap", "video"] = "lap"
    speed_mps: Range = (0.8, 1.7)
    look_around_share: float = field(default=0.4, metadata={"min": 0.0, "max": 1.0})  # head yaw/pitch overlay
    spacing_m: float = field(default=1.2, metadata={"min": 0.0, "max": 20.0})

    def validate(self) -> None:
        _check_range("count", self.count, 0, 16)
        _check_range("body_seeds", self.body_seeds, 0)
        _check_range("appearance_seeds", self.appearance_seeds, 0)
        _check_range("circle_radius_m", self.circle_radius_m, 0.3, 50.0)
        _check_range("speed_mps", self.speed_mps, 0.0, 10.0)


@dataclass
class EnvironmentConfig:
    layout: Literal["street", "plaza"] = "plaza"
    # count per kind: car, pole, bin, tree, hydrant, bench, bollard, sign, planter
    props: dict[str, int] = field(default_factory=dict)
    street_length_m: float = field(default=60.0, metadata={"min": 5.0, "max": 500.0})
    shadows: bool = True
    # Photographs (simgen.scene.photos): a folder of images (absolute, or relative to the working directory or to
    # scenes/, e.g. assets/photos, the shipped set; or any folder of yours such as COCO unlabeled2017).
    backgrounds_dir: str | None = None
    background_share: float = field(default=0.7, metadata={"min": 0.0, "max": 1.0})  # episodes that use a photo
    # how an episode uses its photo, by weight: backdrop = people composited onto the photo (shadows, occluders);
    # world = photo textures on ground, road, sidewalks and facades and a photographic sky (the shipped set's
    # textures/ and sky/; a folder without them puts the photo in the sky)
    photo_modes: dict[str, float] = field(default_factory=lambda: {"backdrop": 0.6, "world": 0.4})
    buildings: int = field(default=0, metadata={"min": 0, "max": 64})  # building blocks (facades) around the scene

    def validate(self) -> None:
        unknown = set(self.photo_modes) - {"backdrop", "world"}
        if unknown:
            raise ValueError(f"photo_modes: unknown mode(s) {sorted(unknown)}, expected backdrop, world")
        if any(w < 0 for w in self.photo_modes.values()) or not sum(self.photo_modes.values()) > 0:
            raise ValueError("photo_modes: weights must be >= 0 with a positive sum")


@dataclass
class LightingConfig:
    """Per-episode light (simgen.scene.lighting); `enabled: false` keeps the old fixed-range light."""

    enabled: bool = True
    sun_elevation_deg: Range = (25.0, 75.0)  # time of day: a low sun is warmer and weaker
    sun_azimuth_deg: Range = (0.0, 360.0)
    sun_intensity: Range = (0.55, 1.0)
    sun_warmth: Range = (-0.05, 0.12)  # colour: + warmer (yellow-red), - cooler
    ambient: Range = (0.25, 0.5)
    sky_intensity: Range = (0.15, 0.35)  # fill light from the sky
    shadow_softness: Range = (0.0, 1.0)  # 0 hard, 1 soft penumbra
    overcast_share: float = field(default=0.3, metadata={"min": 0.0, "max": 1.0})
    headlight: bool = False
    headlight_intensity: float = field(default=0.3, metadata={"min": 0.0, "max": 1.0})

    def validate(self) -> None:
        _check_range("sun_elevation_deg", self.sun_elevation_deg, 1.0, 90.0)
        _check_range("sun_azimuth_deg", self.sun_azimuth_deg, -360.0, 720.0)
        _check_range("sun_intensity", self.sun_intensity, 0.0, 2.0)
        _check_range("sun_warmth", self.sun_warmth, -0.5, 0.5)
        _check_range("ambient", self.ambient, 0.0, 1.0)
        _check_range("sky_intensity", self.sky_intensity, 0.0, 1.0)
        _check_range("shadow_softness", self.shadow_softness, 0.0, 1.0)


@dataclass
class SensorConfig:
    """Camera effects per frame (simgen.render.effects); each is off when its range is zero or its share 0."""

    noise_std: Range = (0.0, 5.0)  # read noise: Gaussian, 8-bit units
    shot_noise: Range = (0.0, 0.0)  # photon noise: std = shot_noise * sqrt(255 * value), 8-bit units
    blur_share: float = field(default=0.3, metadata={"min": 0.0, "max": 1.0})  # frames with defocus
    blur_sigma_px: Range = (0.3, 1.2)  # defocus
    exposure_time_s: Range = (0.0, 0.0)  # motion blur from the actual image motion over the shutter time
    exposure: Range = (0.85, 1.15)  # gain
    white_balance: Range = (0.0, 0.0)  # red/blue gain shift
    vignetting: Range = (0.0, 0.0)  # corner darkening, 0..1
    gamma: Range = (1.0, 1.0)
    tone: Range = (0.0, 0.0)  # S-curve strength
    chromatic_aberration_px: Range = (0.0, 0.0)  # at the image corner
    downscale_share: float = field(default=0.0, metadata={"min": 0.0, "max": 1.0})
    downscale: Range = (0.5, 1.0)  # factor before upscaling back
    recompress_share: float = field(default=0.0, metadata={"min": 0.0, "max": 1.0})  # an extra JPEG pass
    recompress_quality: IntRange = (40, 90)

    def validate(self) -> None:
        _check_range("noise_std", self.noise_std, 0.0, 50.0)
        _check_range("shot_noise", self.shot_noise, 0.0, 2.0)
        _check_range("blur_sigma_px", self.blur_sigma_px, 0.0, 10.0)
        _check_range("exposure_time_s", self.exposure_time_s, 0.0, 0.5)
        _check_range("exposure", self.exposure, 0.1, 5.0)
        _check_range("white_balance", self.white_balance, -0.5, 0.5)
        _check_range("vignetting", self.vignetting, 0.0, 1.0)
        _check_range("gamma", self.gamma, 0.2, 5.0)
        _check_range("tone", self.tone, 0.0, 1.0)
        _check_range("chromatic_aberration_px", self.chromatic_aberration_px, 0.0, 10.0)
        _check_range("downscale", self.downscale, 0.1, 1.0)
        _check_range("recompress_quality", self.recompress_quality, 5, 100)


@dataclass
class HumanoidConfig:
    # a registered body model (simgen.humanoid.bodies.BODY_MODELS): anny, skinned and textured Anny/MakeHuman
    # bodies; lofted, the cheap baseline of one rigid lofted mesh per segment
    body_model: str = "anny"

    def validate(self) -> None:
        if self.body_model not in BODY_MODELS:
            raise ValueError(f"body_model: must be one of {list(BODY_MODELS)}, got {self.body_model!r}")


@dataclass
class LabelConfig:
    min_visible_pixels: int = field(default=60, metadata={"min": 1})
    min_visible_joints: int = field(default=6, metadata={"min": 1, "max": 26})


@dataclass
class ScenarioConfig:
    name: str
    kind: Literal["rom", "circle", "c01"]  # which planner lays out the episodes
    description: str = ""
    shards: int = field(default=2, metadata={"min": 1, "max": 1_000_000})
    episodes_per_shard: int = field(default=2, metadata={"min": 1, "max": 10_000})
    frames_per_episode: int = field(default=20, metadata={"min": 1, "max": 100_000})
    frame_stride: int = field(default=4, metadata={"min": 1, "max": 1000})  # motion frames at `fps` per rendered
    fps: float = field(default=30.0, metadata={"min": 1.0, "max": 1000.0})
    render: RenderConfig = field(default_factory=RenderConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    actors: ActorsConfig = field(default_factory=ActorsConfig)
    environment: EnvironmentConfig = field(default_factory=EnvironmentConfig)
    sensor: SensorConfig = field(default_factory=SensorConfig)
    lighting: LightingConfig = field(default_factory=LightingConfig)
    labels: LabelConfig = field(default_factory=LabelConfig)
    humanoid: HumanoidConfig = field(default_factory=HumanoidConfig)


def scenario_path(name_or_path: str | os.PathLike) -> Path:
    """A scenario name (`circle` -> scenes/circle.yaml) or a path to a YAML file."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml"):
        if not p.is_file():
            raise FileNotFoundError(f"scenario file not found: {p}")
        return p
    candidate = SCENES_DIR / f"{name_or_path}.yaml"
    if not candidate.is_file():
        known = sorted(x.stem for x in SCENES_DIR.glob("*.yaml") if not x.stem.startswith("_"))
        raise FileNotFoundError(f"unknown scenario {str(name_or_path)!r}; known: {', '.join(known)} (or a .yaml path)")
    return candidate


def load_scenario(name_or_path: str | os.PathLike, overrides: list[str] | tuple[str, ...] = ()) -> ScenarioConfig:
    """Load scenes/<name>.yaml (or a YAML path) with `--set` overrides into a ScenarioConfig."""
    return load_config(scenario_path(name_or_path), ScenarioConfig, list(overrides))
