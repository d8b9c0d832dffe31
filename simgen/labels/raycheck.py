"""Exact per-joint occlusion by ray casting: settles joints on silhouette edges for the labeller, and serves as
the independent cross-check of the depth/segmentation labels in the tests. Geoms are hit with mujoco.mj_ray,
skins (which mj_ray does not see) with their skinned triangles (simgen.labels.skin_hits)."""

from __future__ import annotations

import mujoco
import numpy as np

from pedrec.geometry import project
from simgen.labels.skin_hits import SkinFrame, skin_vertices
from simgen.labels.visibility import JointVisibility, classify_joint
from simgen.scene.camera import CameraPose
from simgen.scene.owners import BACKGROUND, SCENERY

#: The geom groups the renderer draws (MuJoCo's default: 0-2); the humanoid's collision geoms sit in 3.
DRAWN_GROUPS = np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8)


class RayTester:
    """Casts rays from the camera centre through joint sites and classifies the first drawn surface hit.

    ``skins``: the frame's skinned triangles (numpy skinning of ``data`` when the model has skins and none are
    given)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        camera: CameraPose,
        geom_owner: np.ndarray,
        skins: SkinFrame | None = None,
    ):
        self.model, self.data, self.camera = model, data, camera
        self.geom_owner = geom_owner  # (ngeom + nskin,) track id per part, SCENERY for the rest
        self.forward = -camera.xmat[:, 2]
        self._geomid = np.zeros(1, dtype=np.int32)
        if skins is None and model.nskin:
            skins = SkinFrame(model, skin_vertices(model, data))
        self.skins = skins

    def classify(
        self, site_pos: np.ndarray, joint_depth_m: float, surface: bool, track_id: int, adjacent: frozenset[int]
    ) -> tuple[bool, bool]:
        vec = np.asarray(site_pos, dtype=np.float64) - self.camera.position
        unit = vec / np.linalg.norm(vec)
        hit = mujoco.mj_ray(self.model, self.data, self.camera.position, unit, DRAWN_GROUPS, 1, -1, self._geomid)
        g = int(self._geomid[0])
        if self.skins is not None:  # only what lies before the joint can hide it
            dist, skin = self.skins.ray(self.camera.position, unit, max_t=float(np.linalg.norm(vec)))
            if skin >= 0 and (hit < 0 or dist < hit):
                hit, g = dist, self.model.ngeom + skin
        if hit < 0:
            return classify_joint(joint_depth_m, surface, BACKGROUND, -1, np.inf, track_id, adjacent)
        return classify_joint(
            joint_depth_m, surface, int(self.geom_owner[g]), g, hit * float(unit @ self.forward), track_id, adjacent
        )

    def classify_many(
        self,
        site_pos: np.ndarray,
        joint_depth_m: np.ndarray,
        surface: np.ndarray,
        track_id: int,
        adjacent: list[frozenset[int]],
    ) -> tuple[np.ndarray, np.ndarray]:
        """``classify`` for several joints at once ((R, 3) sites etc.): geoms by mj_ray, skins in one batch."""
        vec = np.asarray(site_pos, dtype=np.float64).reshape(-1, 3) - self.camera.position
        dist = np.linalg.norm(vec, axis=1)
        units = vec / dist[:, None]
        hits = np.full(len(units), -1.0)
        parts = np.full(len(units), -1, dtype=np.int64)
        for i, unit in enumerate(units):
            hits[i] = mujoco.mj_ray(
                self.model, self.data, self.camera.position, unit, DRAWN_GROUPS, 1, -1, self._geomid
            )
            parts[i] = int(self._geomid[0])
        if self.skins is not None:
            sd, ss = self.skins.rays(self.camera.position, units, dist)
            nearer = (ss >= 0) & ((hits < 0) | (sd < hits))
            hits[nearer], parts[nearer] = sd[nearer], self.model.ngeom + ss[nearer]
        occ = np.zeros(len(units), bool)
        self_occ = np.zeros(len(units), bool)
        for i in range(len(units)):
            if hits[i] < 0:
                occ[i], self_occ[i] = classify_joint(
                    joint_depth_m[i], bool(surface[i]), BACKGROUND, -1, np.inf, track_id, adjacent[i]
                )
            else:
                g = int(parts[i])
                occ[i], self_occ[i] = classify_joint(
                    joint_depth_m[i],
                    bool(surface[i]),
                    int(self.geom_owner[g]),
                    g,
                    hits[i] * float(units[i] @ self.forward),
                    track_id,
                    adjacent[i],
                )
        return occ, self_occ


def geom_owners(model: mujoco.MjModel, actors: list) -> np.ndarray:
    """Track id per part (geoms, then skins: ngeom + nskin entries), SCENERY for parts of no actor."""
    owner = np.full(model.ngeom + model.nskin, SCENERY, dtype=np.int64)
    for a in actors:
        owner[a.geom_ids] = a.track_id
        owner[model.ngeom + np.asarray(getattr(a, "skin_ids", []), dtype=np.int64)] = a.track_id
    return owner


def ray_visibility(
    model: mujoco.MjModel, data: mujoco.MjData, actor, actors: list, camera: CameraPose, skins: SkinFrame | None = None
) -> JointVisibility:
    """Visibility of `actor`'s joints from rays alone (every joint, not only those on edges); skins are skinned
    in numpy from ``data`` unless given, so this does not depend on the renderer."""
    tester = RayTester(model, data, camera, geom_owners(model, actors), skins)
    sites = data.site_xpos[actor.site_ids]
    cam = camera.world_to_cam_mm(sites)
    uv = project(cam, camera.K)
    W, H = camera.width, camera.height
    in_frame = (cam[:, 2] > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < W) & (uv[:, 1] >= 0) & (uv[:, 1] < H)
    occ = np.zeros(len(sites), bool)
    self_occ = np.zeros(len(sites), bool)
    for j in np.flatnonzero(in_frame):
        occ[j], self_occ[j] = tester.classify(
            sites[j], cam[j, 2] / 1000.0, bool(actor.surface[j]), actor.track_id, actor.adjacent_geoms[j]
        )
    return JointVisibility(in_frame, occ, self_occ, np.zeros(len(sites), bool))
