"""Anny bodies: the shipped basis against Anny's own rest shapes, skinning against Anny's own linear blend
skinning and MuJoCo's, the skeleton inside the mesh, sampling by seed, bad input, the disk cache."""

from __future__ import annotations

import logging
import time

import mujoco
import numpy as np
import pytest

# anny (torch, roma, triton) is imported here, at collection, before any test starts an EGL context: triton's LLVM
# loaded after Mesa's llvmpipe in one process crashes the interpreter.
import torch  # noqa: I001
from anny.skinning.skinning import dense_bone_weights, dense_linear_blend_skinning

import simgen.humanoid.looks.body_mesh as mm
from pedrec.skeleton import JOINT_INDEX, JOINT_NAMES
from simgen.humanoid.bodies import body_from_dict, body_to_dict
from simgen.humanoid.bodies.anny import AnnyBody, build_anny, sample_anny_body
from simgen.humanoid.bodies.anny.basis import PHENOTYPES, load_basis
from simgen.humanoid.bodies.anny.build import _build_cached
from simgen.humanoid.bodies.anny.skeleton_fit import winding_number
from simgen.humanoid.bodies.anny.topology import ANNY_TO_SKELETON
from simgen.humanoid.frames import pedrec_joints_world
from simgen.humanoid.joints import HINGE_NAMES, hinge_qpos_addresses
from simgen.humanoid.mjcf import COLLISION_GROUP, add_actor, build_model, scene_spec
from simgen.humanoid.skeleton import BODY_NAMES
from simgen.labels.skin_hits import skin_vertices
from tests.conftest import REPO_ROOT

P = "p/"
REFERENCE = REPO_ROOT / "tests" / "simgen" / "humanoid" / "data" / "anny_reference.npz"
#: The stated tolerance of the shipped basis against Anny's own rest vertices and bone heads.
BASIS_TOLERANCE_MM = 0.5


@pytest.fixture(scope="module")
def bodies() -> dict[str, AnnyBody]:
    """A child, a slim tall adult, a heavy adult, an elderly woman and the default body."""
    return {
        "child": AnnyBody(gender=0.2, age=0.25, weight=0.3, stature=0.6),
        "tall": AnnyBody(gender=0.0, age=0.62, muscle=0.8, weight=0.2, stature=1.0, scale=1.05),
        "heavy": AnnyBody(gender=0.6, age=0.7, muscle=0.3, weight=1.0, stature=0.3),
        "elderly": AnnyBody(gender=1.0, age=1.0, weight=0.6, stature=0.4, proportions=0.9),
        "default": AnnyBody(),
    }


def test_basis_reproduces_annys_own_rest_shapes():
    """Anny's rest vertices and bone heads at random (non-grid) phenotypes, exported by tools/make_anny_basis.py
    from the anny package itself, against the shipped basis's multilinear interpolation."""
    basis = load_basis()
    ref = np.load(REFERENCE)
    assert len(ref["phenotypes"]) >= 6 and ref["vertices"].shape[1] >= 1000
    worst_v = worst_b = 0.0
    for p, verts, heads in zip(ref["phenotypes"], ref["vertices"], ref["bone_heads"], strict=True):
        v, b = basis.rest_shape(dict(zip(PHENOTYPES, p, strict=True)))
        worst_v = max(worst_v, float(np.linalg.norm(v[ref["vertex_index"]] - verts, axis=1).max()))
        worst_b = max(worst_b, float(np.linalg.norm(b - heads, axis=1).max()))
        assert np.ptp(v[:, 2]) > 0.4  # a real body, not a degenerate shape
    assert worst_v * 1000 < BASIS_TOLERANCE_MM and worst_b * 1000 < BASIS_TOLERANCE_MM, (worst_v, worst_b)


def _random_pose(model, rng, scale=0.6):
    """Random root poses and hinge angles (within ``scale`` of the limits) for every actor of the model."""
    q = model.qpos0.copy()
    for root in np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE):
        a = model.jnt_qposadr[root]
        hinges = np.arange(root + 1, root + 1 + len(HINGE_NAMES))
        lo, hi = model.jnt_range[hinges, 0], model.jnt_range[hinges, 1]
        q[a + 7 : a + 7 + len(hinges)] = rng.uniform(lo * scale, hi * scale)
        quat = rng.normal(size=4)
        q[a + 3 : a + 7] = quat / np.linalg.norm(quat)
        q[a : a + 3] += rng.normal(0, 0.3, 3)
    return q


