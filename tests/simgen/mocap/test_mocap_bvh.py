"""BVH reader and writer: real CMU rigs, odd channel layouts, round trips, malformed input."""

from __future__ import annotations

import time

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from simgen.mocap.bvh import bvh_text, parse_bvh, read_bvh, write_bvh
from simgen.mocap.errors import MocapParseError

# name, joints, frames, fps, detected unit
RIGS = [
    ("mb_friendly/01_01.bvh", 31, 2752, 120.0, "cmu"),
    ("mb_friendly/02_01.bvh", 31, 343, 120.0, "cmu"),
    ("mb_friendly/05_06.bvh", 31, 885, 120.0, "cmu"),
    ("daz_friendly/16_36.bvh", 43, 190, 120.0, "cm"),
    ("snu_30fps_19joint/16_11_walk_veer_left.bvh", 19, 133, 30.0, "cm"),
    ("snu_30fps_19joint/16_17_walk_90deg_left_turn.bvh", 19, 129, 30.0, "cm"),
    ("snu_30fps_19joint/16_36_run_jog.bvh", 19, 47, 30.0, "cm"),
]


@pytest.fixture(scope="module")
def cmu(shared_data):
    return shared_data / "cmu_mocap"


def _all_points_z(clip):
    z = clip.to_z_up()
    fk = z.forward_kinematics()
    ends = z.end_site_positions(fk)
    return np.concatenate([fk.positions] + [e[:, None] for e in ends.values()], axis=1)


@pytest.mark.parametrize(("name", "joints", "frames", "fps", "unit"), RIGS)
def test_real_rigs(cmu, name, joints, frames, fps, unit):
    clip = read_bvh(cmu / name)
    assert clip.num_joints == joints
    assert clip.num_frames == frames
    assert clip.fps == pytest.approx(fps, rel=1e-3)
    assert clip.source_unit == unit
    assert clip.up_axis == "y"
    assert np.allclose(np.linalg.norm(clip.rotations, axis=-1), 1.0)
    # standing extent of the skeleton (soles/toes to the highest end site). The TMoCo copies' Head End Site has
    # zero length, so their top is the head joint, ~0.1 m below the crown: accept 1.3 m there.
    rest = clip.rest_height()
    assert (1.3 if "mb_friendly/0" in name and "01_01" not in name else 1.4) < rest < 2.0
    pts = _all_points_z(clip)
    height = pts[..., 2].max(1) - pts[..., 2].min(1)
    assert 1.2 < np.median(height) < 2.0
    # the subject stays near the floor in metres after unit conversion
    assert -0.3 < pts[..., 2].min() < 0.3


def test_unit_conversion_matches_the_cmu_faq(cmu):
    """MB-friendly offsets are CMU ASF units: thigh 7.1578 units -> 0.404 m (x 0.0254 / 0.45)."""
    clip = read_bvh(cmu / "mb_friendly/01_01.bvh")
    thigh = np.linalg.norm(clip.offsets[clip.index("LeftLeg")])
    assert thigh == pytest.approx(7.1578 * 0.0254 / 0.45, rel=1e-4)
    raw = read_bvh(cmu / "mb_friendly/01_01.bvh", unit="m")
    assert np.linalg.norm(raw.offsets[raw.index("LeftLeg")]) == pytest.approx(7.1578, rel=1e-4)
    snu = read_bvh(cmu / "snu_30fps_19joint/16_36_run_jog.bvh")
    assert np.linalg.norm(snu.offsets[snu.index("ltibia")]) == pytest.approx(0.420304, rel=1e-6)


def test_first_frame_values_of_a_real_file(cmu):
    """Root position and Euler composition checked against the raw numbers of 01_01 frame 1."""
    clip = read_bvh(cmu / "mb_friendly/01_01.bvh", unit="m")
    text = (cmu / "mb_friendly/01_01.bvh").read_text().splitlines()
    i = next(k for k, ln in enumerate(text) if ln.startswith("Frame Time"))
    vals = np.array(text[i + 2].split(), dtype=float)
    np.testing.assert_allclose(clip.root_translation[1], vals[:3])
    expect = Rotation.from_euler("ZYX", vals[3:6], degrees=True).as_matrix()
    from simgen.mocap import quaternion as quat

    np.testing.assert_allclose(quat.to_matrix(clip.rotations[1, 0]), expect, atol=1e-12)


