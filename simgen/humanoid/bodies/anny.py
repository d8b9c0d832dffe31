"""Anny bodies: a MakeHuman-derived mesh (Anny, CC0 data) skinned to the simulated skeleton.

An ``AnnyBody`` is a phenotype (Anny's six default phenotypes, each in [0, 1]) and a uniform scale. Building it
(``build_anny``) evaluates the shipped rest-shape basis (``anny_basis``) and derives everything else from that
mesh, so joint labels sit where the mesh's joints are:

- the skeleton's joint centres are Anny's bone heads (hips, knees, ankles, toe bases, shoulders, elbows, wrists,
  spine, neck, head); Anny's 104 bones map onto the skeleton's 21 bodies, the twist bones, spine subdivisions,
  clavicles, fingers and toes merged into the body that moves them (``BONE_BODY``);
- the face sites (nose, eyes, ears) and the head top come from mesh vertices, a few millimetres inside the
  surface; the foot and hand ends from the toe and finger bones;
- collision geoms (for inverse kinematics, ground contact and falls) are fitted to each body's vertices, the
  mass is the mesh volume at the density of the human body, spread with the de Leva segment shares.

Anny's own rest pose (arms down at ~45 degrees, elbows a little bent) is the skin's bind configuration: every
skeleton body has a bind pose there, its -z axis along its segment for the limbs, so the skeleton's rest pose
(all hinges 0: upright, arms hanging, see ``simgen.humanoid.joints``) follows by linear blend skinning like any
other pose. The surface is one MuJoCo ``<skin>`` per skeleton body (triangles go to the body that dominates
their weights), so a rendered pixel tells the labeller which body part it shows, as a geom does for the lofted
body. The bodies' vertex weights are the sums of Anny's weights of the bones merged into them: skinned with the
skeleton's body poses, the vertices equal Anny's own linear blend skinning of the same pose (merged bones at
identity relative to their body).

Frames: the skeleton's, metres, z up, facing +x, the body's left at +y, soles at z = 0 in the rest pose.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
from dataclasses import dataclass, field, fields

import numpy as np

from simgen.humanoid.bodies.anny_basis import PHENOTYPES, AnnyBasis, check_phenotype, load_basis
from simgen.humanoid.joints import DEFAULT_JOINT_LIMITS
from simgen.humanoid.skeleton import (
    BODY_NAMES,
    BODY_TREE,
    MASS_SHARES,
    VISUAL_GROUP,
    Collider,
    Skeleton,
    body_part,
)

#: Density of the human body (kg/m^3) for the mass from the mesh volume.
BODY_DENSITY = 985.0
#: Anny's frame -> the skeleton's: x forward = Anny's -y, y left = Anny's +x, z up.
ANNY_TO_SKELETON = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
#: Allowed uniform scale of a mesh (the phenotype gives the height; the scale only fine-tunes it).
SCALE_RANGE = (0.8, 1.25)
#: Standing height range of sampled bodies (m).
HEIGHT_RANGE = (1.0, 2.1)
SIDES = ("left", "right")
_SIDE_SUFFIX = {".L": "left", ".R": "right"}


def bone_body(label: str) -> str:
    """The skeleton body an Anny bone is merged into (``upperarm02.L`` -> ``left_upper_arm``)."""
    base, side = label, ""
    for suffix, s in _SIDE_SUFFIX.items():
        if label.endswith(suffix):
            base, side = label[: -len(suffix)], s
    central = {
        "root": "pelvis",
        "spine05": "pelvis",
        "spine04": "lumbar",
        "spine03": "lumbar",
        "spine02": "chest",
        "spine01": "chest",
        "neck01": "neck",
        "neck02": "neck",
        "neck03": "neck",
        "head": "head",
    }
    if not side:
        if base in central:
            return central[base]
        raise ValueError(f"Anny bone {label!r} has no skeleton body")
    sided = (
        ("pelvis", "pelvis"),
        ("clavicle", "chest"),
        ("shoulder", "chest"),
        ("upperarm", "upper_arm"),
        ("lowerarm", "forearm"),
        ("wrist", "hand"),
        ("finger", "hand"),
        ("metacarpal", "hand"),
        ("upperleg", "thigh"),
        ("lowerleg", "shin"),
        ("foot", "foot"),
        ("toe", "toes"),
        ("eye", "head"),
    )
    for prefix, body in sided:
        if base.startswith(prefix):
            return body if body in ("pelvis", "chest", "head") else f"{side}_{body}"
    raise ValueError(f"Anny bone {label!r} has no skeleton body")


# --- the body -------------------------------------------------------------------------------------------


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
        from simgen.humanoid.body import validate_joint_limits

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
        return build_anny(self).skeleton.mass

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {"model": "anny"}
        out.update({f.name: getattr(self, f.name) for f in fields(self) if f.name != "joint_limits"})
        out["joint_limits"] = {k: [float(a), float(b)] for k, (a, b) in sorted(self.joint_limits.items())}
        return out

    @classmethod
    def from_dict(cls, data: dict) -> AnnyBody:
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
    flex = float(rng.uniform(0.85, 1.1)) * (1.08 if child else 1.0)
    limits = {
        k: (max(-180.0, lo * flex) if lo < 0 else lo, min(180.0, hi * flex) if hi > 0 else hi)
        for k, (lo, hi) in DEFAULT_JOINT_LIMITS.items()
    }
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


# --- building --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class AnnyBuild:
    """A built Anny body, in the skeleton's frame (metres).

    bind_vertices: Anny's rest pose (the skin's bind configuration); bind_pos / bind_rot: the world pose of every
    skeleton body (BODY_NAMES order) in that configuration; weights / weight_body: per vertex the bodies that move
    it and their weights (rows sum to 1); rest_vertices: the skeleton's rest pose (all hinges 0); skeleton: joint
    centres, sites, colliders, mass; body_mesh: the rest-pose surface for appearance (a looks BodyMesh).
    """

    bind_vertices: np.ndarray  # (V, 3)
    bind_pos: np.ndarray  # (21, 3)
    bind_rot: np.ndarray  # (21, 3, 3), columns = the body's axes in the world
    weights: np.ndarray  # (V, K) float64
    weight_body: np.ndarray  # (V, K) int64 into BODY_NAMES
    rest_vertices: np.ndarray  # (V, 3)
    skeleton: Skeleton
    body_mesh: object
    height: float

    def rest_transform(self) -> tuple[np.ndarray, np.ndarray]:
        """Per body (R, t) taking bind coordinates to the rest pose: x_rest = R x_bind + t."""
        rest = self.skeleton.rest_positions()
        R = np.transpose(self.bind_rot, (0, 2, 1))
        t = np.array([rest[b] for b in BODY_NAMES]) - np.einsum("bij,bj->bi", R, self.bind_pos)
        return R, t


def _unit(v: np.ndarray) -> np.ndarray:
    return v / max(float(np.linalg.norm(v)), 1e-12)


def _frame(z_axis: np.ndarray, x_hint: np.ndarray) -> np.ndarray:
    """Rotation (columns x, y, z) with the given z axis and x as close to x_hint as possible."""
    z = _unit(z_axis)
    y = _unit(np.cross(z, x_hint))
    return np.stack([np.cross(y, z), y, z], axis=1)


@functools.lru_cache(maxsize=1)
def _topology() -> dict[str, np.ndarray]:
    """Phenotype-independent facts: bone -> body map, merged weights, landmark vertex sets."""
    basis = load_basis()
    labels = basis.bone_labels
    body_index = np.array([BODY_NAMES.index(bone_body(lab)) for lab in labels])
    nv = basis.num_vertices
    dense = np.zeros((nv, len(BODY_NAMES)))
    np.add.at(
        dense,
        (np.repeat(np.arange(nv), basis.bone_indices.shape[1]), body_index[basis.bone_indices].ravel()),
        basis.bone_weights.ravel(),
    )
    k = int((dense > 0).sum(axis=1).max())
    order = np.argsort(-dense, axis=1)[:, :k]
    w = np.take_along_axis(dense, order, axis=1)
    w /= w.sum(axis=1, keepdims=True)
    dominant = order[:, 0]
    mean_v, mean_b = _to_skeleton_frame(*basis.rest_shape({p: 0.5 for p in PHENOTYPES}))
    return {
        "body_index": body_index,
        "weights": w,
        "weight_body": order,
        "dominant": dominant,
        **_landmark_vertices(basis, mean_v, mean_b),
    }


def _to_skeleton_frame(v: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return v @ ANNY_TO_SKELETON.T, b @ ANNY_TO_SKELETON.T


def _landmark_vertices(basis: AnnyBasis, v: np.ndarray, b: np.ndarray) -> dict[str, np.ndarray]:
    """Vertex index sets of the face landmarks, chosen once on the mean body (they move with every phenotype)."""
    part = basis.vertex_part
    names = basis.part_names
    labels = basis.bone_labels
    head = np.flatnonzero(part == names.index("head"))
    hv = v[head]
    eye_z = 0.5 * (b[labels.index("eye.L"), 2] + b[labels.index("eye.R"), 2])
    mid = head[np.abs(hv[:, 1]) < 0.004]
    nose = mid[np.argmax(v[mid, 0])]
    below_nose = mid[v[mid, 2] < v[nose, 2] - 0.01]
    front = below_nose[v[below_nose, 0] > v[nose, 0] - 0.08]
    chin = front[np.argmin(v[front, 2])]
    lips = front[np.abs(v[front, 2] - 0.5 * (v[nose, 2] + v[chin, 2])) < 0.012]
    mouth = lips[np.argmax(v[lips, 0])]
    top = head[np.argmax(hv[:, 2])]
    out = {"nose": np.array([nose]), "chin": np.array([chin]), "mouth": np.array([mouth]), "head_top": np.array([top])}
    # the ears: head vertices beyond the skull's half-width (measured above the ears), around eye height
    above = hv[(hv[:, 2] > eye_z + 0.02) & (hv[:, 2] < eye_z + 0.06)]
    skull = np.abs(above[:, 1]).max()
    for side, sign, eye_part in (("left", 1.0, "eye_front.L"), ("right", -1.0, "eye_front.R")):
        band = (hv[:, 2] > eye_z - 0.07) & (hv[:, 2] < eye_z + 0.015) & (sign * hv[:, 1] > skull + 0.002)
        out[f"{side}_ear"] = head[band]
        cornea = np.flatnonzero(part == names.index(eye_part))
        out[f"{side}_eye"] = cornea[np.argsort(-v[cornea, 0])[:3]]
    back = np.flatnonzero((part == names.index("body")) & (np.abs(v[:, 1]) < 0.004))
    neck_z = b[labels.index("neck01"), 2]
    near = back[np.abs(v[back, 2] - neck_z) < 0.015]
    out["spine_top"] = np.array([near[np.argmin(v[near, 0])]])
    return out


#: Bump when the build changes what a cached body holds.
BUILD_VERSION = 6


@functools.lru_cache(maxsize=16)
def _build_cached(shape_key: tuple[float, ...]) -> AnnyBuild:
    from simgen.humanoid import cache

    g, a, m, w, h, p, scale = shape_key
    body = AnnyBody(gender=g, age=a, muscle=m, weight=w, stature=h, proportions=p, scale=scale)
    key = {
        "model": "anny",
        "shape": [float(x) for x in shape_key],
        "basis": load_basis().version,
        "build": BUILD_VERSION,
    }
    return _assemble(cache.cached("bodies", key, lambda: _build_arrays(body)))


def build_anny(body: AnnyBody) -> AnnyBuild:
    """The built body: from memory, the disk cache (``simgen.humanoid.cache``) or built from the basis; the
    skeleton carries ``body``'s joint limits."""
    built = _build_cached(body.shape_key())
    if built.skeleton.joint_limits == body.joint_limits:
        return built
    import dataclasses

    return dataclasses.replace(
        built, skeleton=dataclasses.replace(built.skeleton, joint_limits=dict(body.joint_limits))
    )


