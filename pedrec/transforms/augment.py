"""Training augmentation and the sample -> network-batch encoding (numpy + OpenCV, no torch).

:func:`encode_sample` crops one :class:`~pedrec.dataset.sample.Sample` with given
:class:`AugmentParams` and returns the batch dict of the training contract (docs/model.md):

    image (3, H, W) float32 ImageNet-normalised     crop_affine (2, 3) float32 image px -> crop px
    joints_2d (26, 2) [x / W, y / H]                joints_2d_valid (26,) bool
    joints_3d (26, 3) (mm + 1500) / 3000            joints_3d_valid (26,) bool
    visibility (26,) float32 0/1                    visibility_supported (26,) bool
    body_orientation, head_orientation (2,) [theta / 180, phi / 360]
    has_body_theta, has_body_phi, has_head_theta, has_head_phi () bool

:func:`sample_params` draws the paper's augmentation from a seeded ``numpy.random.Generator``:
scale +-25 %, rotation +-30 deg in 50 % of the samples only when the sample has no orientation
label, horizontal flip in 50 %. A flip swaps left/right joints and maps phi -> 180 - phi
(:mod:`pedrec.geometry`). Joints that land outside the crop lose their 2D label and are marked
not visible (3D labels stay: the 3D pose does not depend on the crop).

:func:`to_model_frame` turns a sample's camera-frame phi labels into the model's orientation frame: the one
place the targets change frame (training and the model-frame scores of `pedrec eval` use it).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pedrec.codecs import IMAGENET_MEAN, IMAGENET_STD, encode_joints_2d, encode_joints_3d, encode_orientation
from pedrec.dataset.sample import Sample
from pedrec.geometry import change_phi_frame, flip_joint_flags, flip_joints_2d, flip_joints_3d, flip_orientation
from pedrec.transforms.crops import (
    BOX_PADDING,
    DEFAULT_OUTPUT_SIZE,
    box_to_center_size,
    crop_affine,
    transform_points,
    warp_image,
)

#: ImageNet normalisation of RGB in [0, 1] (the same values as pedrec.nn.model, which is torch-side).


@dataclass(frozen=True)
class AugmentConfig:
    """Augmentation ranges (paper defaults). Set a probability to 0 to switch that part off."""

    scale: float = 0.25  # crop size x U(1 - scale, 1 + scale)
    rotation_deg: float = 30.0  # U(-rotation_deg, rotation_deg)
    rotation_prob: float = 0.5  # only for samples without orientation labels
    flip_prob: float = 0.5


@dataclass(frozen=True)
class AugmentParams:
    """One draw of augmentation: crop-size factor, in-plane rotation (deg, counter-clockwise), flip."""

    scale: float = 1.0
    rotation_deg: float = 0.0
    flip: bool = False


NO_AUGMENTATION = AugmentParams()


def sample_params(
    rng: np.random.Generator, has_orientation: bool, config: AugmentConfig = AugmentConfig()
) -> AugmentParams:
    """Draw augmentation parameters; the same generator state gives the same draw."""
    u = rng.random(4)
    scale = 1.0 + config.scale * (2.0 * u[0] - 1.0)
    rotation = 0.0
    if not has_orientation and u[1] < config.rotation_prob:
        rotation = config.rotation_deg * (2.0 * u[2] - 1.0)
    return AugmentParams(scale=float(scale), rotation_deg=float(rotation), flip=bool(u[3] < config.flip_prob))


def to_model_frame(sample: Sample, frame: str) -> tuple[Sample, np.ndarray | None]:
    """The sample with its phi labels in orientation frame `frame` -> (sample, hip position or None).

    The ray is the one through the hip (``env_position``). A sample without a 3D hip position (e.g. COCO)
    keeps its camera-frame labels: without intrinsics the ray is unknown.
    """
    hip = None if sample.env_position is None else np.asarray(sample.env_position, dtype=np.float64)
    if frame == "camera" or hip is None:
        return sample, hip
    body, head = np.array(sample.body_orientation, np.float64), np.array(sample.head_orientation, np.float64)
    body[1] = change_phi_frame(body[1], hip, "camera", frame)
    head[1] = change_phi_frame(head[1], hip, "camera", frame)
    return dataclasses.replace(sample, body_orientation=body, head_orientation=head), hip


def normalize_image(crop: np.ndarray) -> np.ndarray:
    """HxWx3 uint8 RGB -> (3, H, W) float32, ImageNet mean/std normalised."""
    img = np.asarray(crop)
    if img.ndim != 3 or img.shape[2] != 3:
        raise ValueError(f"expected an HxWx3 RGB image, got shape {img.shape}")
    x = (img.astype(np.float32) / 255.0 - IMAGENET_MEAN) / IMAGENET_STD
    return np.ascontiguousarray(x.transpose(2, 0, 1))


def denormalize_image(chw: np.ndarray) -> np.ndarray:
    """Inverse of :func:`normalize_image` (for drawing): (3, H, W) float -> HxWx3 uint8 RGB."""
    x = np.asarray(chw, dtype=np.float32).transpose(1, 2, 0) * IMAGENET_STD + IMAGENET_MEAN
    return np.clip(np.rint(x * 255.0), 0, 255).astype(np.uint8)


def _rotation_z(angle_deg: float) -> np.ndarray:
    """Camera-frame rotation about the optical axis matching a counter-clockwise on-screen image turn."""
    a = np.radians(angle_deg)
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def crop_sample(
    sample: Sample,
    params: AugmentParams = NO_AUGMENTATION,
    output_size: tuple[int, int] = DEFAULT_OUTPUT_SIZE,
    image: np.ndarray | None = None,
    padding: float = BOX_PADDING,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Crop and augment one sample -> (uint8 RGB crop, labels in crop pixels / mm / degrees).

    Labels: joints_2d (26, 2) crop px, joints_2d_valid, joints_3d (26, 3) hip-relative mm,
    joints_3d_valid, visibility, visibility_supported (bool), body/head_orientation (2,) degrees,
    the four has_* flags and crop_affine (2, 3).
    """
    if params.rotation_deg != 0.0 and sample.has_orientation:
        raise ValueError(
            f"sample {sample.key or '?'}: rotation augmentation is only defined for samples without orientation labels"
        )
    out_h, out_w = output_size
    center, size = box_to_center_size(sample.bbox, out_w / out_h, padding)
    affine = crop_affine(center, size * params.scale, output_size, params.rotation_deg)
    joints_2d = transform_points(sample.joints_2d, affine)
    v2 = np.asarray(sample.joints_2d_valid, dtype=bool).copy()
    v3 = np.asarray(sample.joints_3d_valid, dtype=bool).copy()
    vis = np.asarray(sample.visibility, dtype=bool).copy()
    sup = np.asarray(sample.visibility_supported, dtype=bool).copy()
    joints_3d = np.asarray(sample.joints_3d, dtype=np.float64)
    if params.rotation_deg != 0.0:
        joints_3d = joints_3d @ _rotation_z(params.rotation_deg).T
    body = np.asarray(sample.body_orientation, dtype=np.float64)
    head = np.asarray(sample.head_orientation, dtype=np.float64)
    if params.flip:
        affine = np.array([[-1.0, 0.0, out_w], [0.0, 1.0, 0.0]]) @ np.vstack([affine, [0.0, 0.0, 1.0]])
        joints_2d = flip_joints_2d(joints_2d, out_w)
        joints_3d = flip_joints_3d(joints_3d)
        v2, v3, vis, sup = (flip_joint_flags(f) for f in (v2, v3, vis, sup))
        body, head = flip_orientation(body), flip_orientation(head)

    inside = (joints_2d[:, 0] >= 0) & (joints_2d[:, 0] < out_w) & (joints_2d[:, 1] >= 0) & (joints_2d[:, 1] < out_h)
    v2 &= inside
    vis &= inside
    if image is None:
        image = sample.load_image()
    crop = warp_image(image, affine, output_size)
    labels = {
        "joints_2d": np.where(v2[:, None], joints_2d, 0.0),
        "joints_2d_valid": v2,
        "joints_3d": np.where(v3[:, None], joints_3d, 0.0),
        "joints_3d_valid": v3,
        "visibility": vis & sup,
        "visibility_supported": sup,
        "body_orientation": body,
        "head_orientation": head,
        "has_body_theta": np.bool_(sample.has_body_theta),
        "has_body_phi": np.bool_(sample.has_body_phi),
        "has_head_theta": np.bool_(sample.has_head_theta),
        "has_head_phi": np.bool_(sample.has_head_phi),
        "crop_affine": affine.astype(np.float32),
    }
    return crop, labels


