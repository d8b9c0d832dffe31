"""`Clip`: one motion on one skeleton, the in-memory form every mocap reader and generator produces.

Conventions (see docs/mocap.md):
- lengths in metres (readers convert; ``source_unit`` records what the file used);
- quaternions are unit, scalar first: (w, x, y, z);
- ``rotations[t, j]`` is joint j's rotation relative to its parent's frame; joint j sits at
  ``parent_position + R_parent_global @ (offsets[j] + joint_translations[t, j])``;
- the root joint sits at ``root_translation[t]`` with global rotation ``rotations[t, 0]``; ``offsets[0]`` is not
  used by forward kinematics (readers fold a file's root offset into ``root_translation``);
- ``up_axis`` names the world's vertical axis ("y" for BVH/CMU files, "z" for MuJoCo); `to_z_up` maps a Y-up clip
  into MuJoCo's Z-up right-handed world with ``Z_UP_FROM_Y_UP``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from simgen.mocap import quaternion as quat

#: Metres per source length unit. "cmu" is the CMU/Acclaim unit: inches x 0.45, i.e. 0.0254 / 0.45 m.
UNIT_SCALES: dict[str, float] = {
    "m": 1.0,
    "cm": 0.01,
    "mm": 0.001,
    "inch": 0.0254,
    "cmu": 0.0254 / 0.45,
}

#: Axis map from a Y-up source (CMU/BVH: x = the subject's left, y = up, z = forward) to MuJoCo's Z-up world
#: (x = forward, y = left, z = up): world = Z_UP_FROM_Y_UP @ source, i.e. (x, y, z) -> (z, x, y). A proper rotation
#: (det +1, a cyclic axis permutation), so handedness is kept and a subject facing +z in the file faces +x.
Z_UP_FROM_Y_UP = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])

#: Standing height used to guess a file's length unit.
TYPICAL_HEIGHT_M = 1.7


@dataclass
class FKResult:
    """Global joint positions (T, J, 3) in metres and global rotation matrices (T, J, 3, 3)."""

    positions: np.ndarray
    rotations: np.ndarray

    def quaternions(self) -> np.ndarray:
        """Global rotations as (T, J, 4) wxyz quaternions."""
        return quat.from_matrix(self.rotations)


@dataclass
class Clip:
    """A motion on a joint hierarchy; see the module docstring for every convention.

    joint_names: J unique names; parents: (J,) int, -1 for the root, ``parents[j] < j`` (root first, topological);
    offsets: (J, 3) rest offsets from the parent joint, metres, in the parent's frame; rotations: (T, J, 4) local wxyz;
    root_translation: (T, 3) metres; fps: frames per second; end_sites: joint index -> (3,) offset of a leaf's end
    point (e.g. head top, toe tip) in that joint's frame; joint_translations: optional (T, J, 3) per-frame additions
    to ``offsets`` (BVH position channels on non-root joints); action: a label such as "walk";
    meta: free-form facts from the source (e.g. ASF dof limits).
    """

    joint_names: list[str]
    parents: np.ndarray
    offsets: np.ndarray
    rotations: np.ndarray
    root_translation: np.ndarray
    fps: float
    source_unit: str = "m"
    up_axis: str = "y"
    end_sites: dict[int, np.ndarray] = field(default_factory=dict)
    joint_translations: np.ndarray | None = None
    action: str = ""
    name: str = ""
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.joint_names = [str(n) for n in self.joint_names]
        self.parents = np.asarray(self.parents, dtype=np.int64)
        self.offsets = np.asarray(self.offsets, dtype=float).reshape(-1, 3)
        self.rotations = np.asarray(self.rotations, dtype=float)
        self.root_translation = np.asarray(self.root_translation, dtype=float)
        self.fps = float(self.fps)
        self.end_sites = {int(k): np.asarray(v, dtype=float).reshape(3) for k, v in self.end_sites.items()}
        j = len(self.joint_names)
        if j == 0:
            raise ValueError("a clip needs at least one joint")
        if len(set(self.joint_names)) != j:
            raise ValueError("joint names must be unique")
        if self.parents.shape != (j,) or self.offsets.shape != (j, 3):
            raise ValueError(f"parents {self.parents.shape} / offsets {self.offsets.shape} do not match {j} joints")
        if self.parents[0] != -1 or np.any(self.parents[1:] < 0) or np.any(self.parents[1:] >= np.arange(1, j)):
            raise ValueError("parents must be topologically ordered with the root first (parents[j] < j, root -1)")
        if self.rotations.ndim != 3 or self.rotations.shape[1:] != (j, 4):
            raise ValueError(f"rotations must be (T, {j}, 4), got {self.rotations.shape}")
        t = self.rotations.shape[0]
        if self.root_translation.shape != (t, 3):
            raise ValueError(f"root_translation must be ({t}, 3), got {self.root_translation.shape}")
        if self.joint_translations is not None:
            self.joint_translations = np.asarray(self.joint_translations, dtype=float)
            if self.joint_translations.shape != (t, j, 3):
                raise ValueError(f"joint_translations must be ({t}, {j}, 3), got {self.joint_translations.shape}")
        if not self.fps > 0:
            raise ValueError(f"fps must be positive, got {self.fps}")
        if self.up_axis not in ("y", "z"):
            raise ValueError(f"up_axis must be 'y' or 'z', got {self.up_axis!r}")

    # ----------------------------------------------------------------- basic facts
    @property
    def num_frames(self) -> int:
        return int(self.rotations.shape[0])

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    @property
    def duration(self) -> float:
        """Seconds from the first to the last frame."""
        return (self.num_frames - 1) / self.fps if self.num_frames else 0.0

    @property
    def times(self) -> np.ndarray:
        return np.arange(self.num_frames) / self.fps

    def index(self, name: str) -> int:
        """Index of a joint by name (KeyError naming the joint if absent)."""
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise KeyError(f"no joint named {name!r} in clip {self.name!r}") from None

    def children(self, j: int) -> list[int]:
        return [int(k) for k in np.nonzero(self.parents == j)[0]]

    # ----------------------------------------------------------------- kinematics
    def forward_kinematics(self) -> FKResult:
        """Global joint positions (T, J, 3) and rotation matrices (T, J, 3, 3)."""
        local = quat.to_matrix(self.rotations)
        t, j = self.num_frames, self.num_joints
        pos = np.empty((t, j, 3))
        rot = np.empty((t, j, 3, 3))
        pos[:, 0] = self.root_translation
        rot[:, 0] = local[:, 0]
        for k in range(1, j):
            p = self.parents[k]
            off = self.offsets[k]
            if self.joint_translations is not None:
                off = off + self.joint_translations[:, k]
            pos[:, k] = pos[:, p] + np.einsum("tab,tb->ta", rot[:, p], np.broadcast_to(off, (t, 3)))
            rot[:, k] = rot[:, p] @ local[:, k]
        return FKResult(pos, rot)

    def end_site_positions(self, fk: FKResult | None = None) -> dict[int, np.ndarray]:
        """Global (T, 3) position of each end site, keyed by the joint it hangs from."""
        fk = fk or self.forward_kinematics()
        return {k: fk.positions[:, k] + fk.rotations[:, k] @ off for k, off in self.end_sites.items()}

    def rest_points(self) -> np.ndarray:
        """(J + E, 3) joint and end-site positions of the rest pose (identity rotations, root at the origin)."""
        rest = replace(
            self,
            rotations=np.tile(quat.IDENTITY, (1, self.num_joints, 1)),
            root_translation=np.zeros((1, 3)),
            joint_translations=None,
        )
        fk = rest.forward_kinematics()
        ends = rest.end_site_positions(fk)
        return np.concatenate([fk.positions[0]] + [e[0][None] for e in ends.values()], axis=0)

    def rest_height(self) -> float:
        """Largest extent of the rest pose along the up axis, metres (the standing height for a standing rest pose)."""
        pts = self.rest_points()
        ax = 1 if self.up_axis == "y" else 2
        return float(pts[:, ax].max() - pts[:, ax].min())

    # ----------------------------------------------------------------- time
    def __getitem__(self, item: slice) -> Clip:
        """Frames by a slice, e.g. ``clip[10:100]``; a step s divides fps by s."""
        if not isinstance(item, slice):
            raise TypeError("index a Clip with a slice of frames, e.g. clip[0:10]")
        step = item.step or 1
        if step <= 0:
            raise ValueError("slice step must be positive")
        jt = None if self.joint_translations is None else self.joint_translations[item]
        return replace(
            self,
            rotations=self.rotations[item].copy(),
            root_translation=self.root_translation[item].copy(),
            joint_translations=jt,
            fps=self.fps / step,
        )

    def slice_time(self, start_s: float, stop_s: float) -> Clip:
        """Frames with ``start_s <= t < stop_s`` seconds."""
        t = self.times
        idx = np.nonzero((t >= start_s - 1e-9) & (t < stop_s - 1e-9))[0]
        if idx.size == 0:
            raise ValueError(f"no frames in [{start_s}, {stop_s}) s of a {self.duration:.3f} s clip")
        return self[int(idx[0]) : int(idx[-1]) + 1]

    def resample(self, fps: float) -> Clip:
        """The clip at a new frame rate over the same time span: slerp for rotations, linear for translations."""
        if not fps > 0:
            raise ValueError(f"fps must be positive, got {fps}")
        n_old = self.num_frames
        if n_old < 2:
            return replace(self, fps=fps)
        n_new = int(np.floor(self.duration * fps + 1e-9)) + 1
        src = np.arange(n_new) / fps * self.fps  # fractional source frame index
        i0 = np.clip(np.floor(src).astype(np.int64), 0, n_old - 2)
        a = np.clip(src - i0, 0.0, 1.0)
        rot = quat.slerp(self.rotations[i0], self.rotations[i0 + 1], np.repeat(a[:, None], self.num_joints, 1))

        def lerp(x: np.ndarray) -> np.ndarray:
            w = a.reshape((-1,) + (1,) * (x.ndim - 1))
            return (1 - w) * x[i0] + w * x[i0 + 1]

        jt = None if self.joint_translations is None else lerp(self.joint_translations)
        return replace(
            self, rotations=rot, root_translation=lerp(self.root_translation), joint_translations=jt, fps=fps
        )

    # ----------------------------------------------------------------- axes
    def transformed(self, m: np.ndarray, up_axis: str) -> Clip:
        """The clip in a world rotated by the proper rotation ``m`` (world' = m @ world)."""
        m = np.asarray(m, dtype=float)
        if not np.allclose(m @ m.T, np.eye(3), atol=1e-9) or np.linalg.det(m) < 0:
            raise ValueError("axis map must be a proper rotation")
        qm = quat.from_matrix(m)
        qm_inv = qm * np.array([1.0, -1.0, -1.0, -1.0])
        rot = quat.canonical(quat.multiply(quat.multiply(qm, self.rotations), qm_inv))
        jt = None if self.joint_translations is None else self.joint_translations @ m.T
        return replace(
            self,
            offsets=self.offsets @ m.T,
            rotations=rot,
            root_translation=self.root_translation @ m.T,
            joint_translations=jt,
            end_sites={k: m @ v for k, v in self.end_sites.items()},
            up_axis=up_axis,
        )

    def to_z_up(self) -> Clip:
        """This clip in MuJoCo's Z-up right-handed world (x forward, y left, z up); no-op if already Z-up."""
        if self.up_axis == "z":
            return self
        return self.transformed(Z_UP_FROM_Y_UP, "z")

    def to_y_up(self) -> Clip:
        """This clip in the BVH/CMU Y-up world (x left, y up, z forward); no-op if already Y-up."""
        if self.up_axis == "y":
            return self
        return self.transformed(Z_UP_FROM_Y_UP.T, "y")

    def scaled(self, factor: float) -> Clip:
        """All lengths multiplied by ``factor`` (e.g. to retarget a rig to a taller person)."""
        jt = None if self.joint_translations is None else self.joint_translations * factor
        return replace(
            self,
            offsets=self.offsets * factor,
            root_translation=self.root_translation * factor,
            joint_translations=jt,
            end_sites={k: v * factor for k, v in self.end_sites.items()},
        )


def detect_unit(raw_extent: float) -> str:
    """The unit in `UNIT_SCALES` whose reading of a rest-pose extent (file units) is closest to a 1.7 m person."""
    if not np.isfinite(raw_extent) or raw_extent <= 0:
        return "m"
    names = list(UNIT_SCALES)
    err = [abs(np.log(raw_extent * UNIT_SCALES[n] / TYPICAL_HEIGHT_M)) for n in names]
    return names[int(np.argmin(err))]