def _mujoco_skin(model, data):
    scene = mujoco.MjvScene(model, maxgeom=100)
    mujoco.mjv_updateScene(model, data, mujoco.MjvOption(), None, mujoco.MjvCamera(), mujoco.mjtCatBit.mjCAT_ALL, scene)
    return np.array(scene.skinvert[: 3 * model.nskinvert], dtype=np.float64).reshape(-1, 3)


def _mesh_vertex_of_skin_vertex(model) -> np.ndarray:
    """Mesh (Anny) vertex index of every skin vertex of the model's body skins (the split UV-seam copies)."""
    from simgen.humanoid.bodies.anny.mujoco_skins import part_topology

    out = np.full(model.nskinvert, -1)
    for part in part_topology():
        s = model.skin(f"{P}skin_{part.body}").id
        a = model.skin_vertadr[s]
        out[a : a + len(part.vertex)] = part.vertex
    return out


@pytest.mark.parametrize("name", ["child", "heavy"])
def test_skinning_equals_annys_own_linear_blend_skinning(bodies, name):
    """Random poses of the skeleton: MuJoCo's skin vertices against Anny's own LBS code (anny.skinning) with Anny's
    104-bone weights, each bone posed with the body it is merged into (merged bones at identity), within 1 mm."""
    body = bodies[name]
    build = build_anny(body)
    basis = load_basis()
    scene = scene_spec(floor=False, sky=False)
    add_actor(scene, body, prefix=P)
    model = scene.compile()
    data = mujoco.MjData(model)
    mesh_of = _mesh_vertex_of_skin_vertex(model)
    body_of_bone = np.array([BODY_NAMES.index(b) for b in map(_bone_body, basis.bone_labels)])
    weights = dense_bone_weights(
        torch.as_tensor(basis.bone_weights, dtype=torch.float64),
        torch.as_tensor(basis.bone_indices),
        len(basis.bone_labels),
    )
    rng = np.random.default_rng(3)
    worst = 0.0
    for _ in range(4):
        data.qpos[:] = _random_pose(model, rng)
        mujoco.mj_kinematics(model, data)
        # the transform of every skeleton body from the bind configuration to this pose, then per Anny bone
        T = np.zeros((len(BODY_NAMES), 4, 4))
        for i, b in enumerate(BODY_NAMES):
            bid = model.body(P + b).id
            R = data.xmat[bid].reshape(3, 3) @ build.bind_rot[i].T
            T[i, :3, :3], T[i, :3, 3], T[i, 3, 3] = R, data.xpos[bid] - R @ build.bind_pos[i], 1.0
        bone_T = torch.as_tensor(T[body_of_bone][None])
        rest = torch.as_tensor(build.bind_vertices[None])
        anny_v = dense_linear_blend_skinning(rest, weights, bone_T)[0].numpy()
        mj = _mujoco_skin(model, data)
        used = mesh_of >= 0
        worst = max(worst, float(np.linalg.norm(mj[used] - anny_v[mesh_of[used]], axis=1).max()))
        assert np.ptp(mj[:, 2]) > 0.3
    assert worst < 1e-3, f"MuJoCo's skin is {worst * 1000:.3f} mm from Anny's LBS"


def _bone_body(label):
    from simgen.humanoid.bodies.anny.topology import bone_body

    return bone_body(label)


def test_numpy_skinning_equals_mujocos(bodies):
    """The labeller's numpy skinning (simgen.labels.skin_hits) against the vertices MuJoCo draws."""
    scene = scene_spec(floor=False, sky=False)
    add_actor(scene, bodies["elderly"], prefix="a/", pos=(0.0, -0.8))
    add_actor(scene, bodies["tall"], prefix="b/", pos=(0.0, 0.8), yaw_deg=40)
    model = scene.compile()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(5)
    for _ in range(3):
        data.qpos[:] = _random_pose(model, rng)
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(skin_vertices(model, data), _mujoco_skin(model, data), atol=2e-6)


