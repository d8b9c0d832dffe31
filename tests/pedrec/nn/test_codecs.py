"""pedrec.codecs: target encodings and soft bin labels (numpy)."""

from __future__ import annotations

import numpy as np
import pytest

from pedrec import codecs


def test_joints_3d_encoding_maps_cube_to_unit_interval():
    mm = np.array([[-1500.0, 0.0, 1500.0], [300.0, -600.0, 750.0]])
    enc = codecs.encode_joints_3d(mm)
    np.testing.assert_allclose(enc, [[0.0, 0.5, 1.0], [0.6, 0.3, 0.75]], atol=1e-7)
    np.testing.assert_allclose(codecs.decode_joints_3d(enc), mm, atol=1e-3)


def test_joints_2d_encoding_divides_by_width_and_height():
    px = np.array([[96.0, 64.0], [0.0, 128.0]])
    enc = codecs.encode_joints_2d(px, (192, 128))
    np.testing.assert_allclose(enc, [[0.5, 0.5], [0.0, 1.0]])
    np.testing.assert_allclose(codecs.decode_joints_2d(enc, (192, 128)), px)
    with pytest.raises(ValueError, match="crop_size"):
        codecs.encode_joints_2d(px, (0, 128))


def test_orientation_encoding_wraps_phi():
    enc = codecs.encode_orientation(np.array([[90.0, 370.0], [180.0, -90.0], [0.0, 360.0]]))
    np.testing.assert_allclose(enc, [[0.5, 10 / 360], [1.0, 0.75], [0.0, 0.0]], atol=1e-6)
    np.testing.assert_allclose(codecs.decode_orientation(enc), [[90.0, 10.0], [180.0, 270.0], [0.0, 0.0]], atol=1e-4)
    with pytest.raises(ValueError, match="theta, phi"):
        codecs.encode_orientation(np.zeros(3))


def test_phi_soft_labels_wrap_around_the_seam():
    q = codecs.phi_soft_labels(np.array([359.5, 90.5]), sigma_deg=5.0)
    assert q.shape == (2, codecs.PHI_BINS)
    np.testing.assert_allclose(q.sum(axis=-1), 1.0, atol=1e-6)
    assert q[0].argmax() == 359 and q[1].argmax() == 90
    # 0.5 deg and 358.5 deg are both 1 deg from 359.5 deg: equal weight across the seam.
    assert q[0, 0] == pytest.approx(q[0, 358], rel=1e-6)
    assert q[0, 0] > 0.5 * q[0, 359]
    expected = np.exp(-0.5 * (1.0 / 5.0) ** 2)
    assert q[0, 0] / q[0, 359] == pytest.approx(expected, rel=1e-5)


def test_theta_soft_labels_are_gaussian_and_not_wrapped():
    q = codecs.theta_soft_labels(np.array([0.5, 90.0]), sigma_deg=4.0)
    np.testing.assert_allclose(q.sum(axis=-1), 1.0, atol=1e-6)
    assert q[0].argmax() == 0
    assert q[0, 179] < 1e-30  # 179 deg away, no wrap
    assert q[1, 89] == pytest.approx(q[1, 90], rel=1e-6)
    with pytest.raises(ValueError, match="sigma"):
        codecs.theta_soft_labels(np.array([1.0]), sigma_deg=0.0)


def test_circular_expectation_is_right_at_the_seam_and_linear_is_not():
    p = np.zeros(360)
    p[[359, 0]] = 0.5  # half the mass at 359.5 deg, half at 0.5 deg: the mean direction is 0 deg
    circ = codecs.circular_expectation_deg(p)
    assert min(circ, 360 - circ) < 1e-6
    assert codecs.linear_expectation_deg(p, 360.0) == pytest.approx(180.0)
    q = codecs.phi_soft_labels(np.array([123.0]), sigma_deg=10.0)
    assert codecs.circular_expectation_deg(q)[0] == pytest.approx(123.0, abs=1e-3)
