"""The one in-memory sample structure that every reader (sim and real) produces.

A sample is one person in one image, with the labels its dataset has and flags that say which
labels exist. Arrays follow the conventions of :mod:`pedrec.geometry` and :mod:`pedrec.skeleton`.
Torch-free: the training code turns samples into tensors.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from pedrec.skeleton import NUM_JOINTS, from_coco17


def _zeros(*shape: int, dtype: type = np.float32) -> Callable[[], np.ndarray]:
    return lambda: np.zeros(shape, dtype=dtype)


@dataclass
class Sample:
    """One person in one image.

    Label flags:
      joints_2d_valid[j]   2D position of joint j is labelled (and visible where the dataset says so)
      joints_3d_valid[j]   3D position of joint j is labelled
      visibility_supported[j]  the dataset says whether joint j is visible (visibility label exists)
      has_body_theta / has_body_phi / has_head_theta / has_head_phi   orientation labels exist
    """

    dataset: str
    image_loader: Callable[[], np.ndarray] | None  # returns HxWx3 uint8 RGB, decoded lazily
    bbox: np.ndarray  # (4,) x, y, w, h px: the box the crop is taken from
    joints_2d: np.ndarray = field(default_factory=_zeros(NUM_JOINTS, 2))  # px, full image
    joints_2d_valid: np.ndarray = field(default_factory=_zeros(NUM_JOINTS, dtype=bool))
    joints_3d: np.ndarray = field(default_factory=_zeros(NUM_JOINTS, 3))  # mm, hip-relative, camera axes
    joints_3d_valid: np.ndarray = field(default_factory=_zeros(NUM_JOINTS, dtype=bool))
    visibility: np.ndarray = field(default_factory=_zeros(NUM_JOINTS, dtype=bool))  # joint visible
    visibility_supported: np.ndarray = field(default_factory=_zeros(NUM_JOINTS, dtype=bool))
    body_orientation: np.ndarray = field(default_factory=_zeros(2))  # theta, phi degrees
    head_orientation: np.ndarray = field(default_factory=_zeros(2))
    has_body_theta: bool = False
    has_body_phi: bool = False
    has_head_theta: bool = False
    has_head_phi: bool = False
    env_position: np.ndarray | None = None  # (3,) hip position, mm, camera frame
    K: np.ndarray | None = None  # (3,3) pixel intrinsics of the full image
    action: str = ""
    key: str = ""  # stable id, e.g. "<image_id>_<annotation_id>" or "<shard>:<record>"
    meta: dict = field(default_factory=dict)

    def load_image(self) -> np.ndarray:
        """Decode the full image (HxWx3 uint8 RGB)."""
        if self.image_loader is None:
            raise ValueError(f"sample {self.key or '?'} of dataset {self.dataset!r} has no image")
        return self.image_loader()

    @property
    def has_2d(self) -> bool:
        return bool(np.any(self.joints_2d_valid))

    @property
    def has_3d(self) -> bool:
        return bool(np.any(self.joints_3d_valid))

    @property
    def has_orientation(self) -> bool:
        return self.has_body_theta or self.has_body_phi or self.has_head_theta or self.has_head_phi


def coco17_joint_labels(keypoints: np.ndarray, occlusion_labelled: bool) -> dict[str, np.ndarray]:
    """The Sample joint fields of one person's COCO-17 keypoints ((17, 3): x, y, v = 0/1/2): the labelled joints
    (v > 0) as joints_2d / joints_2d_valid, and v = 2 as visible where the source labels occlusion at all."""
    joints, mapped = from_coco17(keypoints)
    labelled = mapped & (joints[:, 2] > 0)
    supported = labelled if occlusion_labelled else np.zeros(NUM_JOINTS, dtype=bool)
    return {
        "joints_2d": np.where(labelled[:, None], joints[:, :2], 0.0).astype(np.float32),
        "joints_2d_valid": labelled,
        "visibility": supported & (joints[:, 2] == 2),
        "visibility_supported": supported,
    }


class SampleList(Sequence):
    """Base of the dataset readers: indexing (negative indices, slices, range errors naming the dataset).

    Subclasses set `dataset_name`, implement `__len__` and `_sample(index)` for 0 <= index < len.
    """

    dataset_name: str = "dataset"

    def _sample(self, index: int) -> Sample:
        raise NotImplementedError

    def __getitem__(self, index):  # type: ignore[override]
        if isinstance(index, slice):
            return [self._sample(i) for i in range(*index.indices(len(self)))]
        n = len(self)
        if not -n <= index < n:
            raise IndexError(f"{self.dataset_name}: index {index} out of range for {n} samples")
        return self._sample(index % n)