def _skeleton_to_json(sk: Skeleton) -> dict:
    return {
        "offsets": sk.offsets,
        "sites": {j: [b, list(p)] for j, (b, p) in sk.sites.items()},
        "colliders": [dataclasses.asdict(c) for c in sk.colliders],
        "mass": sk.mass,
        "height": sk.height,
        "damping": sk.damping,
    }


def _skeleton_from_json(d: dict) -> Skeleton:
    colliders = tuple(
        Collider(
            c["name"],
            c["body"],
            c["kind"],
            float(c["mass"]),
            tuple(c["size"]),
            tuple(c["pos"]),
            tuple(c["fromto"]) if c["fromto"] is not None else None,
        )
        for c in d["colliders"]
    )
    return Skeleton(
        {k: tuple(v) for k, v in d["offsets"].items()},
        {j: (b, tuple(p)) for j, (b, p) in d["sites"].items()},
        colliders,
        dict(DEFAULT_JOINT_LIMITS),
        float(d["mass"]),
        float(d["height"]),
        float(d["damping"]),
    )


def _build_arrays(body: AnnyBody) -> dict[str, np.ndarray]:
    """What a cached body holds (plain arrays; the skeleton and landmark names as JSON bytes)."""
    b = _build(body)
    meta = {"skeleton": _skeleton_to_json(b.skeleton), "landmarks": sorted(b.body_mesh.landmarks), "height": b.height}
    return {
        "bind_vertices": b.bind_vertices,
        "bind_pos": b.bind_pos,
        "bind_rot": b.bind_rot,
        "region": b.body_mesh.region,
        "landmarks": np.array([b.body_mesh.landmarks[k] for k in meta["landmarks"]], dtype=np.float32),
        "meta": np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8),
    }


