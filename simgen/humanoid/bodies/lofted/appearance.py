"""Appearance of a humanoid: skin, hair, clothing colours and procedural textures.

Clothing regions are skin, hair, eyes, shirt, trousers and shoes; every visual geom of the body takes
the material of one region (``part_regions``). Patterns use MuJoCo builtin textures only, so the model
still serialises to plain MJCF: a 2x2 checker texture or a flat texture with random marks (noise).
The pattern scale lives in the mesh texture coordinates (``garment_texcoords``; MuJoCo ignores a
material's texrepeat on meshes with explicit texture coordinates): v follows the rest-pose height in
metres, so stripes line up across body parts; u runs around each part a whole number of times so the
seam is invisible; stripes pin u (vstripes pin v) to the middle of one checker column.
"""

from __future__ import annotations

import colorsys
from dataclasses import asdict, dataclass

import numpy as np

PATTERNS: tuple[str, ...] = ("plain", "stripes", "vstripes", "checks", "noise")
HAIR_STYLES: tuple[str, ...] = ("short", "long", "bun", "bald")
SLEEVES: tuple[str, ...] = ("short", "long")
LEGWEAR: tuple[str, ...] = ("long", "shorts")
REGIONS: tuple[str, ...] = ("skin", "hair", "eyes", "shirt", "trousers", "shoes")

RGB = tuple[float, float, float]


def _check_rgb(name: str, rgb: RGB) -> None:
    if len(rgb) != 3 or not all(0.0 <= float(c) <= 1.0 for c in rgb):
        raise ValueError(f"{name} must be three values in [0, 1], got {rgb!r}")


@dataclass(frozen=True)
class Garment:
    """A piece of clothing: base colour, second colour for patterns, pattern name and repeats per metre."""

    rgb: RGB
    rgb2: RGB = (1.0, 1.0, 1.0)
    pattern: str = "plain"
    repeat: int = 1

    def __post_init__(self) -> None:
        _check_rgb("Garment.rgb", self.rgb)
        _check_rgb("Garment.rgb2", self.rgb2)
        if self.pattern not in PATTERNS:
            raise ValueError(f"Garment.pattern {self.pattern!r} is not one of {PATTERNS}")
        if not 1 <= int(self.repeat) <= 64:
            raise ValueError(f"Garment.repeat must be in [1, 64], got {self.repeat}")


@dataclass(frozen=True)
class Appearance:
    """Everything that colours one actor."""

    skin_rgb: RGB = (0.85, 0.66, 0.53)
    hair_rgb: RGB = (0.12, 0.08, 0.05)
    hair_style: str = "short"
    eye_rgb: RGB = (0.06, 0.05, 0.05)
    shirt: Garment = Garment((0.2, 0.35, 0.7))
    trousers: Garment = Garment((0.15, 0.15, 0.2))
    shoes_rgb: RGB = (0.1, 0.1, 0.1)
    sleeves: str = "long"
    legwear: str = "long"

    def __post_init__(self) -> None:
        for name in ("skin_rgb", "hair_rgb", "eye_rgb", "shoes_rgb"):
            _check_rgb(f"Appearance.{name}", getattr(self, name))
        for name, allowed in (("hair_style", HAIR_STYLES), ("sleeves", SLEEVES), ("legwear", LEGWEAR)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"Appearance.{name} {getattr(self, name)!r} is not one of {allowed}")

    def signature(self) -> tuple:
        """A hashable summary (colours quantised to 1/64) that tells appearances apart."""

        def q(rgb: RGB) -> tuple[int, ...]:
            return tuple(int(round(c * 64)) for c in rgb)

        def g(x: Garment) -> tuple:
            return (q(x.rgb), q(x.rgb2) if x.pattern != "plain" else None, x.pattern, x.repeat)

        return (
            q(self.skin_rgb),
            q(self.hair_rgb),
            self.hair_style,
            g(self.shirt),
            g(self.trousers),
            q(self.shoes_rgb),
            self.sleeves,
            self.legwear,
        )

    def to_dict(self) -> dict:
        return asdict(self)


