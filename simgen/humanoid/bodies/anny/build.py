"""Building an Anny body: its mesh from the shipped basis, posed to the skeleton's bind and rest configurations,
with the skeleton fitted to it (``build_anny``); built bodies are kept in memory and on disk
(``simgen.humanoid.cache``).
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from simgen.humanoid import cache
from simgen.humanoid.bodies.anny.basis import PHENOTYPES, load_basis
from simgen.humanoid.bodies.anny.skeleton_fit import fit_skeleton, unit
from simgen.humanoid.bodies.anny.surface import body_surface
from simgen.humanoid.bodies.anny.topology import to_skeleton_frame, topology
from simgen.humanoid.joints import DEFAULT_JOINT_LIMITS, SIDES
from simgen.humanoid.looks.body_mesh import BodyMesh
from simgen.humanoid.skeleton import BODY_NAMES, BODY_TREE, Collider, Skeleton

if TYPE_CHECKING:
    from simgen.humanoid.bodies.anny.body import AnnyBody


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
    body_mesh: BodyMesh | None
    height: float

    def rest_transform(self) -> tuple[np.ndarray, np.ndarray]:
        """Per body (R, t) taking bind coordinates to the rest pose: x_rest = R x_bind + t."""
        rest = self.skeleton.rest_positions()
        R = np.transpose(self.bind_rot, (0, 2, 1))
        t = np.array([rest[b] for b in BODY_NAMES]) - np.einsum("bij,bj->bi", R, self.bind_pos)
        return R, t


def _frame(z_axis: np.ndarray, x_hint: np.ndarray) -> np.ndarray:
    """Rotation (columns x, y, z) with the given z axis and x as close to x_hint as possible."""
    z = unit(z_axis)
    y = unit(np.cross(z, x_hint))
    return np.stack([np.cross(y, z), y, z], axis=1)


#: Bump when the build changes what a cached body holds.
BUILD_VERSION = 6


@functools.lru_cache(maxsize=16)
def _build_cached(shape_key: tuple[float, ...]) -> AnnyBuild:
    key = {
        "model": "anny",
        "shape": [float(x) for x in shape_key],
        "basis": load_basis().version,
        "build": BUILD_VERSION,
    }
    return _assemble(cache.cached("bodies", key, lambda: _build_arrays(shape_key)))


def build_anny(body: AnnyBody) -> AnnyBuild:
    """The built body: from memory, the disk cache (``simgen.humanoid.cache``) or built from the basis; the
    skeleton carries ``body``'s joint limits."""
    built = _build_cached(body.shape_key())
    if built.skeleton.joint_limits == body.joint_limits:
        return built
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


def _build_arrays(shape_key: tuple[float, ...]) -> dict[str, np.ndarray]:
    """What a cached body holds (plain arrays; the skeleton and landmark names as JSON bytes)."""
    b = _build(shape_key)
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
    meta = json.loads(bytes(a["meta"]).decode())
    topo = topology()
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
    mesh = BodyMesh(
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


def _build(shape_key: tuple[float, ...]) -> AnnyBuild:
    """Build the body of ``AnnyBody.shape_key()`` (phenotypes in PHENOTYPES order, then the scale) from the basis."""
    *phenotype, scale = shape_key
    basis = load_basis()
    topo = topology()
    labels = basis.bone_labels
    v_a, b_a = basis.rest_shape(dict(zip(PHENOTYPES, phenotype, strict=True)))
    v, bh = to_skeleton_frame(v_a * scale, b_a * scale)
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
        ua, fa = unit(el - sh), unit(wr - el)
        bend = math.degrees(math.acos(float(np.clip(ua @ fa, -1.0, 1.0))))
        if bend > 10.0:  # the elbow's own axis: flexion about -y takes the forearm towards +x
            y = -unit(np.cross(ua, fa))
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
    skeleton = fit_skeleton(DEFAULT_JOINT_LIMITS, v, bone, pos, rot, offsets, topo, height)
    build = AnnyBuild(v, bind_pos, bind_rot, weights, weight_body, v, skeleton, None, height)
    rest_v = _rest_vertices(build)
    mesh = body_surface(basis, topo, rest_v, skeleton, height)
    return AnnyBuild(v, bind_pos, bind_rot, weights, weight_body, rest_v, skeleton, mesh, height)


def anny_skeleton(body: AnnyBody) -> Skeleton:
    """The skeleton of an Anny body (built from its mesh)."""
    return build_anny(body).skeleton