def encode_sample(
    sample: Sample,
    params: AugmentParams = NO_AUGMENTATION,
    output_size: tuple[int, int] = DEFAULT_OUTPUT_SIZE,
    image: np.ndarray | None = None,
    padding: float = BOX_PADDING,
    photometric: Callable[[np.ndarray], np.ndarray] | None = None,
) -> dict[str, np.ndarray]:
    """Crop, augment and encode one sample into the training batch contract (see the module doc).

    `photometric`, if given, changes the uint8 crop's appearance before normalisation (labels untouched).
    """
    crop, lab = crop_sample(sample, params, output_size, image, padding)
    if photometric is not None:
        crop = photometric(crop)
    out_h, out_w = output_size
    v2, v3 = lab["joints_2d_valid"], lab["joints_3d_valid"]
    return {
        "image": normalize_image(crop),
        "joints_2d": np.where(v2[:, None], encode_joints_2d(lab["joints_2d"], (out_w, out_h)), 0.0).astype(np.float32),
        "joints_2d_valid": v2,
        "joints_3d": np.where(v3[:, None], encode_joints_3d(lab["joints_3d"]), 0.0).astype(np.float32),
        "joints_3d_valid": v3,
        "visibility": lab["visibility"].astype(np.float32),
        "visibility_supported": lab["visibility_supported"],
        "body_orientation": encode_orientation(lab["body_orientation"]),
        "head_orientation": encode_orientation(lab["head_orientation"]),
        "has_body_theta": lab["has_body_theta"],
        "has_body_phi": lab["has_body_phi"],
        "has_head_theta": lab["has_head_theta"],
        "has_head_phi": lab["has_head_phi"],
        "crop_affine": lab["crop_affine"],
    }


def augment_sample(
    sample: Sample,
    rng: np.random.Generator,
    config: AugmentConfig = AugmentConfig(),
    output_size: tuple[int, int] = DEFAULT_OUTPUT_SIZE,
    image: np.ndarray | None = None,
    photometric: Callable[[np.ndarray], np.ndarray] | None = None,
) -> dict[str, np.ndarray]:
    """Draw augmentation from `rng` and encode the sample (training path)."""
    params = sample_params(rng, sample.has_orientation, config)
    return encode_sample(sample, params, output_size, image, photometric=photometric)
