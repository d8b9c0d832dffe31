"""Network outputs (normalised units, crop frame) -> predictions in image pixels, mm and degrees (numpy only).

The inverse of the encoding in :mod:`pedrec.transforms.augment` / :mod:`pedrec.codecs`:
2D joints [x / W, y / H] of the crop go back to full-image pixels through the inverse crop affine, 3D joints
(mm + 1500) / 3000 to hip-relative mm, orientation [theta / 180, phi / 360] to degrees.

Flip test: a horizontally flipped crop (affine with ``flip=True``) shows a mirrored person, so the network's
"left wrist" there is the person's right wrist. :func:`unflip_predictions` swaps left/right joints, mirrors the
3D x axis and maps phi -> 180 - phi; 2D needs no mirroring because the flipped affine's inverse already maps
crop pixels back to the unflipped image. :func:`merge_flip` averages the two predictions, except phi: that comes
from the view whose phi distribution is sharper (``phi_confidence``), because two angles that disagree average to
one between them that neither view predicted.

Orientation frame: a model trained in the allocentric frame predicts ray-relative phi; :func:`to_camera_frame`
is the one way out, turning it into camera-frame phi through each person's viewing ray (:func:`viewing_rays`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from pedrec.codecs import decode_joints_2d, decode_joints_3d, decode_orientation
from pedrec.geometry import (
    change_phi_frame,
    flip_joint_flags,
    flip_joints_3d,
    flip_orientation,
    pixel_ray,
    wrap_degrees,
)
from pedrec.skeleton import FLIP_PERMUTATION, NUM_JOINTS, ROOT_JOINT
from pedrec.transforms.crops import invert_affine

#: Raw output names a predictor returns (normalised units, see pedrec.nn.model.PedRecOutput).
RAW_KEYS: tuple[str, ...] = ("joints_2d", "joints_3d", "visibility", "orientation")
#: Optional raw output: (N, 2) [body, head] length of the expected unit vector of the phi bins, in [0, 1].
PHI_CONFIDENCE_KEY: str = "phi_confidence"


@dataclass
class Predictions:
    """Decoded predictions of N person crops.

    joints_2d (N, 26, 2) full-image px; joints_3d (N, 26, 3) hip-relative mm (camera axes);
    visibility (N, 26) in [0, 1]; body / head (N, 2) [theta, phi] degrees, camera frame once past
    :func:`to_camera_frame`; phi_confidence (N, 2) [body, head] in [0, 1] (see :data:`PHI_CONFIDENCE_KEY`), NaN
    when the predictor gave none; model_phi (N, 2) [body, head] phi in the model's own orientation frame, when
    asked for (else None).
    """

    joints_2d: np.ndarray
    joints_3d: np.ndarray
    visibility: np.ndarray
    body: np.ndarray
    head: np.ndarray
    phi_confidence: np.ndarray | None = None
    model_phi: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.phi_confidence is None:
            self.phi_confidence = np.full((len(self.body), 2), np.nan)

    def __len__(self) -> int:
        return int(self.joints_2d.shape[0])

    @staticmethod
    def concatenate(parts: list[Predictions]) -> Predictions:
        """Stack several batches in order (an empty list gives N = 0)."""
        if not parts:
            return Predictions(
                np.zeros((0, NUM_JOINTS, 2)), np.zeros((0, NUM_JOINTS, 3)), np.zeros((0, NUM_JOINTS)),
                np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)),
            )
        out = {}
        for f in fields(Predictions):
            values = [getattr(p, f.name) for p in parts]
            out[f.name] = None if any(v is None for v in values) else np.concatenate(values)
        return Predictions(**out)

    def take(self, index: np.ndarray | slice) -> Predictions:
        """A subset of the persons."""
        return Predictions(**{f.name: None if getattr(self, f.name) is None else getattr(self, f.name)[index]
                              for f in fields(Predictions)})


def _check_raw(raw: dict[str, np.ndarray]) -> int:
    missing = [k for k in RAW_KEYS if k not in raw]
    if missing:
        raise KeyError(f"raw network outputs lack {missing}; expected {RAW_KEYS}")
    n = np.asarray(raw["joints_2d"]).shape[0]
    shapes = {"joints_2d": (n, NUM_JOINTS, 2), "joints_3d": (n, NUM_JOINTS, 3), "visibility": (n, NUM_JOINTS),
              "orientation": (n, 2, 2)}
    for key, shape in shapes.items():
        if np.asarray(raw[key]).shape != shape:
            raise ValueError(f"raw output {key!r} has shape {np.asarray(raw[key]).shape}, expected {shape}")
    return n


def decode_outputs(
    raw: dict[str, np.ndarray], affines: np.ndarray, input_size: tuple[int, int]
) -> Predictions:
    """Decode raw outputs of N crops taken with `affines` (N, 2, 3) image->crop at `input_size` (H, W).

    The result is in the frame of each crop's content: for flipped crops call :func:`unflip_predictions` next.
    """
    n = _check_raw(raw)
    aff = np.asarray(affines, dtype=np.float64)
    if aff.shape != (n, 2, 3):
        raise ValueError(f"expected {n} crop affines of shape (2, 3), got {aff.shape}")
    h, w = input_size
    crop_px = decode_joints_2d(np.asarray(raw["joints_2d"], dtype=np.float64), (w, h)).astype(np.float64)
    inv = np.stack([invert_affine(a) for a in aff]) if n else np.zeros((0, 2, 3))
    image_px = np.einsum("njk,nik->nji", crop_px, inv[:, :, :2]) + inv[:, None, :, 2]
    orient = decode_orientation(np.asarray(raw["orientation"], dtype=np.float64))
    confidence = None
    if PHI_CONFIDENCE_KEY in raw:
        confidence = np.asarray(raw[PHI_CONFIDENCE_KEY], dtype=np.float64)
        if confidence.shape != (n, 2):
            raise ValueError(f"raw output {PHI_CONFIDENCE_KEY!r} has shape {confidence.shape}, expected {(n, 2)}")
    return Predictions(
        joints_2d=image_px,
        joints_3d=decode_joints_3d(np.asarray(raw["joints_3d"])).astype(np.float64),
        visibility=np.asarray(raw["visibility"], dtype=np.float64),
        body=orient[:, 0],
        head=orient[:, 1],
        phi_confidence=confidence,
    )


def unflip_predictions(pred: Predictions) -> Predictions:
    """Predictions of flipped crops (already mapped to image px) -> the unflipped person's labels.

    Applying it twice gives the input back.
    """
    return Predictions(
        joints_2d=np.asarray(pred.joints_2d)[:, FLIP_PERMUTATION],
        joints_3d=flip_joints_3d(pred.joints_3d),
        visibility=flip_joint_flags(pred.visibility),
        body=flip_orientation(pred.body),
        head=flip_orientation(pred.head),
        phi_confidence=pred.phi_confidence,
    )


def circular_mean_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Circular mean of two angle arrays in degrees, in [0, 360).

    Opposite angles (no defined mean) give the mean of the unit vectors' atan2, i.e. a + 90 by rounding.
    """
    ra, rb = np.radians(np.asarray(a, dtype=np.float64)), np.radians(np.asarray(b, dtype=np.float64))
    return wrap_degrees(np.degrees(np.arctan2(np.sin(ra) + np.sin(rb), np.cos(ra) + np.cos(rb))))


