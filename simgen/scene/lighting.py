"""Per-episode light: sun direction, elevation, colour and intensity, sky/ambient light, shadow softness,
overcast against sunny and time of day, drawn from the `lighting:` ranges of a scenario.

The draws come from the episode's own lighting stream (simgen.generate.plan.stream_rng), so light never changes what a
seed produces otherwise; light changes pixels only, never labels.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from simgen.scene.world import EnvironmentParams

SHADOW_FOCUS_M = 12.0  # the sun's shadow map is centred on the ground this far in front of the camera
SUN_DISTANCE_M = 40.0  # the sun's position, this far from that point against its direction


@dataclass(frozen=True)
class Lighting:
    sun_dir: tuple[float, float, float]
    sun_rgb: tuple[float, float, float]
    ambient_rgb: tuple[float, float, float]
    sky_rgb: tuple[float, float, float]  # fill light from the sky
    sky_top: tuple[float, float, float]
    sky_bottom: tuple[float, float, float]
    shadow_softness: float  # MuJoCo light bulb radius, m (penumbra)
    headlight: float  # 0 = off
    overcast: bool


def _u(rng: np.random.Generator, r: tuple[float, float]) -> float:
    return float(rng.uniform(r[0], r[1])) if r[1] > r[0] else float(r[0])


def sample_lighting(rng: np.random.Generator, cfg) -> Lighting:
    """Draw one episode's light from a LightingConfig (simgen.scene.scenario_config)."""
    overcast = bool(rng.random() < cfg.overcast_share)
    elev = np.radians(_u(rng, cfg.sun_elevation_deg))
    azim = np.radians(_u(rng, cfg.sun_azimuth_deg))
    sun_dir = (-np.cos(elev) * np.cos(azim), -np.cos(elev) * np.sin(azim), -np.sin(elev))
    # time of day: a low sun is warmer (morning, evening) and weaker
    low = 1.0 - float(np.sin(elev))
    warmth = _u(rng, cfg.sun_warmth) + 0.2 * low
    intensity = _u(rng, cfg.sun_intensity) * (1.0 - 0.3 * low)
    ambient = _u(rng, cfg.ambient)
    sky = _u(rng, cfg.sky_intensity)
    softness = _u(rng, cfg.shadow_softness)
    if overcast:  # the sun behind clouds: weak direct light, strong even sky light, very soft shadows
        intensity *= 0.25
        ambient = min(1.0, ambient * 1.5)
        sky *= 1.8
        softness = max(softness, 0.8)
        warmth *= 0.3
    sun_rgb = tuple(float(np.clip(intensity * (1 + k * warmth), 0, 1)) for k in (1.0, 0.35, -0.9))
    sky_tint = (1.0 - 0.3 * warmth, 1.0, 1.0 + 0.3 * max(0.0, 0.2 - warmth))
    grey = 0.75 if overcast else 0.0
    top = tuple(float(np.clip((1 - grey) * c + grey * 0.72, 0, 1)) for c in (0.35, 0.55, 0.88))
    bottom = tuple(float(np.clip((1 - grey) * c + grey * 0.8 + 0.15 * warmth * k, 0, 1))
                   for c, k in zip((0.8, 0.85, 0.92), (1.0, 0.3, -0.8), strict=True))
    return Lighting(
        sun_dir=tuple(float(c) for c in sun_dir),
        sun_rgb=sun_rgb,
        ambient_rgb=tuple(float(np.clip(ambient * c, 0, 1)) for c in sky_tint),
        sky_rgb=tuple(float(np.clip(sky * c, 0, 1)) for c in sky_tint),
        sky_top=top,
        sky_bottom=bottom,
        shadow_softness=0.3 * softness,
        headlight=float(cfg.headlight_intensity) if cfg.headlight else 0.0,
        overcast=overcast,
    )


def apply_lighting(env: EnvironmentParams, light: Lighting) -> EnvironmentParams:
    """`env` with the light of `light` (everything else unchanged)."""
    return replace(
        env,
        sun_dir=light.sun_dir,
        sun_rgb=light.sun_rgb,
        ambient_rgb=light.ambient_rgb,
        sky_fill_rgb=light.sky_rgb,
        sky_top=light.sky_top,
        sky_bottom=light.sky_bottom,
        shadow_softness=light.shadow_softness,
        headlight=light.headlight,
    )


def sun_position(sun_dir, cam_position, cam_forward) -> np.ndarray:
    """Where the directional sun goes for one frame: MuJoCo centres a directional light's shadow map
    (+-SHADOW_CLIP * extent metres) on the light's axis through its position, so the axis goes through the ground
    SHADOW_FOCUS_M in front of the camera; a fixed position leaves the people without shadows once a low sun's
    axis meets the ground far away. Light only: nothing here changes a label."""
    f = np.array([cam_forward[0], cam_forward[1], 0.0])
    n = float(np.linalg.norm(f))
    f = f / n if n > 1e-6 else np.zeros(3)
    focus = np.array([cam_position[0], cam_position[1], 0.0]) + SHADOW_FOCUS_M * f
    d = np.asarray(sun_dir, float)
    return focus - SUN_DISTANCE_M * d / max(float(np.linalg.norm(d)), 1e-9)
