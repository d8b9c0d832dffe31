import numpy as np
import pytest

from pedrec.transforms.photometric import PhotometricConfig, apply_photometric


def _crop(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = np.zeros((64, 48, 3), np.uint8)
    img[:] = (90, 140, 200)
    img[16:48, 12:36] = rng.integers(0, 256, size=(32, 24, 3), dtype=np.uint8)
    return img


def test_off_by_default_returns_an_equal_copy():
    img = _crop()
    out = apply_photometric(img, np.random.default_rng(1), PhotometricConfig())
    assert out is not img
    np.testing.assert_array_equal(out, img)


def test_deterministic_under_its_seed_and_changes_the_image():
    cfg = PhotometricConfig(prob=1.0)
    img = _crop()
    a = apply_photometric(img, np.random.default_rng([3, 1, 7]), cfg)
    b = apply_photometric(img, np.random.default_rng([3, 1, 7]), cfg)
    c = apply_photometric(img, np.random.default_rng([3, 1, 8]), cfg)
    np.testing.assert_array_equal(a, b)
    assert a.shape == img.shape and a.dtype == np.uint8
    assert not np.array_equal(a, img)
    assert not np.array_equal(a, c)


def test_each_step_alone_is_off_at_zero_range():
    zero = PhotometricConfig(
        prob=1.0, brightness=0.0, contrast=0.0, saturation=0.0, hue_deg=0.0, gamma=0.0, gray_prob=0.0,
        blur_prob=0.0, lowres_prob=0.0, noise_prob=0.0, jpeg_prob=0.0, erase_prob=0.0,
    )
    img = _crop()
    np.testing.assert_array_equal(apply_photometric(img, np.random.default_rng(0), zero), img)
    gray = apply_photometric(img, np.random.default_rng(0), PhotometricConfig(**{**zero.__dict__, "gray_prob": 1.0}))
    assert np.all(gray[..., 0] == gray[..., 1]) and np.all(gray[..., 1] == gray[..., 2])
    erased = apply_photometric(img, np.random.default_rng(0), PhotometricConfig(**{**zero.__dict__, "erase_prob": 1.0}))
    changed = np.any(erased != img, axis=2).mean()
    assert 0.0 < changed <= 3 * 0.12 + 1e-6


def test_bad_values_name_the_field():
    with pytest.raises(ValueError, match="^prob: "):
        PhotometricConfig(prob=1.5).validate()
    with pytest.raises(ValueError, match="^jpeg_quality: "):
        PhotometricConfig(jpeg_quality=(90.0, 20.0)).validate()
    with pytest.raises(ValueError, match="uint8"):
        apply_photometric(np.zeros((4, 4, 3), np.float32), np.random.default_rng(0), PhotometricConfig(prob=1.0))
