"""Backdrop compositing: the photo is the background. Props behind every person give way to it, props among or in
front of the people stay rendered, the shadows of the people fall on the photo (also under a low sun), and only
photos with ground to stand on are backdrops."""

import dataclasses

import mujoco
import numpy as np
import pytest

from simgen.generate.episode import CAMERA_NAME, actor_geoms, actor_infos, build_scene, pose_frame
from simgen.generate.plan import _photos, plan_episode, stream_rng
from simgen.generate.shard import render_settings
from simgen.labels.labeler import owner_maps
from simgen.render.composite import Backdrop
from simgen.render.renderer import FrameRenderer
from simgen.scene.photos import load_photo_set
from simgen.scene.scenario_config import SCENES_DIR, load_scenario
from simgen.scene.world import Prop

PHOTOS = SCENES_DIR / "assets" / "photos"
SETS = [
    "render.width=240",
    "render.height=180",
    "shards=1",
    "episodes_per_shard=1",
    "frames_per_episode=2",
    "actors.count=[1, 1]",
    "camera.distance_m=[6, 8]",
    "camera.yaw_offset_deg=[0, 0]",
    "environment.photo_modes={backdrop: 1.0}",
    "environment.background_share=1.0",
    "environment.props={}",
    "lighting.sun_elevation_deg=[35, 35]",
    "lighting.overcast_share=0",
    "lighting.shadow_softness=[0, 0]",
]


def _render(plan, cfg):
    """(rgb, owner, geom_map, depth, Backdrop, model, data) of the plan's first frame."""
    model = build_scene(plan)
    data = mujoco.MjData(model)
    infos = actor_infos(model, plan)
    pose_frame(model, data, plan, 0)
    backdrop = Backdrop(model, data, [actor_geoms(model, i) for i in infos], plan.env.sun_dir, plan.env.shadows)
    with FrameRenderer(model, render_settings(cfg)) as r:
        rgb, seg, depth = r.render(data, CAMERA_NAME)
    owner, geom_map = owner_maps(model, seg, infos)
    return rgb, owner, geom_map, depth, backdrop, model, data


def _ground_point(plan, distance: float, side: float = 0.0) -> tuple[float, float]:
    """A ground point `distance` m ahead of the first camera (horizontally), `side` m to its right."""
    cam = plan.cameras[0]
    fwd = -np.asarray(cam.xmat)[:, 2]
    right = np.asarray(cam.xmat)[:, 0]
    f = fwd[:2] / np.linalg.norm(fwd[:2])
    r = right[:2] / np.linalg.norm(right[:2])
    p = cam.position[:2] + distance * f + side * r
    return float(p[0]), float(p[1])


