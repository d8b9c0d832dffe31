"""pedrec.nn.softargmax and pedrec.nn.targets."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pedrec import codecs
from pedrec.nn.softargmax import circular_expectation, circular_resultant, linear_expectation, soft_argmax_2d
from pedrec.nn.targets import phi_soft_labels, theta_soft_labels


def test_soft_argmax_2d_peak_reads_out_pixel_centre():
    logits = torch.full((1, 2, 16, 8), -50.0)
    logits[0, 0, 3, 5] = 50.0  # row 3, column 5
    logits[0, 1, 15, 0] = 50.0
    coords, probs = soft_argmax_2d(logits)
    assert coords.shape == (1, 2, 2) and probs.shape == (1, 2, 16, 8)
    torch.testing.assert_close(coords[0, 0], torch.tensor([5.5 / 8, 3.5 / 16]))
    torch.testing.assert_close(coords[0, 1], torch.tensor([0.5 / 8, 15.5 / 16]))
    torch.testing.assert_close(probs.sum(dim=(2, 3)), torch.ones(1, 2))


def test_soft_argmax_2d_uniform_is_centre_and_two_peaks_average():
    coords, _ = soft_argmax_2d(torch.zeros(2, 1, 6, 4))
    torch.testing.assert_close(coords, torch.full((2, 1, 2), 0.5))
    logits = torch.full((1, 1, 4, 4), -50.0)
    logits[0, 0, 0, 0] = logits[0, 0, 0, 2] = 50.0
    coords, _ = soft_argmax_2d(logits)
    torch.testing.assert_close(coords[0, 0], torch.tensor([1.5 / 4, 0.5 / 4]))


def test_circular_readout_correct_at_seam_where_linear_fails():
    logits = torch.full((1, 360), -30.0)
    logits[0, 359] = logits[0, 0] = 30.0  # mass split over 359.5 and 0.5 deg
    circ = float(circular_expectation(logits)) * 360.0
    lin = float(linear_expectation(logits)) * 360.0
    assert min(circ, 360.0 - circ) < 0.01
    assert lin == pytest.approx(180.0, abs=0.01)  # the reference read-out averages to the far side
    logits = torch.full((1, 360), -30.0)
    logits[0, 10] = 30.0
    assert float(circular_expectation(logits)) * 360 == pytest.approx(10.5, abs=1e-3)
    assert float(linear_expectation(logits)) * 360 == pytest.approx(10.5, abs=1e-3)


def test_circular_readout_uniform_is_finite_with_finite_gradient():
    logits = torch.zeros(3, 360, requires_grad=True)
    out = circular_expectation(logits)
    out.sum().backward()
    assert torch.isfinite(out).all() and torch.isfinite(logits.grad).all()
    assert ((out >= 0) & (out < 1)).all()


def test_torch_soft_labels_match_numpy_codecs():
    phi = np.array([0.2, 180.0, 359.9])
    theta = np.array([1.0, 90.0, 179.0])
    t_phi = phi_soft_labels(torch.tensor(phi / 360.0), sigma_deg=7.0).numpy()
    t_theta = theta_soft_labels(torch.tensor(theta / 180.0), sigma_deg=7.0).numpy()
    np.testing.assert_allclose(t_phi, codecs.phi_soft_labels(phi, 7.0), atol=1e-6)
    np.testing.assert_allclose(t_theta, codecs.theta_soft_labels(theta, 7.0), atol=1e-6)


def test_circular_resultant_is_one_for_a_peak_and_zero_for_flat_or_opposite_mass():
    logits = torch.full((3, 360), -30.0)
    logits[0, 42] = 30.0
    logits[2, 0] = logits[2, 180] = 30.0  # front and back equally likely
    logits[1] = 0.0
    r = circular_resultant(logits)
    torch.testing.assert_close(r, torch.tensor([1.0, 0.0, 0.0]), atol=1e-5, rtol=0)