def merge_flip(pred: Predictions, flipped: Predictions) -> Predictions:
    """Merge a prediction with the unflipped prediction of the flipped crop (flip test).

    Joints, visibility and theta are averaged. Phi is taken from the view with the larger ``phi_confidence``:
    averaging two views that disagree (one says front, the other side) gives an angle neither predicted; on the
    SIM-C01-style set the average scored below the unflipped view alone (docs/evaluation.md).
    Where a confidence is missing (NaN), phi is the circular mean of the two.
    """
    if len(pred) != len(flipped):
        raise ValueError(f"flip test: {len(pred)} predictions but {len(flipped)} flipped predictions")
    f = unflip_predictions(flipped)
    c, cf = pred.phi_confidence, f.phi_confidence
    known = np.isfinite(c) & np.isfinite(cf)
    take_flipped = known & (cf > c)

    def orient(p: np.ndarray, q: np.ndarray, part: int) -> np.ndarray:
        phi = np.where(known[:, part], np.where(take_flipped[:, part], q[:, 1], p[:, 1]),
                       circular_mean_deg(p[:, 1], q[:, 1]))
        return np.stack([0.5 * (p[:, 0] + q[:, 0]), phi], axis=-1)

    return Predictions(
        joints_2d=0.5 * (pred.joints_2d + f.joints_2d),
        joints_3d=0.5 * (pred.joints_3d + f.joints_3d),
        visibility=0.5 * (pred.visibility + f.visibility),
        body=orient(pred.body, f.body, 0),
        head=orient(pred.head, f.head, 1),
        phi_confidence=np.maximum(c, cf),  # NaN where either is
    )


def hip_rays(pred: Predictions, K: np.ndarray) -> np.ndarray:
    """(N, 3) viewing rays through the predicted hip pixels; K (3, 3), or (N, 3, 3) one per person."""
    return pixel_ray(pred.joints_2d[:, ROOT_JOINT], K)


def viewing_rays(pred: Predictions, K: np.ndarray, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) camera-frame points on each person's viewing ray and (N,) whether it goes through the hip pixel.

    Where the intrinsics K (N, 3, 3) are known the ray goes through the predicted hip pixel (what inference has),
    else through the known hip position (N, 3); rows with neither (NaN inputs) are NaN.
    """
    K, positions = np.asarray(K, np.float64), np.asarray(positions, np.float64)
    has_k = np.all(np.isfinite(K.reshape(len(K), -1)), axis=1) & np.all(
        np.isfinite(pred.joints_2d[:, ROOT_JOINT]), axis=1)
    rays = np.where(np.all(np.isfinite(positions), axis=1)[:, None], positions, np.nan)
    if has_k.any():
        rays[has_k] = hip_rays(pred.take(has_k), K[has_k])
    return rays, has_k


def to_camera_frame(pred: Predictions, frame: str, rays: np.ndarray, keep_model_phi: bool = False) -> Predictions:
    """Predictions of a model trained in orientation `frame` with body and head phi in the camera frame.

    `rays` (N, 3) are camera-frame points on each person's viewing ray (:func:`viewing_rays`); rows without a
    finite ray keep the model's phi, as the training targets of such samples stayed in the camera frame. With
    `keep_model_phi` the model's own phi is kept in ``model_phi``.
    """
    model_phi = np.stack([pred.body[:, 1], pred.head[:, 1]], axis=-1) if keep_model_phi else None
    body, head = pred.body, pred.head
    if frame != "camera" and len(pred):
        rows = np.all(np.isfinite(np.asarray(rays, np.float64)), axis=1)
        r = np.asarray(rays)[rows]
        body, head = body.copy(), head.copy()
        for arr in (body, head):
            arr[rows, 1] = change_phi_frame(arr[rows, 1], r, frame, "camera")
    return replace(pred, body=body, head=head, model_phi=model_phi)
