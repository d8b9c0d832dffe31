"""Per-joint visibility from a rendered depth and segmentation pair.

Two kinds of joints (see docs/conventions.md, "Visibility"):
  * surface joints (nose, eyes, ears) lie on the skin: visible when nothing is in front of them, i.e. the
    rendered depth at their pixel is not nearer than the joint by more than SURFACE_EPS_M;
  * inner joints (all others) lie inside the body: visible when the pixel shows the actor's own body parts
    adjacent to the joint (the body the joint's site hangs on, its parent and its children), or nothing
    nearer than the joint. A non-adjacent part of the same actor in front (an arm across the torso) makes
    the joint self-occluded; anything else in front (another person, a car, a pole) makes it occluded.
Depth is metric distance along the camera axis, as MuJoCo renders it.

The maps are read at the four pixel centres around the joint's exact projection. Where all four give the
same answer, that is the label. Where they differ, the joint sits on a silhouette edge closer than a pixel
and the maps cannot tell; an exact ray through the joint (`resolve`, mujoco.mj_ray) settles it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

BACKGROUND = -2  # owner id of pixels/rays with no geometry
SCENERY = -1  # owner id of geometry that belongs to no actor
SURFACE_JOINTS: tuple[str, ...] = ("nose", "left_eye", "right_eye", "left_ear", "right_ear")
SURFACE_EPS_M = 0.03
DEPTH_EPS_M = 0.01


@dataclass(frozen=True)
class JointVisibility:
    in_frame: np.ndarray  # (J,) bool
    occluded: np.ndarray  # (J,) bool, by another object
    self_occluded: np.ndarray  # (J,) bool, by the actor's own non-adjacent body parts
    ambiguous: np.ndarray = field(default=None)  # (J,) bool: on an edge, decided by an exact ray

    @property
    def visible(self) -> np.ndarray:
        return self.in_frame & ~self.occluded & ~self.self_occluded


def classify_joint(
    joint_depth_m: float,
    surface: bool,
    hit_owner: int,
    hit_geom: int,
    hit_depth_m: float,
    track_id: int,
    adjacent_geoms: frozenset[int] | set[int],
) -> tuple[bool, bool]:
    """(occluded, self_occluded) of one joint given what lies first along its viewing ray.

    `hit_owner` is the track id owning the first surface hit (-1 for scenery, -2 for nothing),
    `hit_geom` its geom id (-1 if not a geom), `hit_depth_m` its depth along the camera axis.
    The same rule serves the depth-map labeler and the mj_ray cross-check.
    """
    if hit_owner == -2 or hit_depth_m >= joint_depth_m - DEPTH_EPS_M:
        return False, False
    own = hit_owner == track_id
    if surface:
        if hit_depth_m >= joint_depth_m - SURFACE_EPS_M:
            return False, False
        return (not own), own
    if own:
        return False, hit_geom not in adjacent_geoms
    return True, False


def joint_visibility(
    uv: np.ndarray,
    depth_m: np.ndarray,
    owner_map: np.ndarray,
    geom_map: np.ndarray,
    depth_map: np.ndarray,
    track_id: int,
    surface: np.ndarray,
    adjacent_geoms: list[frozenset[int]],
    resolve: Callable[[int], tuple[bool, bool]] | None = None,
) -> JointVisibility:
    """Visibility of one actor's joints.

    uv (J,2) pixels (corner origin), depth_m (J,) camera-axis depth of each joint; owner_map (H,W) track id per
    pixel (-1 scenery, -2 background), geom_map (H,W) geom id per pixel (-1 otherwise), depth_map (H,W) metres.
    `resolve(j)` -> (occluded, self_occluded) decides joints on edges; without it the nearest pixel decides.
    """
    H, W = depth_map.shape
    J = len(uv)
    in_frame = (depth_m > 0) & np.isfinite(uv).all(axis=1)
    in_frame &= (uv[:, 0] >= 0) & (uv[:, 0] < W) & (uv[:, 1] >= 0) & (uv[:, 1] < H)
    occ = np.zeros(J, bool)
    self_occ = np.zeros(J, bool)
    ambiguous = np.zeros(J, bool)
    for j in np.flatnonzero(in_frame):
        u, v = float(uv[j, 0]), float(uv[j, 1])
        c0, r0 = int(np.floor(u - 0.5)), int(np.floor(v - 0.5))
        answers = set()
        for row in (min(max(r0, 0), H - 1), min(max(r0 + 1, 0), H - 1)):
            for col in (min(max(c0, 0), W - 1), min(max(c0 + 1, 0), W - 1)):
                answers.add(
                    classify_joint(
                        float(depth_m[j]),
                        bool(surface[j]),
                        int(owner_map[row, col]),
                        int(geom_map[row, col]),
                        float(depth_map[row, col]),
                        track_id,
                        adjacent_geoms[j],
                    )
                )
        if len(answers) == 1:
            occ[j], self_occ[j] = answers.pop()
            continue
        ambiguous[j] = True
        if resolve is not None:
            occ[j], self_occ[j] = resolve(int(j))
        else:
            col, row = int(u), int(v)
            occ[j], self_occ[j] = classify_joint(
                float(depth_m[j]),
                bool(surface[j]),
                int(owner_map[row, col]),
                int(geom_map[row, col]),
                float(depth_map[row, col]),
                track_id,
                adjacent_geoms[j],
            )
    return JointVisibility(in_frame, occ, self_occ, ambiguous)


def visible_box(owner_map: np.ndarray, track_id: int) -> tuple[np.ndarray, int]:
    """Box (x, y, w, h) of the actor's visible pixels (corner-origin px) and the pixel count."""
    rows, cols = np.nonzero(owner_map == track_id)
    if rows.size == 0:
        return np.zeros(4, np.float32), 0
    x0, x1, y0, y1 = cols.min(), cols.max() + 1, rows.min(), rows.max() + 1
    return np.array([x0, y0, x1 - x0, y1 - y0], np.float32), int(rows.size)