ODD = """HIERARCHY
ROOT pelvis
{
  OFFSET 1 2 3
  CHANNELS 6 Zrotation Xposition Yrotation Yposition Zposition Xrotation
  JOINT spine
  {
    OFFSET 0 10 0
    CHANNELS 4 Xposition Zrotation Yposition Xrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
  JOINT leg
  {
    OFFSET 5 -10 0
    CHANNELS 1 Yrotation
    End Site { OFFSET 0 -5 0 }
  }
  JOINT arm {
    OFFSET -4 8 0
    CHANNELS 0
    JOINT hand
    {
      OFFSET -6 0 0
      CHANNELS 3 Xrotation Xrotation Yrotation
      End Site
      {
        OFFSET -2 0 0
      }
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 0 0 0 0 0   0 0 0 0   0   0 0 0
30 1 -20 2 3 10   4 45 -1 15   60   20 25 -40
"""


def _rot(seq: str, deg) -> np.ndarray:
    return Rotation.from_euler(seq, deg, degrees=True).as_matrix()


def test_odd_channel_layouts_match_hand_fk():
    clip = parse_bvh(ODD, "odd.bvh", unit="m")
    assert clip.joint_names == ["pelvis", "spine", "leg", "arm", "hand"]
    assert list(clip.parents) == [-1, 0, 0, 0, 3]
    assert clip.fps == 2.0 and clip.joint_translations is not None
    fk = clip.forward_kinematics()
    ends = clip.end_site_positions(fk)
    # rest frame: plain offsets
    np.testing.assert_allclose(fk.positions[0, 1], [1, 12, 3])
    np.testing.assert_allclose(ends[1][0], [1, 17, 3])
    # frame 1 by hand; rotations compose in channel order (intrinsic)
    r_root = _rot("ZYX", [30, -20, 10])
    p_root = np.array([1, 2, 3]) + [1, 2, 3]
    r_spine = _rot("ZX", [45, 15])
    p_spine = p_root + r_root @ (np.array([0, 10, 0]) + [4, -1, 0])
    r_leg = _rot("Y", 60)
    p_leg = p_root + r_root @ [5, -10, 0]
    r_hand = _rot("X", 20) @ _rot("X", 25) @ _rot("Y", -40)
    p_hand = p_root + r_root @ ([-4, 8, 0] + np.array([-6, 0, 0]))
    np.testing.assert_allclose(fk.positions[1, 0], p_root, atol=1e-12)
    np.testing.assert_allclose(fk.positions[1, 1], p_spine, atol=1e-12)
    np.testing.assert_allclose(ends[1][1], p_spine + r_root @ r_spine @ [0, 5, 0], atol=1e-12)
    np.testing.assert_allclose(ends[2][1], p_leg + r_root @ r_leg @ [0, -5, 0], atol=1e-12)
    np.testing.assert_allclose(fk.positions[1, 4], p_hand, atol=1e-12)
    np.testing.assert_allclose(ends[4][1], p_hand + r_root @ r_hand @ [-2, 0, 0], atol=1e-12)


def _roundtrip_error(clip, tmp_path, **kw) -> float:
    path = write_bvh(clip, tmp_path / "out.bvh", **kw)
    back = read_bvh(path, unit=kw.get("unit", "cm"))  # the writer always writes Y-up
    if clip.up_axis == "z":
        back = back.to_z_up()
    assert back.joint_names == clip.joint_names
    assert back.num_frames == clip.num_frames and back.fps == pytest.approx(clip.fps, rel=1e-9)
    a, b = clip.forward_kinematics(), back.forward_kinematics()
    err = np.abs(a.positions - b.positions).max()
    ea, eb = clip.end_site_positions(a), back.end_site_positions(b)
    return max([err] + [np.abs(ea[k] - eb[k]).max() for k in ea])


@pytest.mark.parametrize("name", [r[0] for r in RIGS])
def test_write_then_read_gives_the_same_fk(cmu, tmp_path, name):
    clip = read_bvh(cmu / name)[:300]
    assert _roundtrip_error(clip, tmp_path) < 1e-6
    assert _roundtrip_error(clip.to_z_up(), tmp_path, unit="m", order="XYZ") < 1e-6