@pytest.mark.parametrize("name", ["child", "tall", "heavy", "elderly", "default"])
def test_joint_sites_lie_inside_the_skinned_mesh(bodies, name):
    """In the rest pose and in random poses every PedRec site is inside the mesh; the face joints are within a
    centimetre of its surface, the others are joint centres well inside."""
    body = bodies[name]
    basis = load_basis()
    model = build_model(body, floor=False)
    data = mujoco.MjData(model)
    faces_of = _faces_in_skin_layout(model)
    rng = np.random.default_rng(11)
    for k in range(3):
        data.qpos[:] = model.qpos0 if k == 0 else _random_pose(model, rng, scale=0.4)
        mujoco.mj_forward(model, data)
        verts = skin_vertices(model, data)
        sites = pedrec_joints_world(model, data, "person/")
        w = winding_number(sites, verts, faces_of)
        outside = [JOINT_NAMES[j] for j in np.flatnonzero(w < 0.5)]
        assert not outside, f"{name}: sites outside the mesh: {outside} (winding {np.round(w, 2)})"
        for j in ("nose", "left_eye", "right_eye", "left_ear", "right_ear"):
            gap = np.linalg.norm(verts - sites[JOINT_INDEX[j]], axis=1).min()
            assert gap < 0.012, f"{name}: {j} is {gap * 1000:.1f} mm from the surface"
    assert basis.num_vertices > 10_000


def _faces_in_skin_layout(model) -> np.ndarray:
    faces = np.asarray(model.skin_face).reshape(-1, 3)
    return np.concatenate(
        [
            faces[model.skin_faceadr[s] : model.skin_faceadr[s] + model.skin_facenum[s]] + model.skin_vertadr[s]
            for s in range(model.nskin)
        ]
    )


def test_skeleton_follows_the_mesh(bodies):
    """Joint centres are Anny's bone heads (in the bind configuration); the rest pose stands on the floor with the
    soles of the mesh at z = 0, facing +x, left at +y, and the standing height is the mesh's."""
    basis = load_basis()
    labels = basis.bone_labels
    for name, body in bodies.items():
        build = build_anny(body)
        v_a, b_a = basis.rest_shape(body.phenotype())
        heads = (b_a * body.scale) @ ANNY_TO_SKELETON.T
        shift = build.bind_vertices[0] - (v_a[0] * body.scale) @ ANNY_TO_SKELETON.T
        for body_name, bone in (("left_shin", "lowerleg01.L"), ("right_forearm", "lowerarm01.R"), ("neck", "neck01")):
            got = build.bind_pos[BODY_NAMES.index(body_name)]
            want = heads[labels.index(bone)] + shift
            tol = 1e-9 if body_name != "neck" else 1e-3  # the neck is put on the midline
            np.testing.assert_allclose(got, want, atol=tol)
        model = build_model(body, floor=False)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        verts = skin_vertices(model, data)
        assert verts[:, 2].min() == pytest.approx(0.0, abs=0.012), name  # soles on the floor (legs straightened)
        col = np.flatnonzero(model.geom_group == COLLISION_GROUP)
        lowest = min(
            data.geom_xpos[g][2] - (model.geom_size[g][2] if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX else 0)
            for g in col
            if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
        )
        assert lowest == pytest.approx(0.0, abs=1e-6), name
        j = pedrec_joints_world(model, data, "person/")
        assert j[JOINT_INDEX["nose"], 0] > j[JOINT_INDEX["left_ear"], 0] + 0.05
        assert j[JOINT_INDEX["left_hip"], 1] > 0 > j[JOINT_INDEX["right_hip"], 1]
        assert j[JOINT_INDEX["head_upper"], 2] == pytest.approx(body.height, abs=0.03)
        assert body.height == pytest.approx(build.bind_vertices[:, 2].max(), abs=1e-9)
        left, right = (
            j[[JOINT_INDEX[n] for n in JOINT_NAMES if n.startswith("left_")]],
            j[[JOINT_INDEX["right_" + n[5:]] for n in JOINT_NAMES if n.startswith("left_")]],
        )
        np.testing.assert_allclose(left * [1, -1, 1], right, atol=0.012)  # the mesh is nearly symmetric
        assert model.body_subtreemass[model.body("person/pelvis").id] == pytest.approx(body.mass)
        assert 11.0 < body.mass / body.height**2 < 48.0, (name, body.mass, body.height)


