"""Encoding and decoding of the images stored in dataset shards (RGB in, RGB out)."""

from __future__ import annotations

import cv2
import numpy as np


def encode_image(rgb: np.ndarray, fmt: str = "png", jpeg_quality: int = 92) -> bytes:
    """Encode an HxWx3 uint8 RGB image (or HxW uint8/uint16 map) as PNG or JPEG bytes."""
    img = np.asarray(rgb)
    if img.ndim == 3:
        img = cv2.cvtColor(img, cv2.COLOR_RGB2BGR)
    fmt = fmt.lower()
    if fmt == "png":
        ok, buf = cv2.imencode(".png", img, [cv2.IMWRITE_PNG_COMPRESSION, 1])
    elif fmt in ("jpg", "jpeg"):
        ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, int(jpeg_quality)])
    else:
        raise ValueError(f"unknown image format {fmt!r} (png or jpg)")
    if not ok:
        raise ValueError(f"could not encode image of shape {img.shape} as {fmt}")
    return buf.tobytes()


def decode_image(data: bytes | np.ndarray, what: str = "image") -> np.ndarray:
    """Decode PNG/JPEG bytes to HxWx3 uint8 RGB; `what` names the source in errors."""
    img = _imdecode(data, cv2.IMREAD_COLOR)
    if img is None or img.ndim != 3:
        raise ValueError(f"{what}: not a decodable PNG/JPEG ({len(bytes(data))} bytes)")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def _imdecode(data: bytes | np.ndarray, flags: int) -> np.ndarray | None:
    """cv2.imdecode, None for anything it cannot decode (it asserts on an empty buffer)."""
    buf = np.frombuffer(bytes(data) if not isinstance(data, np.ndarray) else data.tobytes(), dtype=np.uint8)
    if buf.size == 0:
        return None
    try:
        return cv2.imdecode(buf, flags)
    except cv2.error:
        return None


def decode_map(data: bytes | np.ndarray, what: str = "map") -> np.ndarray:
    """Decode a single-channel PNG (uint8 or uint16) as stored for depth and segmentation maps."""
    img = _imdecode(data, cv2.IMREAD_UNCHANGED)
    if img is None:
        raise ValueError(f"{what}: not a decodable PNG ({len(bytes(data))} bytes)")
    return img


def read_image_file(path: str) -> np.ndarray:
    """Read an image file as HxWx3 uint8 RGB; FileNotFoundError names a missing or unreadable file."""
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise FileNotFoundError(f"image not found or unreadable: {path}")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)
