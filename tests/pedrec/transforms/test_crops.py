"""Person crops: box geometry, the pixel convention of the warp, inverse mapping."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from pedrec.transforms.crops import (
    box_to_center_size,
    crop_affine,
    crop_person,
    crop_to_image,
    invert_affine,
    to_opencv_affine,
    transform_points,
    warp_image,
)


def _blob(h: int, w: int, point: tuple[float, float], sigma: float = 2.5) -> np.ndarray:
    """A Gaussian dot centred at `point` in PedRec pixel coordinates (pixel (i, j) centre at j+.5, i+.5)."""
    ys, xs = np.mgrid[0:h, 0:w] + 0.5
    g = np.exp(-((xs - point[0]) ** 2 + (ys - point[1]) ** 2) / (2 * sigma**2))
    return np.rint(255 * g).astype(np.uint8)


def _centroid(img: np.ndarray) -> np.ndarray:
    ys, xs = np.mgrid[0 : img.shape[0], 0 : img.shape[1]] + 0.5
    w = img.astype(np.float64)
    w = np.where(w > 8, w, 0.0)  # ignore interpolation dust far from the dot
    return np.array([(xs * w).sum() / w.sum(), (ys * w).sum() / w.sum()])


def test_box_to_center_size_aspect_and_padding() -> None:
    c, s = box_to_center_size([10, 20, 30, 100])  # too narrow: width grows to 0.75 * 100
    np.testing.assert_allclose(c, [25, 70])
    np.testing.assert_allclose(s, [75 * 1.25, 100 * 1.25])
    c, s = box_to_center_size([0, 0, 120, 40], aspect=0.75, padding=1.0)  # too wide: height grows
    np.testing.assert_allclose(s, [120, 160])
    with pytest.raises(ValueError, match="no extent"):
        box_to_center_size([0, 0, 0, 0])


def test_crop_affine_maps_region_onto_output() -> None:
    center, size = np.array([100.0, 80.0]), np.array([60.0, 80.0])
    m = crop_affine(center, size, (256, 192))
    corners = center + np.array([[-30, -40], [30, -40], [30, 40], [-30, 40]])
    np.testing.assert_allclose(transform_points(corners, m), [[0, 0], [192, 0], [192, 256], [0, 256]], atol=1e-9)
    # counter-clockwise on screen: a point right of the centre moves up
    r = crop_affine(center, size, (256, 192), rotation_deg=90)
    q = transform_points(center + [10, 0], r) - [96, 128]
    assert q[1] < -30 and abs(q[0]) < 1e-9
    f = crop_affine(center, size, (256, 192), flip=True)
    np.testing.assert_allclose(transform_points(corners, f), [[192, 0], [0, 0], [0, 256], [192, 256]], atol=1e-9)


@pytest.mark.parametrize(
    ("size", "rotation", "flip"),
    [((24.0, 32.0), 0.0, False), ((24.0, 32.0), 23.0, True), ((300.0, 400.0), -17.0, False), ((96, 128), 0, True)],
)
def test_dot_lands_on_transformed_label(size: tuple[float, float], rotation: float, flip: bool) -> None:
    """A labelled point and the image content under it move together (the 0.5 px convention)."""
    point = (201.3, 149.6)
    image = _blob(300, 400, point, sigma=2.5 if size[0] < 100 else 6.0)
    m = crop_affine(np.array([204.0, 151.0]), np.array(size), (128, 96), rotation, flip)
    crop = warp_image(image, m, (128, 96))
    expected = transform_points(np.array(point), m)
    assert np.linalg.norm(_centroid(crop) - expected) < 0.2
    # without the half-pixel shift, a 4x upscale would be off by 1.5 px per axis
    if size[0] == 24.0 and not rotation:
        naive = cv2.warpAffine(image, m, (96, 128), flags=cv2.INTER_LINEAR)
        assert np.linalg.norm(_centroid(naive) - expected) > 1.5


def test_flip_is_the_mirror_of_the_unflipped_crop() -> None:
    rng = np.random.default_rng(3)
    image = rng.integers(0, 255, (90, 120, 3), dtype=np.uint8)
    c, s = np.array([60.0, 45.0]), np.array([45.0, 60.0])
    a = warp_image(image, crop_affine(c, s, (64, 48)), (64, 48))
    b = warp_image(image, crop_affine(c, s, (64, 48), flip=True), (64, 48))
    assert np.abs(a[:, ::-1].astype(int) - b.astype(int)).max() <= 1


def test_identity_crop_reproduces_the_image() -> None:
    rng = np.random.default_rng(1)
    image = rng.integers(0, 255, (32, 24, 3), dtype=np.uint8)
    m = crop_affine(np.array([12.0, 16.0]), np.array([24.0, 32.0]), (32, 24))
    np.testing.assert_allclose(m, [[1, 0, 0], [0, 1, 0]], atol=1e-12)
    np.testing.assert_array_equal(warp_image(image, m, (32, 24)), image)
    np.testing.assert_allclose(to_opencv_affine(m), m, atol=1e-12)


def test_inverse_maps_predictions_back() -> None:
    m = crop_affine(np.array([320.0, 200.0]), np.array([90.0, 120.0]), (256, 192), rotation_deg=12.0, flip=True)
    pts = np.array([[300.0, 180.0], [333.3, 250.1], [290.0, 140.0]])
    np.testing.assert_allclose(crop_to_image(transform_points(pts, m), m), pts, atol=1e-9)
    np.testing.assert_allclose(invert_affine(invert_affine(m)), m, atol=1e-9)


def test_crop_person_uses_configured_size_and_border() -> None:
    image = np.full((50, 40, 3), 200, np.uint8)
    crop, m = crop_person(image, [30, 30, 20, 40], output_size=(64, 48))
    assert crop.shape == (64, 48, 3)
    assert crop[-1, -1].tolist() == [0, 0, 0]  # outside the image: constant black border
    assert crop[5, 5].tolist() == [200, 200, 200]
    np.testing.assert_allclose(transform_points(np.array([40.0, 50.0]), m), [24, 32])
