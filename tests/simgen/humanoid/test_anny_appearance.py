"""Appearance of Anny bodies on the bodies side: the fallback texture, and accessories (hair, hats, bags) skinned to
the body. The accessories here are a stand-in of the looks interface (simgen.humanoid.looks.Accessory)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pytest

import simgen.humanoid.looks.body_mesh as mm
from pedrec.skeleton import JOINT_INDEX
from simgen.humanoid.bodies.anny import AnnyBody, build_anny, looks_adapter, mujoco_skins
from simgen.humanoid.bodies.lofted.appearance import Appearance, Garment
from simgen.humanoid.frames import body_forward, head_forward
from simgen.humanoid.joints import HINGE_NAMES, hinge_qpos_addresses
from simgen.humanoid.mjcf import add_actor, scene_spec
from simgen.humanoid.skeleton import LOOSE_GROUP, VISUAL_GROUP
from simgen.labels.labeler import LabelSettings, actor_info, label_actor, owner_maps
from simgen.labels.raycheck import RayTester, geom_owners
from simgen.labels.skin_hits import skin_vertices
from simgen.scene.camera import CameraPose, look_at, xmat_to_quat

P = "p/"


@dataclass(frozen=True, eq=False)
class StandInAccessory:
    name: str
    vertices: np.ndarray
    faces: np.ndarray
    rgb: tuple[float, float, float]
    texture: np.ndarray | None
    uv: np.ndarray | None
    skin: tuple[str, ...]
    occludes: bool = True


def _blob(centre: np.ndarray, radii: tuple[float, float, float], n: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """A closed ellipsoid mesh (UV sphere) around centre."""
    th, ph = np.meshgrid(np.linspace(0.1, np.pi - 0.1, n), np.linspace(0, 2 * np.pi, n, endpoint=False), indexing="ij")
    v = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1).reshape(-1, 3) * radii + centre
    f = []
    for i in range(n - 1):
        for j in range(n):
            a, b, c, d = i * n + j, i * n + (j + 1) % n, (i + 1) * n + j, (i + 1) * n + (j + 1) % n
            f += [(a, c, b), (b, c, d)]
    return v.astype(np.float32), np.array(f, dtype=np.int32)


@pytest.fixture(scope="module")
def dressed():
    body = AnnyBody(gender=0.8, age=0.6)
    mesh = build_anny(body).body_mesh
    lm = mesh.landmarks
    cap_v, cap_f = _blob(lm["head_top"] - [0.01, 0.0, 0.03], (0.1, 0.095, 0.06))
    back = 0.5 * (lm["spine_top"] + lm["pelvis"]) + np.array([-0.16, 0.0, 0.08])
    bag_v, bag_f = _blob(back, (0.06, 0.14, 0.2))
    accessories = [
        StandInAccessory("cap", cap_v, cap_f, (0.8, 0.1, 0.1), None, None, ("head",)),
        StandInAccessory("backpack", bag_v, bag_f, (0.1, 0.3, 0.1), None, None, ("upper_back", "lower_back")),
    ]
    mp = pytest.MonkeyPatch()
    mp.setattr(mujoco_skins, "accessories", lambda appearance, mesh: accessories)
    scene = scene_spec()
    add_actor(scene, body, Appearance(), prefix=P)
    scene.worldbody.add_camera(name="back", pos=[-3.0, 0.0, 1.1], xyaxes=[0, -1, 0, 0, 0, 1], fovy=45.0)
    model = scene.compile()
    mp.undo()
    return body, model, accessories


def test_accessories_become_skins_that_follow_their_regions(dressed):
    body, model, acc = dressed
    cap, bag = model.skin(f"{P}skin_acc0_cap"), model.skin(f"{P}skin_acc1_backpack")
    assert model.skin_group[cap.id] == VISUAL_GROUP and model.skin_group[bag.id] == LOOSE_GROUP
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    verts = skin_vertices(model, data)
    a, n = model.skin_vertadr[cap.id], model.skin_vertnum[cap.id]
    np.testing.assert_allclose(verts[a : a + n], acc[0].vertices, atol=1e-4)  # given in the rest pose: in place
    head = model.body(f"{P}head").id
    rest_local = (verts[a : a + n] - data.xpos[head]) @ data.xmat[head].reshape(3, 3)
    i = {name: int(q) for name, q in zip(HINGE_NAMES, hinge_qpos_addresses(model, P), strict=True)}
    data.qpos[i["neck_rot"]], data.qpos[i["head_flex"]] = np.radians(50.0), np.radians(25.0)
    mujoco.mj_forward(model, data)
    verts = skin_vertices(model, data)
    moved_local = (verts[a : a + n] - data.xpos[head]) @ data.xmat[head].reshape(3, 3)
    np.testing.assert_allclose(moved_local, rest_local, atol=2e-3)  # the cap rides on the head
    assert np.linalg.norm(verts[a : a + n] - acc[0].vertices, axis=1).max() > 0.05


def test_a_bag_is_the_persons_own_but_no_joints_surface(dressed):
    body, model, _ = dressed
    info = actor_info(model, P, 0)
    bag = model.ngeom + model.skin(f"{P}skin_acc1_backpack").id
    cap = model.ngeom + model.skin(f"{P}skin_acc0_cap").id
    assert bag - model.ngeom in info.skin_ids and cap - model.ngeom in info.skin_ids
    assert not any(bag in adj for adj in info.adjacent_geoms)
    assert cap in info.adjacent_geoms[JOINT_INDEX["head_upper"]]  # worn on the head, like its own surface
    # seen from behind, the backpack hides the spine: self-occluded (not occluded, not visible)

    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    pos = np.array([-3.0, 0.0, 1.0])
    cam = CameraPose(pos, look_at(pos, [0.0, 0.0, 1.0]), 45.0, 320, 240)
    cid = model.camera("back").id
    model.cam_pos[cid], model.cam_quat[cid], model.cam_fovy[cid] = cam.position, xmat_to_quat(cam.xmat), cam.fovy
    mujoco.mj_camlight(model, data)
    opt = mujoco.MjvOption()
    opt.sitegroup[:] = 0
    with mujoco.Renderer(model, 240, 320) as r:
        r.update_scene(data, camera="back", scene_option=opt)
        r.enable_segmentation_rendering()
        seg = r.render().copy()
        r.disable_segmentation_rendering()
        r.enable_depth_rendering()
        depth = r.render().astype(np.float32)
    owner, part = owner_maps(model, seg, [info])
    assert ((part == bag) & (owner == 0)).sum() > 100  # the bag's pixels are the person's
    rays = RayTester(model, data, cam, geom_owners(model, [info]))
    rec = label_actor(
        model,
        data,
        info,
        cam,
        body_forward(model, data, P),
        head_forward(model, data, P),
        owner,
        part,
        depth,
        LabelSettings(1, 1),
        rays,
    )
    spine = JOINT_INDEX["spine_center"]
    assert rec["joint_self_occluded"][spine] and not rec["joint_occluded"][spine]
    assert not rec["joint_self_occluded"][JOINT_INDEX["left_knee"]]


def test_fallback_texture_paints_regions_in_their_colours():
    mesh = build_anny(AnnyBody()).body_mesh
    app = Appearance(shirt=Garment((0.9, 0.1, 0.1)), trousers=Garment((0.1, 0.1, 0.9)), shoes_rgb=(0.1, 0.9, 0.1))
    tex = looks_adapter.paint(app, mesh)
    assert tex.shape[2] == 3 and tex.dtype == np.uint8
    size = tex.shape[0]

    def colour_at(region: str) -> np.ndarray:
        sel = mesh.region[mesh.faces[:, 0]] == mm.REGION_INDEX[region]
        uv = mesh.uv[mesh.face_uv[sel]].mean(axis=1)  # the centre of each of the region's triangles in UV space
        px = np.clip((np.stack([uv[:, 0], 1 - uv[:, 1]], 1) * size).astype(int), 0, size - 1)
        return np.median(tex[px[:, 1], px[:, 0]], axis=0)

    np.testing.assert_allclose(colour_at("chest"), [230, 26, 26], atol=3)
    np.testing.assert_allclose(colour_at("left_thigh"), [26, 26, 230], atol=3)
    np.testing.assert_allclose(colour_at("right_foot"), [26, 230, 26], atol=3)
    np.testing.assert_allclose(colour_at("face"), np.round(255 * np.asarray(app.skin_rgb)), atol=3)
