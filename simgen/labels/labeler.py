"""Exact per-person labels of a rendered frame: joints, boxes, visibility, orientations.

The labeler reads joint positions from the humanoid's `pedrec_<joint>` sites, body and head forward
directions from the humanoid frames, and visibility from the rendered depth and segmentation (see
simgen.labels.visibility). Everything is converted with pedrec.geometry, the one definition of the
conventions.

A person's surface is made of *parts*: geoms, or skins (MuJoCo ``<skin>``, e.g. one per body of an Anny mesh).
Part ids number geoms first, then skins (``ngeom + skin id``); segmentation pixels and ray hits map to them. A
part belongs to the body it moves with (a geom's body, a skin's most weighted bone), which makes it adjacent to
the joints on that body, its parent and children; parts in group 2 (bags) belong to the person but to no body.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from pedrec.geometry import direction_to_angles, project
from pedrec.skeleton import JOINT_NAMES, NUM_JOINTS, ROOT_JOINT
from simgen.labels.raycheck import RayTester, geom_owners
from simgen.labels.skin_hits import SkinFrame, skin_vertices
from simgen.labels.visibility import SURFACE_JOINTS, joint_visibility, visible_box
from simgen.scene.camera import CameraPose
from simgen.scene.owners import BACKGROUND, SCENERY

LOOSE_GROUP = 2  # parts a person carries (simgen.humanoid.skeleton.LOOSE_GROUP): their own, adjacent to no joint


@dataclass
class ActorInfo:
    """What the labeler needs to know about one actor of a compiled model."""

    track_id: int
    prefix: str
    site_ids: np.ndarray  # (26,) site ids of the PedRec joints
    geom_ids: np.ndarray  # the actor's drawn geoms
    adjacent_geoms: list[frozenset[int]]  # per joint: part ids on the site's body, its parent and children
    adjacency: np.ndarray  # (26, nparts + 1) bool, the same as a matrix (last column: no part)
    surface: np.ndarray  # (26,) bool
    body_id: int = 0
    appearance_id: int = 0
    body_height_mm: float = 0.0
    root_body: int = -1
    head_body: int = -1
    # points whose projection bounds the whole body: mesh vertex subsets and box corners of other geoms,
    # in their geom's frame, with the geom each belongs to
    hull_geoms: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # (P,)
    hull_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # (P, 3)
    skin_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # the actor's drawn skins
    skin_vertex_range: tuple[int, int] = (0, 0)  # first and end skin vertex of the actor's skins


def actor_info(
    model: mujoco.MjModel,
    prefix: str,
    track_id: int,
    site_format: str = "{prefix}pedrec_{joint}",
    visible_groups: tuple[int, ...] = (0, 1, 2),
    **meta,
) -> ActorInfo:
    """Collect site ids and geom sets of the actor whose element names start with `prefix`.

    Only geoms in `visible_groups` (those the renderer draws) count for boxes and adjacency.
    """
    site_ids = np.empty(NUM_JOINTS, dtype=np.int64)
    for j, name in enumerate(JOINT_NAMES):
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site_format.format(prefix=prefix, joint=name))
        if sid < 0:
            raise KeyError(f"model has no site {site_format.format(prefix=prefix, joint=name)!r} for actor {prefix!r}")
        site_ids[j] = sid
    root = int(model.site_bodyid[site_ids[ROOT_JOINT]])
    # The actor's bodies: the subtree under the body that carries the root joint's free joint.
    while model.body_parentid[root] != 0 and model.body_jntnum[root] == 0:
        root = int(model.body_parentid[root])
    bodies = {b for b in range(model.nbody) if _in_subtree(model, b, root)}
    geom_ids = np.array(
        [g for g in range(model.ngeom) if model.geom_bodyid[g] in bodies and model.geom_group[g] in visible_groups],
        dtype=np.int64,
    )
    skin_ids, skin_body = _actor_skins(model, bodies, visible_groups)
    children: dict[int, set[int]] = {b: set() for b in bodies}
    for b in bodies:
        if b != root:
            children[int(model.body_parentid[b])].add(b)
    body_geoms = {
        b: {int(g) for g in geom_ids if model.geom_bodyid[g] == b and model.geom_group[g] != LOOSE_GROUP}
        for b in bodies
    }
    for s, b in zip(skin_ids, skin_body, strict=True):
        if b >= 0:
            body_geoms[b].add(model.ngeom + int(s))
    adjacent = []
    for sid in site_ids:
        b = int(model.site_bodyid[sid])
        near = {b} | children[b]
        if b != root:
            near.add(int(model.body_parentid[b]))
        adjacent.append(frozenset(g for nb in near if nb in body_geoms for g in body_geoms[nb]))
    surface = np.array([n in SURFACE_JOINTS for n in JOINT_NAMES])
    adjacency = np.zeros((NUM_JOINTS, model.ngeom + model.nskin + 1), dtype=bool)
    for j, geoms in enumerate(adjacent):
        adjacency[j, list(geoms)] = True
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
    hull_geoms, hull_points = [], []
    for g in geom_ids:
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
            m = model.geom_dataid[g]
            adr, num = model.mesh_vertadr[m], model.mesh_vertnum[m]
            pts = np.asarray(model.mesh_vert[adr : adr + num], dtype=np.float64)
            pts = pts[:: max(1, len(pts) // 200)]  # a subset of the hull is plenty for a box
        else:
            pts = model.geom_aabb[g, :3] + model.geom_aabb[g, 3:] * corners
        hull_geoms.append(np.full(len(pts), g, dtype=np.int64))
        hull_points.append(pts)
    return ActorInfo(
        track_id,
        prefix,
        site_ids,
        geom_ids,
        adjacent,
        adjacency,
        surface,
        root_body=root,
        hull_geoms=np.concatenate(hull_geoms) if hull_geoms else np.zeros(0, np.int64),
        hull_points=np.concatenate(hull_points) if hull_points else np.zeros((0, 3)),
        skin_ids=skin_ids,
        skin_vertex_range=(
            (int(model.skin_vertadr[skin_ids].min()), int((model.skin_vertadr + model.skin_vertnum)[skin_ids].max()))
            if len(skin_ids)
            else (0, 0)
        ),
        **meta,
    )


def _actor_skins(model: mujoco.MjModel, bodies: set[int], groups: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The drawn skins whose bones all lie in ``bodies``, and the body each belongs to (-1 for loose parts)."""
    ids, owner = [], []
    for s in range(model.nskin):
        a, n = int(model.skin_boneadr[s]), int(model.skin_bonenum[s])
        bone_bodies = np.asarray(model.skin_bonebodyid[a : a + n])
        if n == 0 or not set(bone_bodies.tolist()) <= bodies or model.skin_group[s] not in groups:
            continue
        mass = [
            float(
                np.sum(
                    model.skin_bonevertweight[
                        model.skin_bonevertadr[b] : model.skin_bonevertadr[b] + model.skin_bonevertnum[b]
                    ]
                )
            )
            for b in range(a, a + n)
        ]
        ids.append(s)
        owner.append(-1 if model.skin_group[s] == LOOSE_GROUP else int(bone_bodies[int(np.argmax(mass))]))
    return np.asarray(ids, dtype=np.int64), np.asarray(owner, dtype=np.int64)