def part_regions(appearance: Appearance) -> dict[str, str]:
    """Region (material) of every visual body part, by part name without side prefix."""
    return {
        "pelvis": "trousers",
        "lumbar": "shirt",
        "chest": "shirt",
        "neck": "skin",
        "head": "skin",
        "upper_arm": "shirt",
        "forearm": "shirt" if appearance.sleeves == "long" else "skin",
        "hand": "skin",
        "thigh": "trousers",
        "shin": "trousers" if appearance.legwear == "long" else "skin",
        "foot": "shoes",
        "toes": "shoes",
    }


def _hsv(h: float, s: float, v: float) -> RGB:
    r, g, b = colorsys.hsv_to_rgb(h % 1.0, float(np.clip(s, 0, 1)), float(np.clip(v, 0, 1)))
    return (r, g, b)


_SKIN_LIGHT = np.array([0.96, 0.80, 0.69])
_SKIN_DARK = np.array([0.30, 0.19, 0.13])
_HAIR = [
    (0.05, 0.04, 0.04),
    (0.18, 0.11, 0.06),
    (0.35, 0.22, 0.12),
    (0.75, 0.6, 0.35),
    (0.5, 0.2, 0.08),
    (0.55, 0.55, 0.55),
    (0.85, 0.85, 0.82),
]
_TROUSER_BASE = [(0.16, 0.24, 0.42), (0.08, 0.08, 0.09), (0.55, 0.48, 0.34), (0.35, 0.36, 0.38), (0.25, 0.2, 0.15)]


def _jitter(rng: np.random.Generator, rgb: RGB | np.ndarray, amount: float) -> RGB:
    # mostly a brightness change (keeps the hue of dark colours), plus a small per-channel shift
    base = np.asarray(rgb, dtype=np.float64) * (1.0 + rng.normal(0.0, 4.0 * amount))
    c = np.clip(base + rng.normal(0.0, 0.25 * amount, 3), 0.0, 1.0)
    return (float(c[0]), float(c[1]), float(c[2]))


def _garment(rng: np.random.Generator, base: RGB, patterns: tuple[str, ...], weights: tuple[float, ...]) -> Garment:
    pattern = str(rng.choice(patterns, p=np.asarray(weights) / np.sum(weights)))
    h2, s2, v2 = rng.random(), rng.uniform(0.0, 0.8), rng.uniform(0.2, 1.0)
    repeat = int(rng.integers(5, 17)) if pattern in ("stripes", "vstripes", "checks") else int(rng.integers(2, 5))
    return Garment(base, _hsv(h2, s2, v2), pattern, repeat)


def sample_appearance(seed: int | np.random.Generator) -> Appearance:
    """Draw a random appearance; deterministic for an integer seed."""
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    t = rng.beta(1.3, 1.3)
    skin = _jitter(rng, _SKIN_LIGHT + (_SKIN_DARK - _SKIN_LIGHT) * t, 0.025)
    hair_idx = int(rng.choice(len(_HAIR), p=[0.3, 0.25, 0.15, 0.12, 0.05, 0.08, 0.05]))
    hair = _jitter(rng, _HAIR[hair_idx], 0.03)
    style = str(rng.choice(HAIR_STYLES, p=[0.45, 0.3, 0.12, 0.13]))
    shirt_base = _hsv(rng.random(), rng.uniform(0.0, 0.9), rng.uniform(0.15, 0.95))
    for _ in range(8):  # a shirt in the skin's colour would read as a bare torso
        if np.linalg.norm(np.subtract(shirt_base, skin)) > 0.25:
            break
        shirt_base = _hsv(rng.random(), rng.uniform(0.0, 0.9), rng.uniform(0.15, 0.95))
    shirt = _garment(rng, shirt_base, PATTERNS, (0.45, 0.2, 0.08, 0.12, 0.15))
    if rng.random() < 0.7:
        trousers_base = _jitter(rng, _TROUSER_BASE[int(rng.integers(len(_TROUSER_BASE)))], 0.04)
    else:
        trousers_base = _hsv(rng.random(), rng.uniform(0.0, 0.7), rng.uniform(0.1, 0.8))
    trousers = _garment(rng, trousers_base, ("plain", "noise", "checks", "stripes"), (0.6, 0.3, 0.06, 0.04))
    shoes = _jitter(rng, (0.08, 0.08, 0.08) if rng.random() < 0.6 else (0.9, 0.9, 0.88), 0.05)
    return Appearance(
        skin_rgb=skin,
        hair_rgb=hair,
        hair_style=style,
        eye_rgb=_jitter(rng, (0.07, 0.05, 0.04), 0.01),
        shirt=shirt,
        trousers=trousers,
        shoes_rgb=shoes,
        sleeves=str(rng.choice(SLEEVES, p=[0.4, 0.6])),
        legwear=str(rng.choice(LEGWEAR, p=[0.75, 0.25])),
    )