def _assemble(a: dict[str, np.ndarray]) -> AnnyBuild:
    """An AnnyBuild from its cached arrays (the rest pose and the BodyMesh are recomputed: cheap)."""
    from simgen.humanoid.bodies.looks_adapter import mesh_module

    meta = json.loads(bytes(a["meta"]).decode())
    topo = _topology()
    basis = load_basis()
    skeleton = _skeleton_from_json(meta["skeleton"])
    build = AnnyBuild(
        a["bind_vertices"],
        a["bind_pos"],
        a["bind_rot"],
        topo["weights"],
        topo["weight_body"],
        a["bind_vertices"],
        skeleton,
        None,
        float(meta["height"]),
    )
    rest_v = _rest_vertices(build)
    mesh = mesh_module().BodyMesh(
        vertices=rest_v.astype(np.float32),
        faces=basis.faces,
        uv=basis.uv,
        face_uv=basis.face_uv,
        region=a["region"].astype(np.int16),
        landmarks={k: a["landmarks"][i] for i, k in enumerate(meta["landmarks"])},
        height=float(meta["height"]),
    )
    return dataclasses.replace(build, rest_vertices=rest_v, body_mesh=mesh)


def _rest_vertices(build: AnnyBuild) -> np.ndarray:
    """The mesh in the skeleton's rest pose (all hinges 0): linear blend skinning from the bind configuration."""
    R, t = build.rest_transform()
    local = np.einsum("vkij,vkj->vki", R[build.weight_body], build.bind_vertices[:, None, :]) + t[build.weight_body]
    return np.einsum("vk,vki->vi", build.weights, local)