def _in_subtree(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body != 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return root == 0


def owner_maps(model: mujoco.MjModel, seg: np.ndarray, actors: list[ActorInfo]) -> tuple[np.ndarray, np.ndarray]:
    """Segmentation (H,W,2: object id, object type) -> (owner track id map, part id map; -1 where no part)."""
    objid, objtype = seg[..., 0].astype(np.int64), seg[..., 1]
    part = np.full(objid.shape, -1, dtype=np.int64)
    geom = (objtype == int(mujoco.mjtObj.mjOBJ_GEOM)) & (objid >= 0)
    skin = (objtype == int(mujoco.mjtObj.mjOBJ_SKIN)) & (objid >= 0)
    part[geom] = objid[geom]
    part[skin] = model.ngeom + objid[skin]
    lut = np.concatenate([[BACKGROUND], geom_owners(model, actors)])  # indexed by part id + 1
    owner = lut[part + 1]
    owner[(objid >= 0) & ~geom & ~skin] = SCENERY  # e.g. a flex
    return owner, part


def full_box(
    model: mujoco.MjModel, data: mujoco.MjData, actor: ActorInfo, camera: CameraPose, skins: SkinFrame | None = None
) -> np.ndarray:
    """Box (x, y, w, h) of the actor's whole projected body (meshes, skinned vertices, else geom bounding boxes),
    unclipped."""
    g = actor.hull_geoms
    R = data.geom_xmat[g].reshape(-1, 3, 3)
    world = data.geom_xpos[g] + np.einsum("pij,pj->pi", R, actor.hull_points)
    if len(actor.skin_ids):
        skins = skins if skins is not None else SkinFrame(model, skin_vertices(model, data))
        a, b = actor.skin_vertex_range
        if b - a == int(sum(model.skin_vertnum[actor.skin_ids])):  # the actor's skins are consecutive
            world = np.concatenate([world, skins.vertices[a:b]])
        else:
            world = np.concatenate([world, *(skins.skin_points(int(s)) for s in actor.skin_ids)])
    cam = camera.world_to_cam_mm(world)
    front = cam[:, 2] > 1.0
    if not front.all():
        cam = cam[front]
    if len(cam) == 0:
        return np.zeros(4, np.float32)
    uv = project(cam, camera.K)
    u, v = uv[:, 0], uv[:, 1]  # column by column: numpy reduces an (N, 2) array along axis 0 ~30x slower
    x0, y0 = u.min(), v.min()
    return np.array([x0, y0, u.max() - x0, v.max() - y0], np.float32)


@dataclass(frozen=True)
class LabelSettings:
    min_visible_pixels: int = 40
    min_visible_joints: int = 4


def label_actor(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    actor: ActorInfo,
    camera: CameraPose,
    body_forward_world: np.ndarray,
    head_forward_world: np.ndarray,
    owner: np.ndarray,
    geom_map: np.ndarray,
    depth: np.ndarray,
    settings: LabelSettings = LabelSettings(),
    rays: RayTester | None = None,
    diagnostics: dict | None = None,
    skins: SkinFrame | None = None,
) -> dict | None:
    """All person fields of one actor in one frame, or None when the actor is not usefully in view.

    `rays` settles the visibility of joints on silhouette edges exactly (see simgen.labels.visibility);
    `diagnostics`, if given, receives the per-joint `edge` mask of those joints; `skins` the frame's skinned
    vertices (the renderer's; numpy skinning of ``data`` if not given).
    """
    sites = data.site_xpos[actor.site_ids]
    joints_cam = camera.world_to_cam_mm(sites)
    if joints_cam[ROOT_JOINT, 2] <= 100.0:
        return None
    uv = project(joints_cam, camera.K)
    resolve = None
    if rays is not None:

        def resolve(js: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return rays.classify_many(
                sites[js],
                joints_cam[js, 2] / 1000.0,
                actor.surface[js],
                actor.track_id,
                [actor.adjacent_geoms[j] for j in js],
            )

    vis = joint_visibility(
        uv,
        joints_cam[:, 2] / 1000.0,
        owner,
        geom_map,
        depth,
        actor.track_id,
        actor.surface,
        actor.adjacency,
        resolve_many=resolve,
    )
    if diagnostics is not None:
        diagnostics["edge"] = vis.ambiguous
    box, pixels = visible_box(owner, actor.track_id)
    if pixels < settings.min_visible_pixels or int(vis.in_frame.sum()) < settings.min_visible_joints:
        return None
    body_dir = camera.direction_to_cam(body_forward_world)
    head_dir = camera.direction_to_cam(head_forward_world)
    body_dir /= np.linalg.norm(body_dir)
    head_dir /= np.linalg.norm(head_dir)
    return {
        "track_id": actor.track_id,
        "bbox": box,
        "bbox_full": full_box(model, data, actor, camera, skins if skins is not None else getattr(rays, "skins", None)),
        "joints_2d": uv,
        "joints_3d_cam": joints_cam,
        "joints_3d": joints_cam - joints_cam[ROOT_JOINT],
        "joint_in_frame": vis.in_frame,
        "joint_occluded": vis.occluded,
        "joint_self_occluded": vis.self_occluded,
        "joint_supported": np.ones(NUM_JOINTS, bool),
        "body_dir": body_dir,
        "head_dir": head_dir,
        "body_orientation": direction_to_angles(body_dir),
        "head_orientation": direction_to_angles(head_dir),
        "env_position": joints_cam[ROOT_JOINT],
        "body_id": actor.body_id,
        "appearance_id": actor.appearance_id,
        "body_height": actor.body_height_mm,
    }
