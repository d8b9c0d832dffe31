import numpy as np
import pytest

from pedrec import skeleton as sk


def test_joint_table():
    assert sk.NUM_JOINTS == 26
    assert sk.JOINT_NAMES[17] == "hip_center" and sk.ROOT_JOINT == 17
    assert sk.JOINT_NAMES[25] == "right_hand_end"
    assert len(set(sk.JOINT_NAMES)) == 26
    with pytest.raises(KeyError, match="unknown PedRec joint name 'left_toe'"):
        sk.joint_index("left_toe")


def test_limbs_and_pairs():
    assert len(sk.LIMBS) == 25
    assert len(set(sk.LIMBS)) == 25
    assert len(sk.FLIP_PAIRS) == 10
    # The limbs form a tree over all 26 joints (connected, 25 edges).
    seen, frontier = {17}, [17]
    while frontier:
        j = frontier.pop()
        for a, b in sk.LIMBS:
            for x, y in ((a, b), (b, a)):
                if x == j and y not in seen:
                    seen.add(y)
                    frontier.append(y)
    assert seen == set(range(26))
    for a, b in sk.FLIP_PAIRS:
        assert sk.JOINT_NAMES[a].replace("left_", "") == sk.JOINT_NAMES[b].replace("right_", "")
    perm = sk.FLIP_PERMUTATION
    assert np.array_equal(perm[perm], np.arange(26))
    assert perm[1] == 2 and perm[0] == 0 and perm[17] == 17


def test_coco_identity():
    assert sk.COCO17_TO_PEDREC == tuple(range(17))
    kp = np.arange(17 * 3, dtype=float).reshape(17, 3)
    out, mask = sk.from_coco17(kp)
    assert out.shape == (26, 3)
    assert np.array_equal(out[:17], kp) and mask[:17].all() and not mask[17:].any()
    assert sk.COCO17_OKS_SIGMAS.shape == (17,) and sk.COCO17_OKS_SIGMAS[0] == pytest.approx(0.026)


def test_h36m_mappings():
    assert len(sk.H36M17_TO_PEDREC) == 17
    assert sk.H36M17_TO_PEDREC[0] == sk.JOINT_INDEX["hip_center"]
    assert sk.H36M17_TO_PEDREC[10] == sk.JOINT_INDEX["head_upper"]
    assert len(sk.H36M17_PARENTS) == 17 and sk.H36M17_PARENTS[0] == -1
    h32 = np.arange(32 * 3, dtype=float).reshape(32, 3)
    out, mask = sk.from_h36m32(h32)
    assert np.array_equal(out[sk.JOINT_INDEX["left_shoulder"]], h32[17])
    assert np.array_equal(out[sk.JOINT_INDEX["right_hand_end"]], h32[30])
    assert not mask[:5].any() and mask[5:].all()
    assert sk.to_h36m17(out).shape == (17, 3)
    with pytest.raises(ValueError, match="32 H36M joints"):
        sk.from_h36m32(np.zeros((17, 3)))


def test_colors():
    assert len(sk.JOINT_COLORS) == 26 and len(sk.LIMB_COLORS) == 25
    assert sk.JOINT_COLORS[1] == sk.SIDE_COLORS["left"] and sk.JOINT_COLORS[2] == sk.SIDE_COLORS["right"]