def _build(body: AnnyBody) -> AnnyBuild:
    basis = load_basis()
    topo = _topology()
    labels = basis.bone_labels
    v_a, b_a = basis.rest_shape(body.phenotype())
    v, bh = _to_skeleton_frame(v_a * body.scale, b_a * body.scale)
    bone = {lab: bh[i] for i, lab in enumerate(labels)}
    hips = 0.5 * (bone["upperleg01.L"] + bone["upperleg01.R"])
    shift = np.array([-hips[0], -hips[1], -v[:, 2].min()])
    v = v + shift
    bone = {k: p + shift for k, p in bone.items()}
    height = float(v[:, 2].max())

    fwd = np.array([1.0, 0.0, 0.0])
    pos: dict[str, np.ndarray] = {}
    rot: dict[str, np.ndarray] = {}
    eye3 = np.eye(3)
    pos["pelvis"] = 0.5 * (bone["upperleg01.L"] + bone["upperleg01.R"])
    for name, lab in (("lumbar", "spine04"), ("chest", "spine02"), ("neck", "neck01"), ("head", "head")):
        pos[name] = bone[lab] * [1.0, 0.0, 1.0]  # on the midline
    for name in ("pelvis", "lumbar", "chest", "neck", "head"):
        rot[name] = eye3
    for side, s in (("left", ".L"), ("right", ".R")):
        sh, el, wr = bone["upperarm01" + s], bone["lowerarm01" + s], bone["wrist" + s]
        ua, fa = _unit(el - sh), _unit(wr - el)
        bend = math.degrees(math.acos(float(np.clip(ua @ fa, -1.0, 1.0))))
        if bend > 10.0:  # the elbow's own axis: flexion about -y takes the forearm towards +x
            y = -_unit(np.cross(ua, fa))
            r_ua = np.stack([np.cross(y, -ua), y, -ua], axis=1)
        else:
            r_ua = _frame(-ua, fwd)
        y = r_ua[:, 1]
        r_fa = np.stack([np.cross(y, -fa), y, -fa], axis=1)
        mcp = bone["finger3-1" + s]
        across = bone["finger2-1" + s] - bone["finger5-1" + s]  # towards the thumb side
        r_hand = _frame(-(mcp - wr), across)
        pos[f"{side}_upper_arm"], rot[f"{side}_upper_arm"] = sh, r_ua
        pos[f"{side}_forearm"], rot[f"{side}_forearm"] = el, r_fa
        pos[f"{side}_hand"], rot[f"{side}_hand"] = wr, r_hand
        hip, knee, ankle = bone["upperleg01" + s], bone["lowerleg01" + s], bone["foot" + s]
        toes = np.mean([bone[f"toe{i}-1{s}"] for i in range(1, 6)], axis=0)
        r_th = _frame(-(knee - hip), fwd)
        r_sh = _frame(-(ankle - knee), r_th[:, 0])
        along = (toes - ankle) * [1.0, 1.0, 0.0]
        r_ft = _frame(np.array([0.0, 0.0, 1.0]), along)
        pos[f"{side}_thigh"], rot[f"{side}_thigh"] = hip, r_th
        pos[f"{side}_shin"], rot[f"{side}_shin"] = knee, r_sh
        pos[f"{side}_foot"], rot[f"{side}_foot"] = ankle, r_ft
        pos[f"{side}_toes"], rot[f"{side}_toes"] = toes, r_ft
    bind_pos = np.array([pos[b] for b in BODY_NAMES])
    bind_rot = np.array([rot[b] for b in BODY_NAMES])

    offsets: dict[str, tuple[float, float, float]] = {}
    for name, parent in BODY_TREE:
        if parent is None:
            continue
        off = rot[parent].T @ (pos[name] - pos[parent])
        offsets[name] = (float(off[0]), float(off[1]), float(off[2]))
    # rest pose: straight legs below the hips, so the soles stand on z = 0 with every hinge at 0
    lengths = [np.linalg.norm(pos[f"left_{b}"] - pos[f"left_{a}"]) for a, b in (("thigh", "shin"), ("shin", "foot"))]
    feet = np.isin(topo["dominant"], [BODY_NAMES.index("left_foot"), BODY_NAMES.index("left_toes")])
    ankle_h = float(pos["left_foot"][2] - v[feet, 2].min())
    offsets["pelvis"] = (0.0, 0.0, ankle_h + float(sum(lengths)))
    for side in SIDES:  # keep the limbs' lengths exact: children hang along the parent's -z
        for child in ("forearm", "hand", "shin", "foot"):
            name = f"{side}_{child}"
            offsets[name] = (0.0, 0.0, -float(np.linalg.norm(offsets[name])))

    weights, weight_body = topo["weights"], topo["weight_body"]
    skeleton = _skeleton(body, v, bone, pos, rot, offsets, topo, height)
    build = AnnyBuild(v, bind_pos, bind_rot, weights, weight_body, v, skeleton, None, height)
    rest_v = _rest_vertices(build)
    mesh = _body_mesh(basis, topo, rest_v, skeleton, height)
    return AnnyBuild(v, bind_pos, bind_rot, weights, weight_body, rest_v, skeleton, mesh, height)


