"""CMU ASF/AMC reader: units, axes, dofs, limits; agreement with the same trial's BVH; malformed input."""

from __future__ import annotations

import numpy as np
import pytest

from simgen.mocap.amc import parse_amc, parse_asf, read_amc, read_asf
from simgen.mocap.bvh import read_bvh
from simgen.mocap.clip import UNIT_SCALES
from simgen.mocap.errors import MocapParseError

# MB-friendly BVH joint -> ASF bone (the joint sits at the bone's start)
BVH_TO_ASF = {
    "Hips": "root", "LHipJoint": "lhipjoint", "LeftUpLeg": "lfemur", "LeftLeg": "ltibia", "LeftFoot": "lfoot",
    "LeftToeBase": "ltoes", "RHipJoint": "rhipjoint", "RightUpLeg": "rfemur", "RightLeg": "rtibia",
    "RightFoot": "rfoot", "RightToeBase": "rtoes", "LowerBack": "lowerback", "Spine": "upperback",
    "Spine1": "thorax", "Neck": "lowerneck", "Neck1": "upperneck", "Head": "head", "LeftShoulder": "lclavicle",
    "LeftArm": "lhumerus", "LeftForeArm": "lradius", "LeftHand": "lwrist", "LeftFingerBase": "lhand",
    "LFingers": "lfingers", "LThumb": "lthumb", "RightShoulder": "rclavicle", "RightArm": "rhumerus",
    "RightForeArm": "rradius", "RightHand": "rwrist", "RightFingerBase": "rhand", "RFingers": "rfingers",
    "RThumb": "rthumb",
}  # fmt: skip
LOWER = ["Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RightUpLeg", "RightLeg", "RightFoot",
         "RightToeBase", "LowerBack", "Spine", "Spine1"]  # fmt: skip
UPPER = ["Neck", "Neck1", "Head", "LeftArm", "LeftForeArm", "LeftHand", "RightArm", "RightForeArm", "RightHand"]


@pytest.fixture(scope="module")
def cmu(shared_data):
    return shared_data / "cmu_mocap"


@pytest.fixture(scope="module")
def asf01(cmu):
    return read_asf(cmu / "asf_amc/01.asf")


@pytest.fixture(scope="module")
def amc01(cmu, asf01):
    return read_amc(cmu / "asf_amc/01_01.amc", asf01)


def test_asf_units_root_bones_and_limits(asf01):
    sk = asf01
    assert (sk.mass_unit, sk.length_unit, sk.angle_unit) == (1.0, 0.45, "deg")
    assert sk.metres_per_unit == pytest.approx(UNIT_SCALES["cmu"]) == pytest.approx(0.056444, rel=1e-4)
    assert sk.root_order == ["tx", "ty", "tz", "rx", "ry", "rz"] and sk.root_axis_order == "XYZ"
    assert len(sk.bones) == 30 and sk.children["root"] == ["lhipjoint", "rhipjoint", "lowerback"]
    fem = sk.bones["lfemur"]
    assert fem.dofs == ["rx", "ry", "rz"] and fem.axis_order == "XYZ"
    np.testing.assert_allclose(np.rad2deg(fem.axis), [0, 0, 20])
    np.testing.assert_allclose(np.rad2deg(fem.limits), [(-160, 20), (-70, 70), (-60, 70)])
    assert fem.length == pytest.approx(7.1578)
    assert sk.bones["ltibia"].dofs == ["rx"] and sk.bones["lclavicle"].dofs == ["ry", "rz"]
    assert sk.bones["lhipjoint"].dofs == []
    assert sk.order[:6] == ["root", "lhipjoint", "lfemur", "ltibia", "lfoot", "ltoes"]


def test_amc_clip(amc01):
    clip = amc01
    assert clip.num_frames == 2751 and clip.num_joints == 31 and clip.fps == 120.0
    assert clip.source_unit == "cmu" and clip.up_axis == "y"
    np.testing.assert_allclose(clip.root_translation[0], np.array([9.37216, 17.8693, -17.3198]) * UNIT_SCALES["cmu"])
    assert clip.meta["limits_deg"]["ltibia"]["rx"] == pytest.approx((-10.0, 170.0))
    assert 1.4 < clip.rest_height() < 2.0
    fk = clip.to_z_up().forward_kinematics()
    assert np.all(np.isfinite(fk.positions))


def test_amc_matches_the_same_trials_bvh(cmu, amc01):
    """01_01.bvh frame k+1 is AMC frame k. The cgspeed BVH collapses two ASF segments to zero length (thorax and
    wrist bones): below them the two files agree exactly; above the thorax the BVH is shifted by exactly the
    rotated thorax vector (116.5 mm); with those two segments restored every joint agrees to micrometres."""
    bvh = read_bvh(cmu / "mb_friendly/01_01.bvh")[1:]
    assert bvh.source_unit == "cmu" and bvh.num_frames == amc01.num_frames
    pa = amc01.forward_kinematics().positions
    pb = bvh.forward_kinematics().positions

    def dist(names, pb_):
        ia = [amc01.index(BVH_TO_ASF[n]) for n in names]
        ib = [bvh.index(n) for n in names]
        return np.linalg.norm(pa[:, ia] - pb_[:, ib], axis=-1)

    lower = dist(LOWER, pb)
    upper = dist(UPPER, pb)
    thorax = amc01.offsets[amc01.index("lowerneck")]
    print(f"\nAMC vs BVH 01_01: lower body + spine mean {lower.mean() * 1e3:.4f} mm, "
          f"upper body mean {upper.mean() * 1e3:.2f} mm (thorax segment {np.linalg.norm(thorax) * 1e3:.2f} mm)")
    assert lower.mean() < 1e-4 and lower.max() < 1e-3
    np.testing.assert_allclose(upper, np.linalg.norm(thorax), atol=1e-5)
    assert np.allclose(bvh.offsets[bvh.index("Neck")], 0) and np.allclose(bvh.offsets[bvh.index("LeftFingerBase")], 0)
    fixed = bvh.scaled(1.0)
    for n in ("Neck", "LeftShoulder", "RightShoulder", "LeftFingerBase", "LThumb", "RightFingerBase", "RThumb"):
        fixed.offsets[bvh.index(n)] = amc01.offsets[amc01.index(BVH_TO_ASF[n])]
    all_d = dist(list(BVH_TO_ASF), fixed.forward_kinematics().positions)
    print(f"all 31 joints after restoring the segments: mean {all_d.mean() * 1e3:.4f} mm, max {all_d.max() * 1e3:.4f}")
    assert all_d.mean() < 1e-4 and all_d.max() < 1e-3
    np.testing.assert_allclose(amc01.offsets[[amc01.index(BVH_TO_ASF[n]) for n in LOWER]],
                               bvh.offsets[[bvh.index(n) for n in LOWER]], atol=1e-6)  # fmt: skip


