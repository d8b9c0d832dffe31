"""An Anny body: Anny's six phenotypes and a uniform scale (``AnnyBody``), and drawing one for a seed.

``sample_anny_body`` draws ages, sexes, builds and heights from growth charts; ``fit_stature`` solves the stature
phenotype (and, where that is not enough, the scale) for a height. The mesh itself is built by
``simgen.humanoid.bodies.anny.build``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, fields

import numpy as np

from simgen.humanoid.bodies.anny.basis import PHENOTYPES, check_phenotype, load_basis
from simgen.humanoid.bodies.anny.build import build_anny
from simgen.humanoid.joints import DEFAULT_JOINT_LIMITS, sample_joint_limits, validate_joint_limits

#: Allowed uniform scale of a mesh (the phenotype gives the height; the scale only fine-tunes it).
SCALE_RANGE = (0.8, 1.25)
#: Standing height range of sampled bodies (m).
HEIGHT_RANGE = (1.0, 2.1)


@dataclass(frozen=True)
class AnnyBody:
    """An Anny body: Anny's phenotypes (each in [0, 1]) and a uniform scale of its mesh.

    gender: 0 male .. 1 female; age: 0 baby (~1 year), 1/3 child (~11), 2/3 young adult (~25), 1 old (~90);
    muscle, weight: 0 min .. 1 max; stature: Anny's ``height`` phenotype (0 short .. 1 tall for the age);
    proportions: 0 ideal .. 1 uncommon. ``height`` is the resulting standing height in metres. joint_limits as
    in ``BodyParams`` (side-less hinge name -> degrees).
    """

    gender: float = 0.5
    age: float = 0.67
    muscle: float = 0.5
    weight: float = 0.5
    stature: float = 0.5
    proportions: float = 0.5
    scale: float = 1.0
    joint_limits: dict[str, tuple[float, float]] = field(default_factory=lambda: dict(DEFAULT_JOINT_LIMITS))

    def __post_init__(self) -> None:
        check_phenotype(self.phenotype())
        if not (isinstance(self.scale, (int, float)) and SCALE_RANGE[0] <= self.scale <= SCALE_RANGE[1]):
            raise ValueError(f"AnnyBody.scale={self.scale!r} is outside [{SCALE_RANGE[0]}, {SCALE_RANGE[1]}]")
        validate_joint_limits(self.joint_limits, "AnnyBody")

    def phenotype(self) -> dict[str, float]:
        """Anny's phenotype values (``stature`` is Anny's ``height``)."""
        names = dict(zip(PHENOTYPES, ("gender", "age", "muscle", "weight", "stature", "proportions"), strict=True))
        return {k: getattr(self, v) for k, v in names.items()}

    def shape_key(self) -> tuple[float, ...]:
        """What the mesh depends on (the joint limits do not change it)."""
        return (self.gender, self.age, self.muscle, self.weight, self.stature, self.proportions, self.scale)

    @property
    def height(self) -> float:
        """Standing height (m): soles to the top of the head."""
        return _height(self.shape_key())

    @property
    def mass(self) -> float:
        """Total mass in kg (the mesh volume at the density of the human body)."""
        return build_anny(self).skeleton.mass

    def to_dict(self) -> dict[str, object]:
        """Plain data (``"model": "anny"``, the fields, joint limits as lists); ``from_dict`` reads it back."""
        out: dict[str, object] = {"model": "anny"}
        out.update({f.name: getattr(self, f.name) for f in fields(self) if f.name != "joint_limits"})
        out["joint_limits"] = {k: [float(a), float(b)] for k, (a, b) in sorted(self.joint_limits.items())}
        return out

    @classmethod
    def from_dict(cls, data: dict) -> AnnyBody:
        """The body of ``to_dict``'s data (``model`` and a ``height_m`` note are ignored)."""
        d = {k: v for k, v in data.items() if k not in ("model", "height_m")}
        if "joint_limits" in d:
            d["joint_limits"] = {k: tuple(v) for k, v in d["joint_limits"].items()}
        return cls(**d)


@functools.lru_cache(maxsize=4096)
def _height(shape_key: tuple[float, ...]) -> float:
    g, a, m, w, h, p, scale = shape_key
    z = load_basis().vertex_heights(dict(zip(PHENOTYPES, (g, a, m, w, h, p), strict=True))) * scale
    return float(z.max() - z.min())