def _in_body(rot: dict[str, np.ndarray], pos: dict[str, np.ndarray], body: str, p: np.ndarray) -> tuple[float, ...]:
    q = rot[body].T @ (np.asarray(p, dtype=np.float64) - pos[body])
    return (float(q[0]), float(q[1]), float(q[2]))


def _toward(p: np.ndarray, target: np.ndarray, distance: float) -> np.ndarray:
    return p + _unit(target - p) * distance


def _skeleton(
    body: AnnyBody,
    v: np.ndarray,
    bone: dict[str, np.ndarray],
    pos: dict[str, np.ndarray],
    rot: dict[str, np.ndarray],
    offsets: dict[str, tuple[float, float, float]],
    topo: dict[str, np.ndarray],
    height: float,
) -> Skeleton:
    head_size = float(v[topo["head_top"][0], 2] - pos["head"][2]) / 0.15  # 1.0 for an adult head
    sites: dict[str, tuple[str, tuple[float, ...]]] = {
        "hip_center": ("pelvis", (0.0, 0.0, 0.0)),
        "neck": ("neck", (0.0, 0.0, 0.0)),
    }
    # the head joint (Anny's head bone head) lies near the back of the neck, for some bodies just outside it; its
    # label is the nearest point on the sagittal line through it that is inside the mesh with 5 mm to spare (the
    # winding number of the surface within 20 cm of it)
    faces = load_basis().faces
    near = faces[np.linalg.norm(v[faces].mean(axis=1) - pos["head"], axis=1) < 0.2 * max(head_size, 0.5)]
    for dx in (0.0, 0.005, 0.01, 0.015, 0.02, 0.025, 0.03, -0.005, -0.01):
        probes = pos["head"] + np.array([[dx + e, 0.0, 0.0] for e in (0.0, -0.005, 0.005)])
        if np.all(winding_number(probes, v, near) > 0.5):
            break
    else:
        dx = 0.0
    sites["head_lower"] = ("head", (float(dx), 0.0, 0.0))
    centre = 0.5 * (pos["pelvis"] + pos["neck"])
    spine_body = "chest" if centre[2] >= pos["chest"][2] else "lumbar"  # the trunk body it lies in
    sites["spine_center"] = (spine_body, _in_body(rot, pos, spine_body, centre))
    inner = pos["head"] + np.array([0.0, 0.0, 0.05 * head_size])  # a point well inside the skull
    top = v[topo["head_top"][0]]
    sites["head_upper"] = ("head", _in_body(rot, pos, "head", _toward(top, inner, 0.007 * head_size)))
    nose = v[topo["nose"][0]]
    sites["nose"] = ("head", _in_body(rot, pos, "head", _toward(nose, inner, 0.005 * head_size)))
    for side, s in (("left", ".L"), ("right", ".R")):
        cornea = v[topo[f"{side}_eye"]].mean(axis=0)
        sites[f"{side}_eye"] = ("head", _in_body(rot, pos, "head", _toward(cornea, bone["eye" + s], 0.003 * head_size)))
        ear = v[topo[f"{side}_ear"]].mean(axis=0)
        sites[f"{side}_ear"] = ("head", _in_body(rot, pos, "head", _toward(ear, inner, 0.008 * head_size)))
        for joint, b in (
            ("shoulder", "upper_arm"),
            ("elbow", "forearm"),
            ("wrist", "hand"),
            ("hip", "thigh"),
            ("knee", "shin"),
            ("ankle", "foot"),
        ):
            sites[f"{side}_{joint}"] = (f"{side}_{b}", (0.0, 0.0, 0.0))
        sites[f"{side}_hand_end"] = (f"{side}_hand", _in_body(rot, pos, f"{side}_hand", bone["finger3-3" + s]))
        sites[f"{side}_foot_end"] = (f"{side}_toes", _in_body(rot, pos, f"{side}_toes", bone["toe2-3" + s]))
    mass = BODY_DENSITY * _volume(v, load_basis().faces)
    colliders = _colliders(v, pos, rot, offsets, topo, mass)
    return Skeleton(offsets, sites, colliders, dict(body.joint_limits), mass, height)  # type: ignore[arg-type]