def test_second_subject(cmu):
    clip = read_amc(cmu / "asf_amc/11_01.amc", cmu / "asf_amc/11.asf")
    assert clip.num_frames == 597 and clip.num_joints == 31
    assert 1.3 < clip.rest_height() < 2.0


# ---------------------------------------------------------------- malformed input
@pytest.fixture(scope="module")
def asf_text(cmu):
    return (cmu / "asf_amc/01.asf").read_text()


@pytest.fixture(scope="module")
def amc_small(cmu):
    """Header and the first three frames of 01_01.amc."""
    lines = (cmu / "asf_amc/01_01.amc").read_text().splitlines()
    end = lines.index("4")
    return "\n".join(lines[:end]) + "\n"


def _line_of(text: str, needle: str) -> int:
    return text[: text.index(needle)].count("\n") + 1


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("    lfoot ltoes", "    lfoot ltoes\n    ltoes lfemur", "two parents"),
        ("    lhipjoint lfemur\n", "    ltoes lfemur\n", "not connected to root"),
        ("    rfoot rtoes", "    rfootx rtoes", "undefined parent 'rfootx'"),
        ("    rfoot rtoes", "    rfoot rtoesx", "undefined bone 'rtoesx'"),
        ("     length 7.1578", "     lenght 7.1578", "unknown keyword 'lenght'"),
        ("     length 7.1578", "     length 7.1x578", "bad number"),
        (":hierarchy", ":hierarchi", "unknown section"),
        ("  angle deg", "  angle grad", "angle unit"),
        ("    dof rx\n    limits (-10.0 170.0)", "    dof rx\n    limits (-10.0 170.0) (0 1)", "2 limits for 1 dofs"),
        ("   order TX TY TZ RX RY RZ", "   order TX TY TZ RX RY RW", "bad root order"),
        ("     axis 0 0 20  XYZ", "     axis 0 0 20  XYW", "bad axis order"),
    ],
)
def test_malformed_asf(asf_text, old, new, message):
    assert old in asf_text
    bad = asf_text.replace(old, new, 1)
    with pytest.raises(MocapParseError) as err:
        parse_asf(bad, "bad.asf")
    assert message in err.value.message
    assert str(err.value).startswith("bad.asf:")
    assert 1 <= err.value.line <= bad.count("\n") + 1


def test_asf_error_lines(asf_text):
    bad = asf_text.replace("     length 7.1578", "     lenght 7.1578", 1)
    with pytest.raises(MocapParseError) as err:
        parse_asf(bad, "bad.asf")
    assert err.value.line == _line_of(bad, "lenght")
    with pytest.raises(MocapParseError, match=r"^e\.asf:1: empty file$"):
        parse_asf("# only a comment\n", "e.asf")


def test_amc_small_parses(asf01, amc_small):
    clip = parse_amc(amc_small, asf01, "small.amc")
    assert clip.num_frames == 3


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("\n3\n", "\n4\n", "frames must be consecutive"),
        ("rtibia 26.4457", "rtibia 26.4457 1.0", "rtibia has 2 values, expected 1"),
        ("rtibia 26.4457", "rtibiax 26.4457", "unknown bone 'rtibiax'"),
        ("rtibia 26.4457", "rtibia 26.4x457", "bad number"),
        ("rtibia 26.4457", "rtibia inf", "non-finite"),
        ("ltoes -4.61789\n", "", "lacks 'ltoes'"),
        (":DEGREES", ":GRADIANS", "unknown keyword ':GRADIANS'"),
        ("lowerback 2.30193 -0.395121 1.17299", "lowerback 2.30193 -0.395121 1.17299\nlowerback 0 0 0", "twice"),
    ],
)
def test_malformed_amc(asf01, amc_small, old, new, message):
    assert old in amc_small
    bad = amc_small.replace(old, new, 1)
    with pytest.raises(MocapParseError) as err:
        parse_amc(bad, asf01, "bad.amc")
    assert message in err.value.message
    assert 1 <= err.value.line <= bad.count("\n") + 1


def test_amc_truncated_and_empty(asf01, amc_small):
    cut = amc_small[: amc_small.index("rfemur", amc_small.index("\n3\n"))]
    with pytest.raises(MocapParseError, match="truncated"):
        parse_amc(cut, asf01, "cut.amc")
    with pytest.raises(MocapParseError, match=r"^e\.amc:1: empty file$"):
        parse_amc("", asf01, "e.amc")
    with pytest.raises(MocapParseError, match="no frames"):
        parse_amc(":FULLY-SPECIFIED\n:DEGREES\n", asf01, "h.amc")
