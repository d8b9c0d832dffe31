"""Small offscreen renders of a humanoid: mask, site projection (machine-notes pinhole formula), face side."""

import math

import mujoco
import numpy as np
import pytest

from pedrec.skeleton import NUM_JOINTS
from simgen.humanoid.bodies.lofted.appearance import Appearance, Garment, sample_appearance
from simgen.humanoid.bodies.lofted.params import BodyParams, sample_body
from simgen.humanoid.frames import actor_geom_ids, pedrec_joints_world
from simgen.humanoid.mjcf import add_actor, scene_spec

W, H = 160, 120
P = "p/"


def _scene(yaw_deg: float, head_shot: bool = False):
    body = sample_body(1)
    spec = scene_spec()
    add_actor(spec, body, sample_appearance(1), prefix=P, yaw_deg=yaw_deg)
    # camera on +x looking at the person (image right = +y); or a close-up of the head
    if head_shot:
        spec.worldbody.add_camera(name="cam", pos=[1.0, 0.0, 0.93 * body.height], xyaxes=[0, 1, 0, 0, 0, 1], fovy=30.0)
    else:
        spec.worldbody.add_camera(name="cam", pos=[3.6, 0.4, 1.0], xyaxes=[-0.1, 1, 0, 0, 0, 1], fovy=45.0)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def _render(model, data):
    opt = mujoco.MjvOption()
    opt.sitegroup[:] = 0
    with mujoco.Renderer(model, H, W) as r:
        r.update_scene(data, camera="cam", scene_option=opt)
        rgb = r.render().copy()
        r.enable_segmentation_rendering()
        seg = r.render().copy()
    return rgb, seg


def _project(model, data, points):
    cam = model.camera("cam").id
    f = 0.5 * H / math.tan(math.radians(model.cam_fovy[cam]) / 2)
    pc = (points - data.cam_xpos[cam]) @ data.cam_xmat[cam].reshape(3, 3)
    u = W / 2 + f * pc[:, 0] / (-pc[:, 2])
    v = H / 2 - f * pc[:, 1] / (-pc[:, 2])
    return np.stack([u, v], axis=-1)


def _geom_pixels(model, seg, geom_ids):
    return int(np.sum((seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM) & np.isin(seg[..., 0], geom_ids)))


@pytest.mark.parametrize("yaw", [0.0, 120.0])
def test_render_mask_contains_every_projected_pedrec_site(yaw):
    model, data = _scene(yaw)
    rgb, seg = _render(model, data)
    assert rgb.shape == (H, W, 3) and rgb.std() > 10
    person = actor_geom_ids(model, P)
    mask = (seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM) & np.isin(seg[..., 0], person)
    assert 300 < mask.sum() < 0.5 * W * H
    uv = _project(model, data, pedrec_joints_world(model, data, P))
    assert uv.shape == (NUM_JOINTS, 2)
    cols, rows = np.floor(uv[:, 0]).astype(int), np.floor(uv[:, 1]).astype(int)
    assert np.all((cols >= 0) & (cols < W) & (rows >= 0) & (rows < H))
    grown = mask.copy()  # one pixel of slack for sites that sit just under the surface of thin parts
    grown[1:] |= mask[:-1]
    grown[:-1] |= mask[1:]
    grown[:, 1:] |= mask[:, :-1]
    grown[:, :-1] |= mask[:, 1:]
    inside = grown[rows, cols]
    assert inside.all(), f"sites outside the mask: {np.flatnonzero(~inside)}"
    # the mask's bounding box spans the projected skeleton
    ys, xs = np.nonzero(mask)
    assert ys.min() <= rows.min() and ys.max() >= rows.max()


def test_face_shows_from_the_front_and_hair_from_the_back():
    counts = {}
    for yaw in (0.0, 180.0):
        model, data = _scene(yaw, head_shot=True)
        _, seg = _render(model, data)
        eyes = [model.geom(f"{P}vis_left_eye").id, model.geom(f"{P}vis_right_eye").id]
        nose = [model.geom(f"{P}vis_nose").id]
        hair = [g for g in range(model.ngeom) if model.geom(g).name.startswith(f"{P}vis_hair")]
        counts[yaw] = {k: _geom_pixels(model, seg, ids) for k, ids in (("eyes", eyes), ("nose", nose), ("hair", hair))}
    assert counts[0.0]["eyes"] > 0 and counts[0.0]["nose"] > 0
    assert counts[180.0]["eyes"] == 0 and counts[180.0]["nose"] == 0
    assert counts[180.0]["hair"] > counts[0.0]["hair"]


def test_striped_shirt_renders_as_stripes():
    red, white = (0.9, 0.05, 0.05), (1.0, 1.0, 1.0)
    app = Appearance(shirt=Garment(red, white, "stripes", 10), sleeves="long")
    spec = scene_spec(floor=False, sky=False)
    add_actor(spec, BodyParams(), app, prefix=P)
    spec.worldbody.add_camera(name="cam", pos=[1.2, 0.0, 1.25], xyaxes=[0, 1, 0, 0, 0, 1], fovy=30.0)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    rgb, seg = _render(model, data)
    chest = [model.geom(f"{P}vis_chest").id, model.geom(f"{P}vis_lumbar").id]
    on_shirt = (seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM) & np.isin(seg[..., 0], chest)
    col = W // 2 + 12  # off the centre line, where the lighting is even
    rows = np.flatnonzero(on_shirt[:, col])
    assert len(rows) > 30
    px = rgb[rows, col].astype(float)
    whiteish = px[:, 1] > 0.5 * px[:, 0]  # white stripes have green as high as red
    transitions = int(np.sum(whiteish[1:] != whiteish[:-1]))
    assert transitions >= 4, transitions
    # stripes run horizontally: along a row inside the shirt the colour class stays the same
    r = rows[len(rows) // 2]
    cols = np.flatnonzero(on_shirt[r, W // 2 - 8 : W // 2 + 9]) + W // 2 - 8
    row_px = rgb[r, cols].astype(float)
    classes = row_px[:, 1] > 0.5 * row_px[:, 0]
    assert classes.all() or not classes.any()