def _ground_away_from_people(owner: np.ndarray) -> np.ndarray:
    """Scenery pixels (here the ground and the facades) not next to a person (edges blend person and photo)."""
    import cv2

    near = cv2.dilate((owner >= 0).astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
    return (owner == -1) & ~near


def _actor_distance(plan) -> float:
    cam = plan.cameras[0]
    return float(np.linalg.norm(plan.actors[0].qpos[0, :2] - cam.position[:2]))


def test_props_behind_the_people_give_way_to_the_photo_and_props_in_front_stay():
    cfg = load_scenario("circle", SETS)
    plan = plan_episode(cfg, 3, 0, 0)
    d = _actor_distance(plan)
    far = Prop("car", *_ground_point(plan, d + 14.0, 1.5), 90.0, 1.0, (0.8, 0.1, 0.1), (4.6, 1.8, 0.66))
    near = Prop("planter", *_ground_point(plan, 0.5 * d, -0.9), 0.0, 1.2, (0.5, 0.5, 0.5))
    plan.env = dataclasses.replace(plan.env, props=[far, near])
    rgb, owner, geom_map, depth, backdrop, model, data = _render(plan, cfg)
    photo = np.zeros_like(rgb)
    photo[..., 1] = 255  # pure green: what shows the photo is exactly this (away from edges and shadows)
    out = backdrop.composite(rgb, photo, owner, geom_map, depth, plan.cameras[0], model, data)
    geom = np.where(geom_map < model.ngeom, geom_map, -1)  # skins (people) are parts past the geoms
    bodies = model.geom_bodyid[np.clip(geom, 0, None)]
    names = {b: mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in np.unique(bodies)}
    far_px = (geom >= 0) & np.isin(bodies, [b for b, n in names.items() if n == "prop0_car"])
    near_px = (geom >= 0) & np.isin(bodies, [b for b, n in names.items() if n == "prop1_planter"])
    assert far_px.sum() > 50 and near_px.sum() > 50, "both props are in view"
    green = np.all(out == (0, 255, 0), axis=-1)
    assert green[far_px].mean() > 0.95, "the car behind the person shows the photo"
    assert green[near_px].mean() < 0.05, "the planter in front of the person stays rendered"
    assert not green[owner >= 0].any(), "the person stays rendered"


@pytest.mark.slow
def test_the_shadows_of_the_people_fall_on_the_photo_under_a_low_sun():
    cfg = load_scenario("circle", SETS + ["actors.count=[2, 2]", "camera.height_m=[2.5, 2.5]", "render.width=320",
                                          "render.height=240", "actors.circle_radius_m=[1.5, 1.5]"])
    plan = plan_episode(cfg, 7, 0, 0)
    rgb, owner, geom_map, depth, backdrop, model, data = _render(plan, cfg)
    photo = np.full_like(rgb, 200)
    out = backdrop.composite(rgb, photo, owner, geom_map, depth, plan.cameras[0], model, data)
    ground = _ground_away_from_people(owner)  # no props: the ground and the facades
    darker = ground & (out.max(axis=-1) < 170)
    assert darker.sum() > 300, "the people's shadows darken the photo"
    assert (ground & (out.max(axis=-1) >= 199)).mean() > 0.5 * ground.mean(), "the lit ground is the photo as it is"
    plan.env = dataclasses.replace(plan.env, shadows=False)
    rgb, owner, geom_map, depth, backdrop, model, data = _render(plan, cfg)
    out = backdrop.composite(rgb, photo, owner, geom_map, depth, plan.cameras[0], model, data)
    assert not (_ground_away_from_people(owner) & (out.max(axis=-1) < 170)).any(), "no shadows: the photo as it is"


def test_backdrops_are_only_the_photos_with_ground_to_stand_on(tmp_path):
    s = load_photo_set(str(PHOTOS))
    assert len(s.backdrops) >= 150 and set(s.backdrops) <= set(s.backgrounds)
    assert s.no_ground and not s.no_ground & set(s.backdrops)
    assert "single/budgie_lake_sherburne.jpg" in s.no_ground  # a lake in front: no one stands on it
    cfg = load_scenario("circle", SETS)
    plan = plan_episode(cfg, 1, 0, 0)
    names = set()
    for k in range(40):
        p = dataclasses.replace(plan, env=dataclasses.replace(plan.env, photo_textures={}))
        _photos(cfg, p, stream_rng(k, 0, 0, "photos"))
        names.add(p.background_names[0])
    assert names <= set(s.backdrops) and len(names) > 20
    # a folder without SOURCES.md: every photo is a backdrop
    import cv2

    for name in ("a.jpg", "b.png"):
        cv2.imwrite(str(tmp_path / name), np.full((40, 60, 3), 90, np.uint8))
    plain = load_photo_set(str(tmp_path))
    assert plain.backdrops == plain.backgrounds == ("a.jpg", "b.png")


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["backdrop", "world"])
def test_photo_modes_keep_the_labels_of_the_same_seed(tmp_path, mode):
    """The pixels-only promise, per mode, on c01 (street: sidewalks, cars, buildings)."""
    import h5py

    from simgen.generate.job import run_render

    tiny = ["render.width=96", "render.height=72", "shards=1", "episodes_per_shard=1", "frames_per_episode=2",
            "labels.min_visible_pixels=10", "labels.min_visible_joints=3"]
    run_render(load_scenario("c01", tiny + [f"environment.photo_modes={{{mode}: 1.0}}"]), 4, tmp_path / "on",
               quiet=True)
    run_render(load_scenario("c01", tiny + ["environment.backgrounds_dir=null"]), 4, tmp_path / "off", quiet=True)
    keys = ("persons/joints_2d", "persons/bbox", "persons/joint_occluded", "persons/joint_in_frame")
    with h5py.File(tmp_path / "on" / "shards" / "000000.h5") as a, h5py.File(tmp_path / "off" / "shards" /
                                                                              "000000.h5") as b:
        for k in keys:
            assert a[k][()].tobytes() == b[k][()].tobytes(), k