_AGE_YEARS, _AGE_VALUES = [1.0, 11.0, 25.0, 90.0], [0.0, 1 / 3, 2 / 3, 1.0]  # MakeHuman's anchors


def anny_age(years: float) -> float:
    """Anny's age value for an age in years (anchors 1, 11, 25 and 90 years at 0, 1/3, 2/3 and 1, MakeHuman's)."""
    return float(np.interp(years, _AGE_YEARS, _AGE_VALUES))


def age_years(age: float) -> float:
    """The inverse of :func:`anny_age`: years of an Anny age value."""
    return float(np.interp(age, _AGE_VALUES, _AGE_YEARS))


_GROWTH_YEARS = np.array([3, 4, 6, 8, 10, 12, 14, 16, 18], dtype=float)
_GROWTH_M = {  # mean standing height by age (m), rounded from common growth charts
    "male": np.array([0.96, 1.03, 1.16, 1.28, 1.39, 1.50, 1.64, 1.74, 1.76]),
    "female": np.array([0.95, 1.02, 1.15, 1.28, 1.38, 1.51, 1.60, 1.62, 1.63]),
}


def _target_height(rng: np.random.Generator, years: float, female: bool) -> float:
    sex = "female" if female else "male"
    if years < 18:
        mean = float(np.interp(years, _GROWTH_YEARS, _GROWTH_M[sex]))
        h = rng.normal(mean, 0.045 * mean)
    else:
        h = rng.normal(1.63 if female else 1.77, 0.07) - 0.0015 * max(0.0, years - 50.0)
    return float(np.clip(h, HEIGHT_RANGE[0], HEIGHT_RANGE[1]))


def sample_anny_body(seed: int | np.random.Generator) -> AnnyBody:
    """Draw a body: ~20% children (3-17 years), adults 18-85, both sexes and androgynous builds, all weights and
    muscle tones; the stature phenotype (and, only where that is not enough, the scale) gives a height drawn
    from growth charts for the age and sex (1.0-2.1 m). Deterministic for an integer seed."""
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    child = rng.random() < 0.2
    years = float(rng.uniform(3.0, 17.0)) if child else 18.0 + 67.0 * float(rng.beta(1.6, 2.4))
    female = bool(rng.random() < 0.5)
    gender = float(np.clip(rng.normal(0.9 if female else 0.1, 0.08), 0.0, 1.0))
    muscle = float(np.clip(rng.beta(2.0, 2.0) * (0.8 if child else 1.0), 0.0, 1.0))
    weight = float(np.clip(rng.beta(2.0, 2.6 if child else 2.0), 0.0, 1.0))
    proportions = float(np.clip(rng.beta(1.3, 3.0), 0.0, 1.0))
    target = _target_height(rng, years, female)
    limits = sample_joint_limits(rng, child)
    pheno = {"gender": gender, "age": anny_age(years), "muscle": muscle, "weight": weight, "proportions": proportions}
    stature, scale = fit_stature(pheno, target)
    return AnnyBody(
        gender=gender,
        age=pheno["age"],
        muscle=muscle,
        weight=weight,
        stature=stature,
        proportions=proportions,
        scale=scale,
        joint_limits=limits,
    )


def fit_stature(phenotype: dict[str, float], target_m: float) -> tuple[float, float]:
    """(stature, scale) giving a standing height of ``target_m`` for the other phenotypes: the rest shape is linear
    in the stature phenotype (two anchors), so the height is solved by bisection; the scale makes up the rest
    where the phenotype's range ends (within SCALE_RANGE)."""
    basis = load_basis()
    z = [basis.vertex_heights({**phenotype, "height": h}) for h in (0.0, 1.0)]

    def height(h: float) -> float:
        zz = z[0] + h * (z[1] - z[0])
        return float(zz.max() - zz.min())

    lo, hi = 0.0, 1.0
    if height(lo) >= target_m:
        hi = lo
    elif height(hi) <= target_m:
        lo = hi
    else:
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if height(mid) < target_m else (lo, mid)
    stature = 0.5 * (lo + hi)
    scale = float(np.clip(target_m / height(stature), *SCALE_RANGE))
    return float(stature), (1.0 if abs(scale - 1.0) < 1e-9 else scale)
