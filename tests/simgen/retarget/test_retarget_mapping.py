"""Rig maps: the known rigs, auto-detection by joint names, clear errors for bad user maps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from simgen.mocap.clip import Clip
from simgen.retarget.mapping import (
    OPTIONAL_JOINTS,
    REQUIRED_JOINTS,
    RigMapError,
    detect_rig,
    get_rig,
    known_rigs,
    load_rig_map,
    parse_rig_map,
)


def test_known_rigs_are_the_five_documented_ones() -> None:
    rigs = known_rigs()
    assert set(rigs) == {"cmu_mb", "cmu_asf", "daz", "snu", "builtin"}
    for rig in rigs.values():
        assert set(REQUIRED_JOINTS) <= set(rig.joints)
        assert set(rig.frames) == {"pelvis", "torso", "head"}


@pytest.mark.parametrize(
    ("rel", "rig"),
    [
        ("mb_friendly/02_01.bvh", "cmu_mb"),
        ("daz_friendly/16_36.bvh", "daz"),
        ("snu_30fps_19joint/16_36_run_jog.bvh", "snu"),
    ],
)
def test_auto_detection_on_real_bvh(cmu: Path, rel: str, rig: str) -> None:
    from simgen.mocap.bvh import read_bvh

    clip = read_bvh(cmu / rel)
    found = detect_rig(clip)
    assert found.name == rig
    resolved = found.resolve(clip)  # every mapped joint exists in the clip
    assert set(resolved.points) == set(found.joints)


def test_auto_detection_asf_and_builtin(cmu: Path, walk_clip: Clip) -> None:
    from simgen.mocap.amc import read_asf

    asf = read_asf(cmu / "asf_amc" / "01.asf")
    names = asf.order
    fake = Clip(
        names,
        _chain_parents(len(names)),
        np.zeros((len(names), 3)),
        np.tile([1.0, 0, 0, 0], (1, len(names), 1)),
        np.zeros((1, 3)),
        120.0,
    )
    assert detect_rig(fake).name == "cmu_asf"
    assert detect_rig(walk_clip).name == "builtin"


def test_alternatives_pick_the_present_joint(cmu: Path) -> None:
    from simgen.mocap.bvh import read_bvh

    clip = read_bvh(cmu / "mb_friendly" / "01_01.bvh")  # LFingers where 02_01 has LeftHandIndex1
    resolved = get_rig("cmu_mb", clip).resolve(clip)
    assert resolved.points["left_hand_end"] == [(clip.index("LFingers"), True)]


def _chain_parents(n: int) -> np.ndarray:
    return np.arange(-1, n - 1)


def _clip(names: list[str]) -> Clip:
    n = len(names)
    return Clip(
        names, _chain_parents(n), np.ones((n, 3)) * 0.1, np.tile([1.0, 0, 0, 0], (1, n, 1)), np.zeros((1, 3)), 30.0
    )


def test_unknown_clip_names_fail_detection_with_names() -> None:
    with pytest.raises(RigMapError, match="no known rig matches.*foo, bar"):
        detect_rig(_clip(["foo", "bar"]))


def _user_map() -> dict:
    joints = {j: f"J_{j}" for j in REQUIRED_JOINTS}
    return {
        "name": "mine",
        "joints": joints,
        "frames": {"pelvis": "J_hip_center", "torso": "J_neck", "head": "J_head_lower"},
    }


def test_user_map_from_yaml_resolves(tmp_path: Path) -> None:
    import yaml

    p = tmp_path / "mine.yaml"
    p.write_text(yaml.safe_dump(_user_map()))
    rig = get_rig(str(p), _clip([f"J_{j}" for j in REQUIRED_JOINTS]))
    assert rig.name == "mine" and rig.source == str(p)
    rig.resolve(_clip([f"J_{j}" for j in REQUIRED_JOINTS]))


def test_user_map_naming_missing_source_joints(tmp_path: Path) -> None:
    rig = parse_rig_map(_user_map(), "mine.yaml")
    names = [f"J_{j}" for j in REQUIRED_JOINTS if j != "left_knee"]
    with pytest.raises(RigMapError, match=r"mine\.yaml.*left_knee -> J_left_knee"):
        rig.resolve(_clip(names))


def test_user_map_errors_name_key_and_file(tmp_path: Path) -> None:
    bad = _user_map()
    bad["joints"]["left_kne"] = "X"
    with pytest.raises(RigMapError, match=r"m\.yaml: joints: unknown PedRec joint name\(s\) \['left_kne'\]"):
        parse_rig_map(bad, "m.yaml")
    bad = _user_map()
    del bad["joints"]["neck"]
    with pytest.raises(RigMapError, match=r"missing required PedRec joint\(s\) \['neck'\]"):
        parse_rig_map(bad, "m.yaml")
    bad = _user_map()
    bad["frames"] = {"pelvis": "a", "torso": "b"}
    with pytest.raises(RigMapError, match=r"frames: missing \['head'\]"):
        parse_rig_map(bad, "m.yaml")
    bad = _user_map()
    bad["joints"]["nose"] = "X"
    with pytest.raises(RigMapError, match="cannot be mapped"):
        parse_rig_map(bad, "m.yaml")
    p = tmp_path / "broken.yaml"
    p.write_text("joints: [unclosed\n")
    with pytest.raises(RigMapError, match="broken.yaml: not valid YAML"):
        load_rig_map(p)
    with pytest.raises(FileNotFoundError, match="nope.yaml"):
        load_rig_map(tmp_path / "nope.yaml")
    with pytest.raises(RigMapError, match="unknown rig 'klingon'"):
        get_rig("klingon", _clip(["a"]))


def test_targets_are_solved_for_the_rig_maps_joints_parents_first() -> None:
    from simgen.retarget.targets import CHAIN_PARENT, RIGID_PARENT, TARGET_ORDER

    assert set(TARGET_ORDER) == set(REQUIRED_JOINTS) | set(OPTIONAL_JOINTS)
    parents = {**CHAIN_PARENT, **{j: p for j, (p, _) in RIGID_PARENT.items()}}
    assert set(parents) == set(TARGET_ORDER) - {"hip_center"}
    for joint, parent in parents.items():
        assert TARGET_ORDER.index(parent) < TARGET_ORDER.index(joint), (joint, parent)