def test_round_trip_keeps_position_channels_on_joints(tmp_path):
    clip = parse_bvh(ODD, "odd.bvh", unit="cm")
    assert _roundtrip_error(clip, tmp_path, unit="mm") < 1e-8
    text = bvh_text(clip, unit="cm")
    assert "JOINT spine" in text and text.count("Xposition") == 2  # root and spine


def test_written_file_is_atomic_and_readable(tmp_path):
    clip = parse_bvh(ODD, "odd.bvh", unit="m")
    path = write_bvh(clip, tmp_path / "sub" / "x.bvh", unit="m")
    assert path.exists() and not list(path.parent.glob("*.tmp"))
    with pytest.raises(ValueError, match="unit"):
        write_bvh(clip, tmp_path / "y.bvh", unit="furlong")


def test_parse_speed_of_the_largest_clip(cmu):
    path = cmu / "mb_friendly/01_01.bvh"  # 2.07 MB, 2752 frames x 96 channels
    t0 = time.perf_counter()
    clip = read_bvh(path)
    dt = time.perf_counter() - t0
    print(f"\nparse {path.name}: {dt:.3f} s for {clip.num_frames} frames")
    assert dt < 3.0


# ---------------------------------------------------------------- malformed input
SMALL = """HIERARCHY
ROOT hip
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT knee
  {
    OFFSET 0 -40 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -40 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.033333
0 90 0 0 0 0 0 0 0
1 90 0 0 10 0 5 0 0
"""


@pytest.mark.parametrize(
    ("old", "new", "line", "message"),
    [
        ("1 90 0 0 10 0 5 0 0\n", "", 19, "truncated MOTION"),
        ("Frames: 2", "Frames: 1", 20, "frame count mismatch"),
        ("1 90 0 0 10 0 5 0 0", "1 90 0 0 10 0 5 0", 20, "8 values, expected 9"),
        ("1 90 0 0 10 0 5 0 0", "1 90 0 0 1x0 0 5 0 0", 20, "bad number"),
        ("1 90 0 0 10 0 5 0 0", "1 90 0 0 nan 0 5 0 0", 20, "non-finite"),
        ("OFFSET 0 -40 0\n    CHANNELS", "OFFST 0 -40 0\n    CHANNELS", 8, "unknown keyword 'OFFST'"),
        ("Zrotation Xrotation Yrotation\n", "Zrotation Xrotation Wrotation\n", 5, "unknown channel 'Wrotation'"),
        ("CHANNELS 3", "CHANNELS x", 9, "bad channel count"),
        ("Frame Time: 0.033333", "Frame Time: 0", 18, "Frame Time must be positive"),
        ("Frames: 2", "Frame: 2", 17, "expected 'Frames:'"),
        ("JOINT knee", "JOINT hip", 6, "duplicate joint name"),
        ("MOTION\n", "", 19, "no MOTION section"),
        ("  }\n}\nMOTION", "  }\nMOTION", 14, "unexpected end of HIERARCHY"),
        ("HIERARCHY", "HIERARCHIE", 1, "expected 'HIERARCHY'"),
    ],
)
def test_malformed_bvh_raises_with_line(old, new, line, message):
    assert old in SMALL
    with pytest.raises(MocapParseError) as err:
        parse_bvh(SMALL.replace(old, new, 1), "bad.bvh")
    assert err.value.line == line
    assert message in err.value.message
    assert str(err.value).startswith(f"bad.bvh:{line}: ")


def test_empty_and_binary_files(tmp_path):
    with pytest.raises(MocapParseError, match=r"^e\.bvh:1: empty file$"):
        parse_bvh("  \n\n", "e.bvh")
    p = tmp_path / "bin.bvh"
    p.write_bytes(b"HIERARCHY\nROOT \xff\xfe\n")
    with pytest.raises(MocapParseError, match=r"bin\.bvh:2: not UTF-8"):
        read_bvh(p)
    with pytest.raises(MocapParseError, match="no MOTION"):
        parse_bvh(SMALL.split("MOTION")[0], "x.bvh")
