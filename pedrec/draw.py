"""Overlays for predictions (OpenCV, numpy; images are HxWx3 uint8 RGB): skeleton, orientation arrows,
a small 3D skeleton view, and contact sheets of person crops with their predicted orientation.

Orientation arrows are a top-down (bird's-eye) view drawn in the image plane: the arrow for [theta, phi]
points along (cos phi, -sin phi) in pixel axes, so phi 0 points right, 90 up (away from the camera),
180 left and 270 down (towards the viewer). Its length is L * max(sin theta, 0.25): a horizontal direction
(theta 90) is drawn full length and a steep up/down look short. Body arrows start at the hip centre, head
arrows at the head centre; a faint circle of radius L marks full length.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from pedrec.skeleton import JOINT_COLORS, JOINT_INDEX, LIMB_COLORS, LIMBS

BODY_ARROW_COLOR: tuple[int, int, int] = (255, 220, 0)
HEAD_ARROW_COLOR: tuple[int, int, int] = (255, 0, 255)
_HEAD = [JOINT_INDEX[n] for n in ("head_lower", "head_upper")]


def _pt(p: np.ndarray) -> tuple[int, int]:
    return int(round(float(p[0]))), int(round(float(p[1])))


def orientation_vector(angles: np.ndarray, length: float) -> np.ndarray:
    """Image-plane arrow (dx, dy) px of [theta, phi] degrees (see the module doc)."""
    theta, phi = np.radians(float(angles[0])), np.radians(float(angles[1]))
    scale = length * max(abs(np.sin(theta)), 0.25)
    return np.array([np.cos(phi), -np.sin(phi)]) * scale


def draw_skeleton(
    image: np.ndarray, joints_2d: np.ndarray, confidence: np.ndarray | None = None, threshold: float = 0.0,
    thickness: int = 2,
) -> np.ndarray:
    """Draw limbs and joints (pedrec.skeleton colours) in place; joints below `threshold` confidence are skipped."""
    j = np.asarray(joints_2d, dtype=np.float64)
    ok = np.all(np.isfinite(j[:, :2]), axis=1)
    if confidence is not None:
        ok &= np.asarray(confidence) >= threshold
    for (a, b), color in zip(LIMBS, LIMB_COLORS, strict=True):
        if ok[a] and ok[b]:
            cv2.line(image, _pt(j[a]), _pt(j[b]), color, thickness, cv2.LINE_AA)
    for i, color in enumerate(JOINT_COLORS):
        if ok[i]:
            cv2.circle(image, _pt(j[i]), thickness + 1, color, -1, cv2.LINE_AA)
    return image


def draw_arrow(
    image: np.ndarray, origin: np.ndarray, angles: np.ndarray, length: float, color: tuple[int, int, int],
    thickness: int = 2,
) -> np.ndarray:
    """One orientation arrow (module doc) from `origin` (x, y) px, in place."""
    o = np.asarray(origin, dtype=np.float64)
    cv2.circle(image, _pt(o), max(int(length), 1), tuple(int(c * 0.5) for c in color), 1, cv2.LINE_AA)
    tip = o + orientation_vector(angles, length)
    cv2.arrowedLine(image, _pt(o), _pt(tip), color, thickness, cv2.LINE_AA, tipLength=0.3)
    return image


def draw_orientations(
    image: np.ndarray, joints_2d: np.ndarray, body: np.ndarray, head: np.ndarray, length: float
) -> np.ndarray:
    """Body arrow at the hip centre and head arrow at the head centre, in place."""
    j = np.asarray(joints_2d, dtype=np.float64)
    draw_arrow(image, j[JOINT_INDEX["hip_center"]], body, length, BODY_ARROW_COLOR)
    draw_arrow(image, j[_HEAD].mean(axis=0), head, 0.6 * length, HEAD_ARROW_COLOR)
    return image


def skeleton_3d_view(
    joints_3d: np.ndarray, size: int = 120, yaw_deg: float = 30.0, pitch_deg: float = 15.0
) -> np.ndarray:
    """A small (size x size) RGB panel with the 3D skeleton (mm, camera axes), orthographic, turned by yaw/pitch.

    At yaw 0 / pitch 0 it is the camera's own view; the default turn shows depth. The scale is fixed
    (a 2 m tall cube fills the panel) so poses can be compared between persons.
    """
    p = np.asarray(joints_3d, dtype=np.float64)
    p = p - p[JOINT_INDEX["hip_center"]]
    y, x = np.radians(yaw_deg), np.radians(pitch_deg)
    ry = np.array([[np.cos(y), 0, np.sin(y)], [0, 1, 0], [-np.sin(y), 0, np.cos(y)]])
    rx = np.array([[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])
    q = p @ (rx @ ry).T
    scale = size / 2200.0
    uv = np.stack([size / 2 + q[:, 0] * scale, size / 2 - q[:, 1] * scale], axis=1)
    panel = np.full((size, size, 3), 30, np.uint8)
    ground = size / 2 + 950 * scale
    cv2.line(panel, (0, int(ground)), (size - 1, int(ground)), (70, 70, 70), 1)
    draw_skeleton(panel, uv, thickness=1)
    cv2.rectangle(panel, (0, 0), (size - 1, size - 1), (200, 200, 200), 1)
    return panel


def _label(image: np.ndarray, text: str, org: tuple[int, int], scale: float = 0.4) -> None:
    cv2.putText(image, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(image, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1, cv2.LINE_AA)


def annotate_image(
    image: np.ndarray,
    boxes: Sequence[Sequence[float]],
    joints_2d: np.ndarray,
    visibility: np.ndarray,
    joints_3d: np.ndarray,
    body: np.ndarray,
    head: np.ndarray,
    threshold: float = 0.0,
    inset_size: int = 120,
    max_insets: int = 6,
) -> np.ndarray:
    """A copy of `image` with box, number, skeleton and arrows per person and 3D insets along the right edge."""
    out = np.ascontiguousarray(image).copy()
    h, w = out.shape[:2]
    for i, box in enumerate(boxes):
        x, y, bw, bh = (float(v) for v in box[:4])
        cv2.rectangle(out, _pt((x, y)), _pt((x + bw, y + bh)), (255, 255, 255), 1)
        draw_skeleton(out, joints_2d[i], visibility[i], threshold)
        draw_orientations(out, joints_2d[i], body[i], head[i], length=max(0.25 * bh, 8.0))
        _label(out, str(i), _pt((x + 2, y + 14)))
    size = min(inset_size, h // max(min(len(boxes), max_insets), 1), w // 3)
    if size >= 24:
        for i in range(min(len(boxes), max_insets)):
            panel = skeleton_3d_view(joints_3d[i], size)
            _label(panel, str(i), (3, 12), 0.35)
            out[i * size : (i + 1) * size, w - size : w] = panel
    return out


def contact_sheet(
    crops: Sequence[np.ndarray],
    body: np.ndarray,
    head: np.ndarray,
    labels: Sequence[str] | None = None,
    columns: int = 10,
    cell_size: tuple[int, int] = (128, 96),
    notes: Sequence[str] | None = None,
    note_colors: Sequence[tuple[int, int, int]] | None = None,
) -> np.ndarray:
    """A grid image of person crops, each with its body (yellow) and head (magenta) phi arrow and a caption.

    crops: RGB images (resized to `cell_size` (H, W)); body/head: (N, 2) [theta, phi] degrees; notes: an optional
    third caption line per crop (e.g. the label and the error), drawn in `note_colors` (RGB, default black).
    """
    n = len(crops)
    if n == 0:
        raise ValueError("contact sheet: no crops")
    ch, cw = cell_size
    caption = 38 if notes is not None else 26
    cols = max(1, min(columns, n))
    rows = (n + cols - 1) // cols
    sheet = np.full((rows * (ch + caption), cols * cw, 3), 255, np.uint8)
    for i, crop in enumerate(crops):
        cell = cv2.resize(np.ascontiguousarray(crop), (cw, ch), interpolation=cv2.INTER_AREA)
        center = np.array([cw / 2, ch / 2])
        draw_arrow(cell, center + [0, 0.15 * ch], body[i], 0.3 * min(cw, ch), BODY_ARROW_COLOR)
        draw_arrow(cell, center - [0, 0.3 * ch], head[i], 0.2 * min(cw, ch), HEAD_ARROW_COLOR)
        r, c = divmod(i, cols)
        y0, x0 = r * (ch + caption), c * cw
        sheet[y0 : y0 + ch, x0 : x0 + cw] = cell
        text = f"b{body[i][1]:.0f} h{head[i][1]:.0f}"
        name = labels[i] if labels is not None else str(i)
        cv2.putText(sheet, name, (x0 + 2, y0 + ch + 10), cv2.FONT_HERSHEY_SIMPLEX, 0.32, (0, 0, 0), 1, cv2.LINE_AA)
        cv2.putText(sheet, text, (x0 + 2, y0 + ch + 22), cv2.FONT_HERSHEY_SIMPLEX, 0.32, (0, 0, 0), 1, cv2.LINE_AA)
        if notes is not None and notes[i]:
            color = tuple(int(v) for v in note_colors[i]) if note_colors is not None else (0, 0, 0)
            cv2.putText(sheet, notes[i], (x0 + 2, y0 + ch + 34), cv2.FONT_HERSHEY_SIMPLEX, 0.32, color, 1, cv2.LINE_AA)
    return sheet


def write_image(path: str, rgb: np.ndarray) -> None:
    """Write an RGB image atomically (format from the suffix, PNG by default)."""
    from pathlib import Path

    from pedrec.atomic import atomic_write

    suffix = Path(path).suffix or ".png"
    ok, buf = cv2.imencode(suffix, np.ascontiguousarray(rgb[:, :, ::-1]))
    if not ok:
        raise ValueError(f"cannot encode image for {path}")
    atomic_write(path, buf.tobytes())