def winding_number(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Generalised winding number of points against a triangle mesh: ~1 inside (2 inside nested shells), ~0 out."""
    p = np.atleast_2d(points)[:, None, :]
    a, b, c = (vertices[faces[:, k]][None] - p for k in range(3))
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    det = np.einsum("pfi,pfi->pf", a, np.cross(b, c))
    den = la * lb * lc + np.einsum("pfi,pfi->pf", a, b) * lc + np.einsum("pfi,pfi->pf", b, c) * la
    den = den + np.einsum("pfi,pfi->pf", c, a) * lb
    return np.abs(np.arctan2(det, den).sum(axis=1) / (2 * np.pi))


def _volume(v: np.ndarray, faces: np.ndarray) -> float:
    t = v[faces]
    return abs(float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0))


def _colliders(
    v: np.ndarray,
    pos: dict[str, np.ndarray],
    rot: dict[str, np.ndarray],
    offsets: dict[str, tuple[float, float, float]],
    topo: dict[str, np.ndarray],
    mass: float,
) -> tuple[Collider, ...]:
    """Collision geoms fitted to the vertices each body dominates (in its bind frame)."""
    out = []
    dominant = topo["dominant"]
    for i, name in enumerate(BODY_NAMES):
        part = body_part(name)
        m = MASS_SHARES[part] * mass
        local = (v[dominant == i] - pos[name]) @ rot[name]
        lo, hi = np.percentile(local, 5, axis=0), np.percentile(local, 95, axis=0)
        if part in ("pelvis", "lumbar", "chest"):
            depth = 0.45 * (hi[0] - lo[0])
            half = max(0.2 * depth, 0.5 * (hi[1] - lo[1]) - depth)
            cx, cz = 0.5 * (hi[0] + lo[0]), float(np.median(local[:, 2]))
            out.append(Collider(name, name, "capsule", m, (depth, 0, 0), fromto=(cx, -half, cz, cx, half, cz)))
        elif part == "head":
            c = 0.5 * (hi + lo)
            out.append(Collider(name, name, "ellipsoid", m, tuple(0.5 * (hi - lo)), pos=tuple(c)))
        elif part in ("upper_arm", "forearm", "thigh", "shin", "neck", "hand"):
            # a capsule along the segment (upwards for the neck, down the -z axis for the limbs)
            radial = np.hypot(local[:, 0], local[:, 1])
            r = 0.8 * float(np.median(radial))
            if part == "neck":
                z0, z1 = 0.0, float(offsets["head"][2])
            elif part == "hand":
                length = 0.8 * float(-lo[2])
                z0, z1, r = -0.15 * length, -length, 0.35 * float(hi[0] - lo[0])
            else:
                child = {"upper_arm": "forearm", "forearm": "hand", "thigh": "shin", "shin": "foot"}[part]
                z0, z1 = 0.0, float(offsets[name.replace(part, child)][2])
            out.append(Collider(name, name, "capsule", m, (r, 0, 0), fromto=(0, 0, z0, 0, 0, z1)))
        else:  # feet and toes: boxes standing on the sole plane (both frames only yaw, so z is the world's)
            if part == "foot":
                x0, x1 = float(local[:, 0].min()), float(offsets[name.replace("foot", "toes")][0])
            else:
                x0, x1 = 0.0, float(np.percentile(local[:, 0], 98))
            side = name.split("_")[0]
            feet = np.isin(dominant, [BODY_NAMES.index(f"{side}_foot"), BODY_NAMES.index(f"{side}_toes")])
            bottom = float(v[feet, 2].min() - pos[name][2])
            hz = 0.5 * min(0.25 * (x1 - x0) + 0.01, 0.03)
            box = (0.5 * (x1 - x0), 0.5 * (hi[1] - lo[1]), hz)
            centre = (0.5 * (x0 + x1), 0.5 * (hi[1] + lo[1]), bottom + hz)
            out.append(Collider(name, name, "box", m, box, pos=centre))
    return tuple(out)


def _body_mesh(basis: AnnyBasis, topo: dict[str, np.ndarray], rest_v: np.ndarray, skeleton: Skeleton, height: float):
    """The looks BodyMesh of the rest pose: regions per vertex and the landmarks the interface lists."""
    from simgen.humanoid.bodies.looks_adapter import mesh_module

    mm = mesh_module()
    rest = skeleton.rest_positions()
    world = {j: np.asarray(rest[b]) + np.asarray(p) for j, (b, p) in skeleton.sites.items()}  # frames aligned
    lm = {
        "nose": rest_v[topo["nose"][0]],
        "chin": rest_v[topo["chin"][0]],
        "mouth": rest_v[topo["mouth"][0]],
        "head_top": rest_v[topo["head_top"][0]],
        "spine_top": rest_v[topo["spine_top"][0]],
        "neck": world["neck"],
        "pelvis": world["hip_center"],
    }
    for side in SIDES:
        lm[f"{side}_eye"] = rest_v[topo[f"{side}_eye"]].mean(axis=0)
        lm[f"{side}_ear"] = rest_v[topo[f"{side}_ear"]].mean(axis=0)
        for j in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle"):
            lm[f"{side}_{j}"] = world[f"{side}_{j}"]
        lm[f"{side}_toe"] = world[f"{side}_foot_end"]
    landmarks = {k: np.asarray(p, dtype=np.float32) for k, p in lm.items()}
    region = _regions(basis, topo, rest_v, landmarks, mm)
    return mm.BodyMesh(
        vertices=rest_v.astype(np.float32),
        faces=basis.faces,
        uv=basis.uv,
        face_uv=basis.face_uv,
        region=region,
        landmarks=landmarks,
        height=float(height),
    )


def _regions(basis: AnnyBasis, topo: dict[str, np.ndarray], v: np.ndarray, landmarks: dict, mm) -> np.ndarray:
    names = basis.part_names
    part = np.array(names)[basis.vertex_part]
    dominant = np.array(BODY_NAMES)[topo["dominant"]]
    ri = mm.REGION_INDEX
    out = np.full(len(v), ri["chest"], dtype=np.int16)
    by_body = {
        "pelvis": "pelvis",
        "neck": "neck",
        "head": "neck",  # body-part vertices the head bone dominates: the top of the neck
        **{f"{s}_{b}": f"{s}_{b}" for s in SIDES for b in ("upper_arm", "forearm", "hand", "thigh", "shin")},
        **{f"{s}_{b}": f"{s}_foot" for s in SIDES for b in ("foot", "toes")},
    }
    for b, r in by_body.items():
        out[(part == "body") & (dominant == b)] = ri[r]
    trunk = (part == "body") & np.isin(dominant, ["lumbar", "chest"])
    out[trunk] = mm.split_torso(v[trunk], landmarks)
    head = part == "head"
    out[head] = np.where(mm.split_face(v[head], landmarks), ri["face"], ri["head"])
    for p, r in (
        ("hand.L", "left_hand"),
        ("hand.R", "right_hand"),
        ("foot.L", "left_foot"),
        ("foot.R", "right_foot"),
        ("mouth_cavity", "mouth_inside"),
        ("tongue", "mouth_inside"),
    ):
        out[part == p] = ri[r]
    out[np.char.startswith(part, "eye_front") | np.char.startswith(part, "eye_back")] = ri["eyes"]
    out[np.char.startswith(part, "eye_cavity")] = ri["eye_sockets"]
    return out


def anny_skeleton(body: AnnyBody) -> Skeleton:
    """The skeleton of an Anny body (built from its mesh)."""
    return build_anny(body).skeleton


def add_anny_visuals(spec: object, bodies: dict[str, object], body: AnnyBody, appearance: object | None) -> None:
    """Skins (one per skeleton body), texture and material of an Anny body, plus the look's accessories."""
    from simgen.humanoid.bodies.skin import add_body_skins

    add_body_skins(spec, build_anny(body), appearance, VISUAL_GROUP)
