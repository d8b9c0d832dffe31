import dataclasses

import numpy as np
import pytest

from simgen.humanoid.bodies.lofted.params import PARAM_RANGES, BodyParams, dimensions, params_to_dict, sample_body
from simgen.humanoid.joints import DEFAULT_JOINT_LIMITS


def test_default_body_is_an_average_adult():
    b = BodyParams()
    assert b.height == 1.75
    assert b.mass == pytest.approx(22.0 * 1.75**2)
    assert b.girth == pytest.approx(1.0)
    assert 0.04 < b.neck_ratio < 0.06


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("height", 0.9),
        ("height", 2.2),
        ("bmi", 5.0),
        ("leg_ratio", 0.7),
        ("head_ratio", 0.05),
        ("height", float("nan")),
    ],
)
def test_out_of_range_values_raise_naming_the_field(field, value):
    with pytest.raises(ValueError, match=f"BodyParams.{field}"):
        dataclasses.replace(BodyParams(), **{field: value})


def test_inconsistent_vertical_chain_raises():
    with pytest.raises(ValueError, match="neck ratio"):
        BodyParams(leg_ratio=0.58, torso_ratio=0.36, head_ratio=0.15)


@pytest.mark.parametrize(
    ("limits", "message"),
    [
        ({**DEFAULT_JOINT_LIMITS, "tail_wag": (-1.0, 1.0)}, "unknown hinge"),
        ({k: v for k, v in DEFAULT_JOINT_LIMITS.items() if k != "knee_flex"}, "missing hinge"),
        ({**DEFAULT_JOINT_LIMITS, "knee_flex": (150.0, -5.0)}, "knee_flex"),
        ({**DEFAULT_JOINT_LIMITS, "knee_flex": (10.0, 150.0)}, "rest angle 0"),
        ({**DEFAULT_JOINT_LIMITS, "hip_rot": (-200.0, 45.0)}, "hip_rot"),
    ],
)
def test_bad_joint_limits_raise(limits, message):
    with pytest.raises(ValueError, match=message):
        BodyParams(joint_limits=limits)


def test_dimensions_chain_adds_up_to_the_height():
    for seed in range(20):
        b = sample_body(seed)
        d = dimensions(b)
        assert d.ankle_z + d.shin + d.thigh == pytest.approx(d.hip_z)
        assert d.hip_z + d.torso + d.neck + d.head == pytest.approx(b.height)
        assert d.upper_arm + d.forearm + d.hand == pytest.approx(b.arm_ratio * b.height)


def test_sample_body_is_deterministic_and_varied():
    assert sample_body(7) == sample_body(7)
    assert sample_body(7) != sample_body(8)
    bodies = [sample_body(s) for s in range(400)]
    heights = np.array([b.height for b in bodies])
    bmis = np.array([b.bmi for b in bodies])
    heads = np.array([b.head_ratio for b in bodies])
    assert heights.min() < 1.2 and heights.max() > 1.85  # children and tall adults
    assert np.mean(heights < 1.4) > 0.05
    assert bmis.min() < 17 and bmis.max() > 32  # slim to heavy
    # children have proportionally larger heads
    assert heads[heights < 1.2].mean() > heads[heights > 1.6].mean() + 0.03
    for b in bodies:  # every sample passes validation and stays in range
        for name, (lo, hi) in PARAM_RANGES.items():
            assert lo <= getattr(b, name) <= hi


def test_params_to_dict_is_plain_data():
    d = params_to_dict(BodyParams())
    assert d["height"] == 1.75
    assert d["joint_limits"]["knee_flex"] == [-5.0, 150.0]