def test_hinges_move_the_mesh_like_the_lofted_convention(bodies):
    """Positive hip flexion swings the mesh's thigh forward, elbow flexion the forearm, abduction out to the side."""
    model = build_model(bodies["default"], floor=False)
    data = mujoco.MjData(model)
    i = {n: int(a) for n, a in zip(HINGE_NAMES, hinge_qpos_addresses(model, "person/"), strict=True)}
    data.qpos[i["left_hip_flex"]] = np.radians(60)
    data.qpos[i["left_elbow_flex"]] = np.radians(90)
    data.qpos[i["right_shoulder_abd"]] = np.radians(90)
    mujoco.mj_forward(model, data)
    j = pedrec_joints_world(model, data, "person/")
    v = skin_vertices(model, data)
    assert j[JOINT_INDEX["left_knee"], 0] > 0.2
    assert j[JOINT_INDEX["left_wrist"], 0] > j[JOINT_INDEX["left_elbow"], 0] + 0.15
    assert j[JOINT_INDEX["right_wrist"], 1] < j[JOINT_INDEX["right_shoulder"], 1] - 0.3
    knee = j[JOINT_INDEX["left_knee"]]
    assert np.linalg.norm(v - knee, axis=1).min() < 0.08  # the mesh's knee is where the skeleton's is


@pytest.mark.slow
def test_sampling_covers_heights_ages_and_builds():
    bodies = [sample_anny_body(s) for s in range(200)]
    assert sample_anny_body(7) == sample_anny_body(7) and sample_anny_body(7) != sample_anny_body(8)
    h = np.array([b.height for b in bodies])
    age = np.array([b.age for b in bodies])
    assert h.min() >= 1.0 - 1e-9 and h.max() <= 2.1 + 1e-9
    assert h.min() < 1.2 and h.max() > 1.85
    assert 0.1 < np.mean(age < 0.6) < 0.35  # children (under ~18 years)
    assert np.mean(age > 0.85) > 0.05  # elderly (over ~60)
    for field in ("gender", "muscle", "weight", "proportions"):
        x = np.array([getattr(b, field) for b in bodies])
        assert x.min() < 0.25 and x.max() > 0.75, field
    scales = np.array([b.scale for b in bodies])
    assert np.all((scales >= 0.8) & (scales <= 1.25))


def test_body_round_trips_through_plain_data():
    body = sample_anny_body(12)
    d = body_to_dict(body)
    assert d["model"] == "anny"
    assert body_from_dict(d) == body


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"age": 1.5}, "age=1.5 is outside"),
        ({"weight": -0.1}, "weight=-0.1 is outside"),
        ({"gender": float("nan")}, "gender=nan is outside"),
        ({"scale": 3.0}, "AnnyBody.scale=3.0"),
    ],
)
def test_bad_phenotype_is_a_one_line_error(kw, message):
    with pytest.raises(ValueError, match=message) as exc:
        AnnyBody(**kw)
    assert "\n" not in str(exc.value)


def test_body_mesh_has_every_region_and_landmark(bodies):
    mesh = build_anny(bodies["default"]).body_mesh
    mm.validate_body_mesh(mesh)
    present = {mm.REGIONS[r] for r in np.unique(mesh.region)}
    assert present == set(mm.REGIONS) - {"eye_sockets"} or present == set(mm.REGIONS), set(mm.REGIONS) - present
    y = mesh.vertices[:, 1]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        for part in ("hand", "foot", "upper_arm", "thigh"):
            sel = mesh.region_mask(f"{side}_{part}")
            assert sel.sum() > 50 and np.all(sign * y[sel] > 0), (side, part)
    face = mesh.vertices[mesh.region_mask("face")]
    head = mesh.vertices[mesh.region_mask("head")]
    assert face[:, 0].mean() > head[:, 0].mean()  # the face is at the front
    assert mesh.height == pytest.approx(bodies["default"].height)


def test_second_build_comes_from_the_disk_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SIMGEN_CACHE_DIR", str(tmp_path))
    body = AnnyBody(gender=0.3, age=0.55, muscle=0.4, weight=0.7, stature=0.45, proportions=0.2)
    _build_cached.cache_clear()
    first = build_anny(body)
    entries = list((tmp_path / "bodies").glob("*.npz"))
    assert len(entries) == 1
    _build_cached.cache_clear()
    t0 = time.perf_counter()
    second = build_anny(body)
    assert time.perf_counter() - t0 < 1.0
    np.testing.assert_array_equal(first.rest_vertices, second.rest_vertices)
    assert first.skeleton == second.skeleton


