"""The labels that predictions are scored against: :class:`GroundTruth`, stacked over the evaluated persons.

:class:`LabelCollector` gathers them from Samples during the prediction pass (`pedrec eval`, the sim-to-real
check); the trainer builds one from its validation batches. Torch-free.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from pedrec.skeleton import NUM_JOINTS
from pedrec.transforms.augment import to_model_frame

#: Fields that describe where a label came from rather than the label itself (filled in when not given).
_SAMPLE_INFO: dict[str, tuple[tuple[int, ...], Any]] = {
    "position": ((3,), np.nan), "position_known": ((), False), "K": ((3, 3), np.nan), "bbox": ((4,), np.nan),
    "actions": ((), ""), "keys": ((), ""), "annotation_ids": ((), -1), "image_names": ((), ""),
}


@dataclass
class GroundTruth:
    """Labels of the evaluated persons, stacked (N first); 2D in the same pixels as the predictions.

    ``model_phi`` (N, 2) [body, head] holds the phi labels in the model's orientation frame
    (:func:`pedrec.transforms.augment.to_model_frame`: converted where the hip position is known). The sample
    information after it defaults to "unknown" (NaN, False, "" or -1) when not given.
    """

    joints_2d: np.ndarray
    joints_2d_valid: np.ndarray
    joints_3d: np.ndarray
    joints_3d_valid: np.ndarray
    visibility: np.ndarray
    visibility_supported: np.ndarray
    body: np.ndarray  # (N, 2) [theta, phi] degrees, camera frame
    head: np.ndarray
    has_body_theta: np.ndarray
    has_body_phi: np.ndarray
    has_head_theta: np.ndarray
    has_head_phi: np.ndarray
    model_phi: np.ndarray | None = None  # (N, 2) [body, head] phi in the model's frame; None: the camera-frame phi
    position: np.ndarray | None = None  # (N, 3) GT hip position mm, camera frame (NaN where unknown)
    position_known: np.ndarray | None = None  # (N,) the GT hip position exists
    K: np.ndarray | None = None  # (N, 3, 3) image intrinsics (NaN where unknown)
    bbox: np.ndarray | None = None
    actions: np.ndarray | None = None
    keys: np.ndarray | None = None
    annotation_ids: np.ndarray | None = None  # COCO annotation id or -1
    image_names: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = len(self.body)
        if self.model_phi is None:
            self.model_phi = np.stack([self.body[:, 1], self.head[:, 1]], axis=-1).astype(np.float64)
        for name, (shape, fill) in _SAMPLE_INFO.items():
            if getattr(self, name) is None:
                setattr(self, name, np.full((n, *shape), fill))

    def __len__(self) -> int:
        return int(len(self.body))


class LabelCollector:
    """Gathers a sample's labels while the predictor pass reads it (one pass over the dataset).

    `frame` is the predictor's orientation frame, for :attr:`GroundTruth.model_phi`.
    """

    def __init__(self, frame: str = "camera") -> None:
        self.frame = frame
        self.rows: dict[str, list] = {f.name: [] for f in fields(GroundTruth)}

    def __call__(self, s: Any) -> None:
        r = self.rows
        r["joints_2d"].append(np.asarray(s.joints_2d, np.float64)[:, :2])
        r["joints_2d_valid"].append(np.asarray(s.joints_2d_valid, bool))
        r["joints_3d"].append(np.asarray(s.joints_3d, np.float64))
        r["joints_3d_valid"].append(np.asarray(s.joints_3d_valid, bool))
        r["visibility"].append(np.asarray(s.visibility, bool))
        r["visibility_supported"].append(np.asarray(s.visibility_supported, bool))
        r["body"].append(np.asarray(s.body_orientation, np.float64))
        r["head"].append(np.asarray(s.head_orientation, np.float64))
        for k in ("has_body_theta", "has_body_phi", "has_head_theta", "has_head_phi"):
            r[k].append(bool(getattr(s, k)))
        model = to_model_frame(s, self.frame)[0]
        r["model_phi"].append(np.array([model.body_orientation[1], model.head_orientation[1]], np.float64))
        known = s.env_position is not None
        r["position"].append(np.asarray(s.env_position, np.float64) if known else np.full(3, np.nan))
        r["position_known"].append(known)
        r["K"].append(np.asarray(s.K, np.float64) if getattr(s, "K", None) is not None else np.full((3, 3), np.nan))
        r["bbox"].append(np.asarray(s.bbox, np.float64))
        r["actions"].append(str(s.action))
        r["keys"].append(str(s.key))
        r["annotation_ids"].append(int(s.meta.get("annotation_id", -1)))
        r["image_names"].append(str(s.meta.get("file_name", s.meta.get("image", ""))))

    def result(self) -> GroundTruth:
        out = {}
        for k, v in self.rows.items():
            if k in ("actions", "keys", "image_names"):
                out[k] = np.asarray(v, dtype=str)
            elif not v:
                shapes = {"joints_2d": (0, NUM_JOINTS, 2), "joints_3d": (0, NUM_JOINTS, 3), "body": (0, 2),
                          "head": (0, 2), "model_phi": (0, 2), "position": (0, 3), "bbox": (0, 4), "K": (0, 3, 3)}
                out[k] = np.zeros(shapes.get(k, (0, NUM_JOINTS) if "valid" in k or "visib" in k else (0,)))
            else:
                out[k] = np.stack(v) if isinstance(v[0], np.ndarray) else np.asarray(v)
        return GroundTruth(**out)
