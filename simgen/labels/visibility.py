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

from simgen.scene.owners import BACKGROUND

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


def classify(
    joint_depth_m: np.ndarray,
    surface: np.ndarray,
    hit_owner: np.ndarray,
    hit_adjacent: np.ndarray,
    hit_depth_m: np.ndarray,
    track_id: int,
) -> tuple[np.ndarray, np.ndarray]:
    """(occluded, self_occluded) of joints given what lies first along their viewing rays (arrays, same shape).

    `hit_owner` is the track id owning the first surface hit (SCENERY for scenery, BACKGROUND for nothing),
    `hit_adjacent` whether that hit is one of the joint's adjacent body parts, `hit_depth_m` its depth along the
    camera axis. The one rule behind the depth-map labels and the mj_ray cross-check.
    """
    hit_depth_m = np.asarray(hit_depth_m, dtype=np.float64)
    joint_depth_m = np.asarray(joint_depth_m, dtype=np.float64)
    own = np.asarray(hit_owner) == track_id
    surface = np.asarray(surface, dtype=bool)
    in_front = (np.asarray(hit_owner) != BACKGROUND) & (hit_depth_m < joint_depth_m - DEPTH_EPS_M)
    in_front &= ~surface | (hit_depth_m < joint_depth_m - SURFACE_EPS_M)
    occluded = in_front & ~own
    self_occluded = in_front & own & (surface | ~np.asarray(hit_adjacent, dtype=bool))
    return occluded, self_occluded


def classify_joint(
    joint_depth_m: float,
    surface: bool,
    hit_owner: int,
    hit_geom: int,
    hit_depth_m: float,
    track_id: int,
    adjacent_geoms: frozenset[int] | set[int],
) -> tuple[bool, bool]:
    """:func:`classify` for one joint, with the hit geom id and the joint's set of adjacent geoms."""
    occ, self_occ = classify(
        np.array([joint_depth_m]),
        np.array([surface]),
        np.array([hit_owner]),
        np.array([hit_geom in adjacent_geoms]),
        np.array([hit_depth_m]),
        track_id,
    )
    return bool(occ[0]), bool(self_occ[0])


def joint_visibility(
    uv: np.ndarray,
    depth_m: np.ndarray,
    owner_map: np.ndarray,
    geom_map: np.ndarray,
    depth_map: np.ndarray,
    track_id: int,
    surface: np.ndarray,
    adjacency: np.ndarray,
    resolve: Callable[[int], tuple[bool, bool]] | None = None,
    resolve_many: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None,
) -> JointVisibility:
    """Visibility of one actor's joints.

    uv (J,2) pixels (corner origin), depth_m (J,) camera-axis depth of each joint; owner_map (H,W) track id per
    pixel (SCENERY, BACKGROUND otherwise), geom_map (H,W) geom id per pixel (-1 otherwise), depth_map (H,W) metres;
    adjacency (J, ngeom + 1) bool: geom g is adjacent to joint j (last column: no geom).
    `resolve(j)` -> (occluded, self_occluded) decides joints on edges; without it the nearest pixel decides.
    `resolve_many(js)` -> (occluded, self_occluded) arrays does the same for all edge joints at once (preferred).
    """
    H, W = depth_map.shape
    J = len(uv)
    in_frame = (depth_m > 0) & np.isfinite(uv).all(axis=1)
    in_frame &= (uv[:, 0] >= 0) & (uv[:, 0] < W) & (uv[:, 1] >= 0) & (uv[:, 1] < H)
    occ = np.zeros(J, bool)
    self_occ = np.zeros(J, bool)
    ambiguous = np.zeros(J, bool)
    idx = np.flatnonzero(in_frame)
    if idx.size == 0:
        return JointVisibility(in_frame, occ, self_occ, ambiguous)
    u, v = uv[idx, 0], uv[idx, 1]
    c0, r0 = np.floor(u - 0.5).astype(np.int64), np.floor(v - 0.5).astype(np.int64)
    # the four pixel centres around each joint, then the pixel that contains it (nearest centre)
    cols = np.clip(np.stack([c0, c0 + 1, c0, c0 + 1, u.astype(np.int64)], axis=1), 0, W - 1)
    rows = np.clip(np.stack([r0, r0, r0 + 1, r0 + 1, v.astype(np.int64)], axis=1), 0, H - 1)
    geoms = geom_map[rows, cols]
    adjacent = adjacency[idx[:, None], np.where(geoms >= 0, geoms, adjacency.shape[1] - 1)]
    o, s = classify(
        depth_m[idx, None], surface[idx, None], owner_map[rows, cols], adjacent, depth_map[rows, cols], track_id
    )
    corners_agree = (o[:, :4] == o[:, :1]).all(axis=1) & (s[:, :4] == s[:, :1]).all(axis=1)
    occ[idx], self_occ[idx] = o[:, 4], s[:, 4]
    ambiguous[idx] = ~corners_agree
    edge = idx[~corners_agree]
    if resolve_many is not None and edge.size:
        occ[edge], self_occ[edge] = resolve_many(edge)
    elif resolve is not None:
        for j in edge:
            occ[j], self_occ[j] = resolve(int(j))
    return JointVisibility(in_frame, occ, self_occ, ambiguous)


def visible_box(owner_map: np.ndarray, track_id: int) -> tuple[np.ndarray, int]:
    """Box (x, y, w, h) of the actor's visible pixels (corner-origin px) and the pixel count."""
    mask = owner_map == track_id
    count = int(np.count_nonzero(mask))
    if count == 0:
        return np.zeros(4, np.float32), 0
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    x0, x1, y0, y1 = cols[0], cols[-1] + 1, rows[0], rows[-1] + 1
    return np.array([x0, y0, x1 - x0, y1 - y0], np.float32), count