@pytest.mark.parametrize("damage", ["truncate", "garbage", "other_body"])
def test_a_damaged_cache_entry_is_reported_and_rebuilt(tmp_path, monkeypatch, caplog, damage):
    monkeypatch.setenv("SIMGEN_CACHE_DIR", str(tmp_path))
    body = AnnyBody(gender=0.7, age=0.8, weight=0.4, stature=0.6)
    _build_cached.cache_clear()
    good = build_anny(body)
    (entry,) = (tmp_path / "bodies").glob("*.npz")
    data = entry.read_bytes()
    if damage == "truncate":
        entry.write_bytes(data[: len(data) // 2])
    elif damage == "garbage":
        entry.write_bytes(b"not an npz at all")
    else:  # a valid entry of another body under this body's name
        other = AnnyBody(gender=0.1, age=0.3)
        _build_cached.cache_clear()
        build_anny(other)
        (other_entry,) = [p for p in (tmp_path / "bodies").glob("*.npz") if p != entry]
        entry.write_bytes(other_entry.read_bytes())
    _build_cached.cache_clear()
    with caplog.at_level(logging.WARNING, logger="simgen.humanoid.cache"):
        again = build_anny(body)
    messages = [r.getMessage() for r in caplog.records if r.name == "simgen.humanoid.cache"]
    assert len(messages) == 1 and str(entry) in messages[0] and "\n" not in messages[0], messages
    np.testing.assert_array_equal(good.rest_vertices, again.rest_vertices)
    _build_cached.cache_clear()
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="simgen.humanoid.cache"):
        build_anny(body)  # the rebuilt entry is good
    assert not [r for r in caplog.records if r.name == "simgen.humanoid.cache"]


def test_segmentation_gives_each_skin_to_its_person(bodies):
    """Two Anny people: every skin pixel of the render belongs to one of them, by the labeller's owner map."""
    from simgen.labels.labeler import actor_info, owner_maps

    scene = scene_spec()
    add_actor(scene, bodies["default"], prefix="a/", pos=(0.0, -0.6))
    add_actor(scene, bodies["child"], prefix="b/", pos=(0.3, 0.6))
    scene.worldbody.add_camera(name="cam", pos=[4.0, 0.0, 1.0], xyaxes=[0, 1, 0, 0, 0, 1], fovy=45.0)
    model = scene.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    infos = [actor_info(model, "a/", 0), actor_info(model, "b/", 1)]
    assert len(infos[0].skin_ids) == len(infos[1].skin_ids) > 15
    opt = mujoco.MjvOption()
    opt.sitegroup[:] = 0
    with mujoco.Renderer(model, 120, 160) as r:
        r.update_scene(data, camera="cam", scene_option=opt)
        r.enable_segmentation_rendering()
        seg = r.render().copy()
    owner, part = owner_maps(model, seg, infos)
    skin_px = seg[..., 1] == mujoco.mjtObj.mjOBJ_SKIN
    assert skin_px.sum() > 500
    assert np.all(np.isin(owner[skin_px], [0, 1]))
    assert (owner == 0).sum() > 100 and (owner == 1).sum() > 100
    head = model.ngeom + model.skin("a/skin_head").id
    assert (part == head).sum() > 10  # a pixel tells the body part, as a geom does


def test_cache_trim_keeps_the_newest_and_survives_entries_removed_by_another_worker(tmp_path, monkeypatch):
    import os
    from pathlib import Path

    from simgen.humanoid import cache

    monkeypatch.setenv("SIMGEN_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(cache, "MAX_ENTRIES", 3)
    paths = [cache.store("bodies", {"i": i}, {"a": np.full(4, i)}) for i in range(3)]
    for i, p in enumerate(paths):
        os.utime(p, (1000 + i, 1000 + i))
    real_glob = Path.glob

    def glob_with_a_ghost(self, pattern):  # another worker removed this entry after it was listed
        return [*real_glob(self, pattern), self / "ghost.npz"]

    monkeypatch.setattr(Path, "glob", glob_with_a_ghost)
    newest = cache.store("bodies", {"i": 3}, {"a": np.full(4, 3)})
    left = sorted(p.name for p in real_glob(tmp_path / "bodies", "*.npz"))
    assert left == sorted(p.name for p in [*paths[1:], newest])  # the oldest went
    assert cache.load("bodies", {"i": 3})["a"].tolist() == [3, 3, 3, 3]
