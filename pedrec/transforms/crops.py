"""Person crops: box -> centre/size, the 2x3 affine to the network input, warping and its inverse.

All affines here map PedRec pixel coordinates (origin at the image's top-left *corner*, pixel (i, j)
centred at (j + 0.5, i + 0.5)) of the full image to the same convention in the crop. OpenCV's
``warpAffine`` puts pixel centres at integers; :func:`to_opencv_affine` does that 0.5 px shift so a
labelled point and the image content under it move together.
"""

from __future__ import annotations

import cv2
import numpy as np

#: Network input size (height, width).
DEFAULT_OUTPUT_SIZE: tuple[int, int] = (256, 192)
#: Box padding factor applied after fixing the aspect ratio.
BOX_PADDING: float = 1.25


def box_to_center_size(
    bbox: np.ndarray, aspect: float = DEFAULT_OUTPUT_SIZE[1] / DEFAULT_OUTPUT_SIZE[0], padding: float = BOX_PADDING
) -> tuple[np.ndarray, np.ndarray]:
    """Box (x, y, w, h) -> centre (2,) and crop size (2,) = (w, h) px.

    The box grows (never shrinks) to the aspect ratio w/h = `aspect`, then both sides are scaled by
    `padding`.
    """
    x, y, w, h = (float(v) for v in np.asarray(bbox, dtype=np.float64).reshape(4))
    if not (w > 0 or h > 0):
        raise ValueError(f"box {bbox!r} has no extent")
    center = np.array([x + w / 2.0, y + h / 2.0])
    if w > aspect * h:
        h = w / aspect
    else:
        w = h * aspect
    return center, np.array([w, h]) * padding


def crop_affine(
    center: np.ndarray,
    size: np.ndarray,
    output_size: tuple[int, int] = DEFAULT_OUTPUT_SIZE,
    rotation_deg: float = 0.0,
    flip: bool = False,
) -> np.ndarray:
    """The 2x3 affine taking full-image pixels to crop pixels (PedRec corner convention).

    The region of `size` (w, h) px around `center` fills the `output_size` (H, W) crop.
    `rotation_deg` > 0 turns the crop content counter-clockwise on screen (the region is rotated
    about `center`); `flip` mirrors the crop horizontally (x -> W - x) after that.
    """
    out_h, out_w = output_size
    sx, sy = out_w / float(size[0]), out_h / float(size[1])
    a = np.radians(rotation_deg)
    c, s = np.cos(a), np.sin(a)
    # y points down, so a counter-clockwise turn on screen is [[c, s], [-s, c]] in pixel axes.
    rot = np.array([[c, s], [-s, c]])
    lin = np.diag([sx, sy]) @ rot
    t = np.array([out_w / 2.0, out_h / 2.0]) - lin @ np.asarray(center, dtype=np.float64)
    m = np.concatenate([lin, t[:, None]], axis=1)
    if flip:
        m = np.array([[-1.0, 0.0, out_w], [0.0, 1.0, 0.0]]) @ np.vstack([m, [0.0, 0.0, 1.0]])
    return m


def invert_affine(affine: np.ndarray) -> np.ndarray:
    """Inverse of a 2x3 affine (crop -> image for a crop affine)."""
    m = np.vstack([np.asarray(affine, dtype=np.float64), [0.0, 0.0, 1.0]])
    return np.linalg.inv(m)[:2]


def transform_points(points: np.ndarray, affine: np.ndarray) -> np.ndarray:
    """Apply a 2x3 affine to points (..., 2) (extra channels beyond x, y are dropped)."""
    p = np.asarray(points, dtype=np.float64)[..., :2]
    m = np.asarray(affine, dtype=np.float64)
    return p @ m[:, :2].T + m[:, 2]


def to_opencv_affine(affine: np.ndarray) -> np.ndarray:
    """A corner-convention affine -> the matrix ``cv2.warpAffine`` needs (pixel centres at integers)."""
    m = np.asarray(affine, dtype=np.float64)
    out = m.copy()
    out[:, 2] = m[:, 2] + m[:, :2] @ np.array([0.5, 0.5]) - 0.5
    return out


def warp_image(
    image: np.ndarray,
    affine: np.ndarray,
    output_size: tuple[int, int] = DEFAULT_OUTPUT_SIZE,
    border_value: int | tuple[int, ...] = 0,
    interpolation: int = cv2.INTER_LINEAR,
) -> np.ndarray:
    """Warp `image` (H, W[, C]) with a corner-convention affine into an `output_size` (H, W) crop."""
    out_h, out_w = output_size
    if isinstance(border_value, int):
        border_value = (border_value,) * 4
    return cv2.warpAffine(
        np.ascontiguousarray(image),
        to_opencv_affine(affine),
        (int(out_w), int(out_h)),
        flags=interpolation,
        borderMode=cv2.BORDER_CONSTANT,
        borderValue=border_value,
    )


def crop_person(
    image: np.ndarray,
    bbox: np.ndarray,
    output_size: tuple[int, int] = DEFAULT_OUTPUT_SIZE,
    padding: float = BOX_PADDING,
) -> tuple[np.ndarray, np.ndarray]:
    """Crop a person box (aspect of `output_size`, x`padding`) -> (crop, affine image->crop)."""
    center, size = box_to_center_size(bbox, output_size[1] / output_size[0], padding)
    affine = crop_affine(center, size, output_size)
    return warp_image(image, affine, output_size), affine


def crop_to_image(points: np.ndarray, affine: np.ndarray) -> np.ndarray:
    """Map crop-pixel predictions (..., 2) back to full-image pixels with the crop's affine."""
    return transform_points(points, invert_affine(affine))
