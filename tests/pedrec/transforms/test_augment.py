"""Augmentation and batch encoding: flips follow the image geometry, seeded draws, label bookkeeping."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from pedrec.codecs import JOINTS_3D_OFFSET_MM, JOINTS_3D_RANGE_MM
from pedrec.dataset.coco import CocoKeypoints
from pedrec.dataset.sample import Sample
from pedrec.skeleton import FLIP_PERMUTATION, JOINT_INDEX, NUM_JOINTS
from pedrec.transforms.augment import (
    IMAGENET_MEAN,
    IMAGENET_STD,
    AugmentConfig,
    AugmentParams,
    augment_sample,
    crop_sample,
    denormalize_image,
    encode_sample,
    normalize_image,
    sample_params,
)
from pedrec.transforms.crops import crop_to_image

OUT = (256, 192)
# One distinct colour per joint (RGB), far apart from each other and from the background.
PALETTE = np.array(
    [
        cv2.cvtColor(np.uint8([[[int(180 * j / NUM_JOINTS), 255, 90 + 150 * (j % 2)]]]), cv2.COLOR_HSV2RGB)[0, 0]
        for j in range(NUM_JOINTS)
    ],
    dtype=np.int64,
)
BOX = np.array([109.2, 65.6, 153.6, 204.8])  # aspect 0.75; padded x1.25 -> exactly 192 x 256 px at (90, 40)


def _dot_sample(seed: int = 0, orientation: bool = True) -> tuple[Sample, np.ndarray]:
    """An image with one coloured dot per joint (asymmetric layout) and a Sample labelling the dots."""
    rng = np.random.default_rng(seed)
    pts: list[np.ndarray] = []
    while len(pts) < NUM_JOINTS:
        p = BOX[:2] + rng.uniform(0.1, 0.9, 2) * BOX[2:]
        if all(np.linalg.norm(p - q) > 14 for q in pts):
            pts.append(p)
    joints = np.array(pts)
    image = np.full((360, 400, 3), 30, np.uint8)
    for j, (u, v) in enumerate(joints):
        # cv2 draws at integer pixel centres: PedRec point (u, v) is OpenCV (u - .5, v - .5)
        cv2.circle(image, (int(round(u - 0.5)), int(round(v - 0.5))), 4, PALETTE[j].tolist(), -1)
    j3 = rng.uniform(-800, 800, (NUM_JOINTS, 3))
    j3[JOINT_INDEX["hip_center"]] = 0.0
    s = Sample(
        dataset="dots",
        image_loader=lambda: image,
        bbox=BOX.copy(),
        joints_2d=joints.astype(np.float32),
        joints_2d_valid=np.ones(NUM_JOINTS, bool),
        joints_3d=j3.astype(np.float32),
        joints_3d_valid=np.ones(NUM_JOINTS, bool),
        visibility=np.arange(NUM_JOINTS) % 3 != 0,
        visibility_supported=np.ones(NUM_JOINTS, bool),
        body_orientation=np.array([80.0, 30.0], np.float32),
        head_orientation=np.array([100.0, 300.0], np.float32),
        has_body_theta=orientation,
        has_body_phi=orientation,
        has_head_theta=orientation,
        has_head_phi=orientation,
        key="dots",
    )
    return s, image


def _colour_at(crop: np.ndarray, point: np.ndarray) -> int:
    """Index of the palette colour under a PedRec-coordinate point of the crop."""
    px = crop[int(np.floor(point[1])), int(np.floor(point[0]))].astype(np.int64)
    return int(np.argmin(np.abs(PALETTE - px).sum(axis=1)))


@pytest.mark.parametrize("flip", [False, True])
def test_labels_land_on_their_dots(flip: bool) -> None:
    sample, _ = _dot_sample()
    crop, lab = crop_sample(sample, AugmentParams(flip=flip), OUT)
    perm = FLIP_PERMUTATION if flip else np.arange(NUM_JOINTS)
    for j in range(NUM_JOINTS):
        # after a flip, joint j's label sits on the dot of its left/right twin in the source image
        assert _colour_at(crop, lab["joints_2d"][j]) == perm[j], f"joint {j}"


def test_flip_swaps_labels_and_mirrors_orientation() -> None:
    sample, _ = _dot_sample()
    _, plain = crop_sample(sample, AugmentParams(), OUT)
    _, flip = crop_sample(sample, AugmentParams(flip=True), OUT)
    perm = FLIP_PERMUTATION
    np.testing.assert_allclose(flip["joints_2d"][:, 0], OUT[1] - plain["joints_2d"][perm, 0], atol=1e-9)
    np.testing.assert_allclose(flip["joints_2d"][:, 1], plain["joints_2d"][perm, 1], atol=1e-9)
    np.testing.assert_allclose(flip["joints_3d"], plain["joints_3d"][perm] * [-1, 1, 1], atol=1e-9)
    np.testing.assert_array_equal(flip["visibility"], plain["visibility"][perm])
    lw, rw = JOINT_INDEX["left_wrist"], JOINT_INDEX["right_wrist"]
    assert flip["visibility"][lw] == sample.visibility[rw]
    # phi -> 180 - phi, theta unchanged
    np.testing.assert_allclose(flip["body_orientation"], [80.0, 150.0])
    np.testing.assert_allclose(flip["head_orientation"], [100.0, 240.0])
    enc = encode_sample(sample, AugmentParams(flip=True), OUT)
    np.testing.assert_allclose(enc["body_orientation"], [80 / 180, 150 / 360], atol=1e-6)
    np.testing.assert_allclose(enc["head_orientation"], [100 / 180, 240 / 360], atol=1e-6)


def test_augmented_labels_still_land_on_dots() -> None:
    sample, _ = _dot_sample(seed=5, orientation=False)
    for params in (AugmentParams(0.8, 25.0, False), AugmentParams(1.2, -28.0, True)):
        crop, lab = crop_sample(sample, params, OUT)
        perm = FLIP_PERMUTATION if params.flip else np.arange(NUM_JOINTS)
        for j in np.flatnonzero(lab["joints_2d_valid"]):
            assert _colour_at(crop, lab["joints_2d"][j]) == perm[j]


@pytest.mark.parametrize("flip", [False, True])
def test_rotation_turns_3d_like_the_image(flip: bool) -> None:
    """2D offsets from the crop centre and the 3D pose turn together (3D y up, image y down)."""
    c = BOX[:2] + BOX[2:] / 2
    j3 = np.zeros((NUM_JOINTS, 3))
    j3[:, :2] = np.random.default_rng(2).uniform(-400, 400, (NUM_JOINTS, 2))
    j3[JOINT_INDEX["hip_center"]] = 0.0
    k = 0.2  # px per mm
    s = Sample(
        dataset="t", image_loader=lambda: np.zeros((360, 400, 3), np.uint8), bbox=BOX.copy(),
        joints_2d=(c + k * j3[:, :2] * [1, -1]).astype(np.float32), joints_2d_valid=np.ones(NUM_JOINTS, bool),
        joints_3d=j3.astype(np.float32), joints_3d_valid=np.ones(NUM_JOINTS, bool),
    )  # fmt: skip
    _, lab = crop_sample(s, AugmentParams(scale=1.0, rotation_deg=27.0, flip=flip), OUT)
    offs = (lab["joints_2d"] - [OUT[1] / 2, OUT[0] / 2]) * [1, -1] / k
    v = lab["joints_2d_valid"]
    assert v.sum() > 15
    np.testing.assert_allclose(offs[v], lab["joints_3d"][v, :2], atol=1e-3)
    np.testing.assert_allclose(lab["joints_3d"][:, 2], 0.0, atol=1e-9)
    hip = JOINT_INDEX["hip_center"]
    r = np.radians(27.0)
    p = j3[JOINT_INDEX["head_upper"], :2]
    turned = np.array([p[0] * np.cos(r) - p[1] * np.sin(r), p[0] * np.sin(r) + p[1] * np.cos(r)])
    if flip:
        turned[0] = -turned[0]
    np.testing.assert_allclose(
        lab["joints_3d"][JOINT_INDEX["head_upper"], :2] - lab["joints_3d"][hip, :2], turned, atol=1e-3
    )


def test_rotation_refused_for_orientation_samples() -> None:
    sample, _ = _dot_sample()
    with pytest.raises(ValueError, match="without orientation labels"):
        crop_sample(sample, AugmentParams(rotation_deg=10.0), OUT)


def test_joints_leaving_the_crop_lose_2d_and_visibility() -> None:
    sample, _ = _dot_sample(orientation=False)
    far = JOINT_INDEX["left_ankle"]
    sample.joints_2d[far] = [5.0, 350.0]  # outside the padded box
    sample.visibility[far] = True
    enc = encode_sample(sample, AugmentParams(), OUT)
    assert not enc["joints_2d_valid"][far] and enc["visibility"][far] == 0.0
    assert enc["visibility_supported"][far] and enc["joints_3d_valid"][far]
    np.testing.assert_array_equal(enc["joints_2d"][far], [0.0, 0.0])
    assert enc["joints_2d_valid"].sum() == NUM_JOINTS - 1
    # zooming out (scale 1.25) does not bring it back, zooming in drops more joints
    assert encode_sample(sample, AugmentParams(scale=0.5), OUT)["joints_2d_valid"].sum() < NUM_JOINTS - 1


def test_batch_contract_shapes_dtypes_and_units() -> None:
    sample, image = _dot_sample()
    enc = encode_sample(sample, AugmentParams(), OUT)
    shapes = {
        "image": ((3, 256, 192), np.float32), "joints_2d": ((26, 2), np.float32), "joints_2d_valid": ((26,), bool),
        "joints_3d": ((26, 3), np.float32), "joints_3d_valid": ((26,), bool), "visibility": ((26,), np.float32),
        "visibility_supported": ((26,), bool), "body_orientation": ((2,), np.float32),
        "head_orientation": ((2,), np.float32), "has_body_theta": ((), bool), "has_body_phi": ((), bool),
        "has_head_theta": ((), bool), "has_head_phi": ((), bool), "crop_affine": ((2, 3), np.float32),
    }  # fmt: skip
    assert set(enc) == set(shapes)
    for key, (shape, dtype) in shapes.items():
        assert np.shape(enc[key]) == shape and np.asarray(enc[key]).dtype == dtype, key
    np.testing.assert_allclose(
        enc["joints_3d"], (sample.joints_3d + JOINTS_3D_OFFSET_MM) / JOINTS_3D_RANGE_MM, atol=1e-6
    )
    assert 0 <= enc["joints_2d"].min() and enc["joints_2d"].max() <= 1
    # normalised 2D times the crop size, mapped back through crop_affine, gives the image labels
    back = crop_to_image(enc["joints_2d"] * [OUT[1], OUT[0]], enc["crop_affine"])
    np.testing.assert_allclose(back, sample.joints_2d, atol=1e-3)
    np.testing.assert_array_equal(enc["visibility"], sample.visibility.astype(np.float32))
    # the box fills the crop exactly at scale 1: the image is the box region, ImageNet-normalised
    x, y = 90, 40
    np.testing.assert_array_equal(denormalize_image(enc["image"]), image[y : y + 256, x : x + 192])


def test_normalize_image_values() -> None:
    img = np.array([[[255, 0, 128]]], np.uint8)
    x = normalize_image(img)
    assert x.shape == (3, 1, 1) and x.dtype == np.float32
    np.testing.assert_allclose(x[:, 0, 0], (np.array([1.0, 0.0, 128 / 255]) - IMAGENET_MEAN) / IMAGENET_STD, rtol=1e-6)
    with pytest.raises(ValueError, match="HxWx3"):
        normalize_image(np.zeros((4, 4), np.uint8))


def test_sample_params_distribution_and_determinism() -> None:
    cfg = AugmentConfig()
    a = [sample_params(np.random.default_rng(7), False, cfg) for _ in range(2)]
    assert a[0] == a[1]
    rng = np.random.default_rng(0)
    no_ori = [sample_params(rng, False, cfg) for _ in range(4000)]
    with_ori = [sample_params(rng, True, cfg) for _ in range(4000)]
    scales = np.array([p.scale for p in no_ori])
    rots = np.array([p.rotation_deg for p in no_ori])
    assert 0.75 <= scales.min() < 0.76 and 1.24 < scales.max() <= 1.25
    assert 0.47 < np.mean(rots != 0) < 0.53 and np.abs(rots).max() <= 30 and np.abs(rots).max() > 29
    assert all(p.rotation_deg == 0 for p in with_ori)
    assert 0.47 < np.mean([p.flip for p in no_ori + with_ori]) < 0.53
    off = AugmentConfig(scale=0.0, rotation_prob=0.0, flip_prob=0.0)
    assert sample_params(rng, False, off) == AugmentParams()


def test_augment_sample_is_seeded() -> None:
    sample, _ = _dot_sample(orientation=False)
    a = augment_sample(sample, np.random.default_rng(11), output_size=(64, 48))
    b = augment_sample(sample, np.random.default_rng(11), output_size=(64, 48))
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    assert a["image"].shape == (3, 64, 48)


def test_real_coco_sample_round_trip(shared_data: Path) -> None:
    d = shared_data / "coco_sample"
    ds = CocoKeypoints(d / "test_coco.json", d)
    rng = np.random.default_rng(4)
    flips = 0
    for s in ds:
        params = sample_params(rng, s.has_orientation)
        enc = encode_sample(s, params)
        flips += params.flip
        perm = FLIP_PERMUTATION if params.flip else np.arange(NUM_JOINTS)
        v = enc["joints_2d_valid"]
        assert v.sum() > 5
        assert np.all(s.joints_2d_valid[perm][v])
        back = crop_to_image(enc["joints_2d"] * [192, 256], enc["crop_affine"])
        np.testing.assert_allclose(back[v], s.joints_2d[perm][v], atol=1e-2)
        np.testing.assert_array_equal(enc["visibility"][v] > 0, s.visibility[perm][v])
        assert not enc["joints_3d_valid"].any() and not enc["has_body_phi"]
    assert 0 < flips < len(ds)


def _forward_from_hips(joints_3d: np.ndarray) -> np.ndarray:
    """Body forward direction implied by the 3D hips: up x (left_hip - right_hip) (PedRec camera frame)."""
    lr = joints_3d[JOINT_INDEX["left_hip"]] - joints_3d[JOINT_INDEX["right_hip"]]
    return np.cross([0.0, 1.0, 0.0], lr)


def test_flip_on_simulated_samples(tmp_path: Path) -> None:
    """Sim-format samples (pedrec.dataset.testing: side-coloured joint dots, consistent 3D and orientation):
    after a flip each limb label sits on the dot of its twin, and phi -> 180 - phi agrees with the flipped 3D."""
    from pedrec.dataset.reader import DatasetReader
    from pedrec.dataset.testing import make_dataset
    from pedrec.geometry import direction_to_angles
    from pedrec.skeleton import JOINT_COLORS

    root = make_dataset(tmp_path / "sim", frames=4, persons_per_frame=1, shards=1, width=320, height=240,
                        distances_mm=(2500.0, 3000.0))  # fmt: skip
    reader = DatasetReader(root)
    colours = np.array(JOINT_COLORS)
    limbs = [JOINT_INDEX[f"{side}_{n}"] for side in ("left", "right") for n in ("shoulder", "elbow", "wrist", "knee")]
    for i in range(len(reader)):
        sample = reader[i]
        assert sample.has_body_phi
        for flip in (False, True):
            crop, lab = crop_sample(sample, AugmentParams(flip=flip), OUT)
            perm = FLIP_PERMUTATION if flip else np.arange(NUM_JOINTS)
            for j in limbs:
                assert lab["joints_2d_valid"][j]
                u, v = lab["joints_2d"][j]
                assert np.abs(crop[int(v), int(u)].astype(int) - colours[perm[j]]).sum() <= 30, (i, flip, j)
            phi_3d = direction_to_angles(_forward_from_hips(lab["joints_3d"]))[1]
            assert float(np.abs((phi_3d - lab["body_orientation"][1] + 180) % 360 - 180)) < 1e-3
        _, flipped = crop_sample(sample, AugmentParams(flip=True), OUT)
        assert flipped["body_orientation"][1] == pytest.approx((180.0 - sample.body_orientation[1]) % 360.0, abs=1e-6)