def lofted_appearance(seed: int, body: object | None = None) -> Appearance:
    """The registry's appearance of a seed (``sample_appearance``); a lofted appearance does not depend on the body."""
    return sample_appearance(seed)


def garment_texcoords(garment: Garment, vertices: np.ndarray, around_u: np.ndarray, rest_z: float) -> np.ndarray:
    """Texture coordinates (N, 2) of a lofted part for a patterned garment.

    vertices are in the part's body frame, around_u is the loft's around coordinate (0..1) and rest_z the
    body origin's rest-pose height. One texture repeat (a 2x2 checker) spans 1/garment.repeat metres.
    """
    v = (np.asarray(vertices)[:, 2] + rest_z) * garment.repeat
    extent = np.ptp(np.asarray(vertices)[:, :2], axis=0)
    perimeter = np.pi * 0.5 * float(extent.sum())
    u = np.asarray(around_u) * max(1, round(perimeter * garment.repeat))
    if garment.pattern == "stripes":
        u = np.full_like(u, 0.25)
    elif garment.pattern == "vstripes":
        v = np.full_like(v, 0.25)
    return np.stack([u, v], axis=-1)


def add_materials(spec: object, appearance: Appearance) -> dict[str, str]:
    """Add one material (and texture where patterned) per region to an ``mujoco.MjSpec``; region -> name."""
    import mujoco

    names: dict[str, str] = {}

    def plain(region: str, rgb: RGB, specular: float, shininess: float) -> None:
        spec.add_material(name=f"mat_{region}", rgba=[*rgb, 1.0], specular=specular, shininess=shininess)  # type: ignore[attr-defined]
        names[region] = f"mat_{region}"

    plain("skin", appearance.skin_rgb, 0.25, 0.3)
    plain("hair", appearance.hair_rgb, 0.15, 0.2)
    plain("eyes", appearance.eye_rgb, 0.6, 0.8)
    plain("shoes", appearance.shoes_rgb, 0.3, 0.4)
    for region, garment in (("shirt", appearance.shirt), ("trousers", appearance.trousers)):
        if garment.pattern == "plain":
            plain(region, garment.rgb, 0.05, 0.1)
            continue
        tex = f"tex_{region}"
        common = {"name": tex, "type": mujoco.mjtTexture.mjTEXTURE_2D, "width": 64, "height": 64}
        if garment.pattern == "noise":
            spec.add_texture(  # type: ignore[attr-defined]
                **common,
                builtin=mujoco.mjtBuiltin.mjBUILTIN_FLAT,
                rgb1=list(garment.rgb),
                rgb2=list(garment.rgb),
                mark=mujoco.mjtMark.mjMARK_RANDOM,
                random=0.35,
                markrgb=list(garment.rgb2),
            )
        else:
            spec.add_texture(  # type: ignore[attr-defined]
                **common, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, rgb1=list(garment.rgb), rgb2=list(garment.rgb2)
            )
        mat = spec.add_material(name=f"mat_{region}", rgba=[1, 1, 1, 1], specular=0.05, shininess=0.1)  # type: ignore[attr-defined]
        mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex
        names[region] = f"mat_{region}"
    return names
