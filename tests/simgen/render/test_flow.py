"""Image motion for motion blur: skinned (Anny) people move with their bones, like the lofted bodies' geoms."""

from __future__ import annotations

import mujoco
import numpy as np

from simgen.generate.episode import CAMERA_NAME, actor_infos, build_scene, pose_frame
from simgen.generate.plan import plan_episode
from simgen.labels.labeler import owner_maps
from simgen.render.flow import FlowField
from simgen.render.renderer import FrameRenderer, RenderSettings
from simgen.scene.scenario_config import load_scenario


def test_skinned_people_get_the_image_motion_of_their_bones():
    cfg = load_scenario("circle", [
        "render.width=160", "render.height=120", "frames_per_episode=3", "frame_stride=6", "actors.count=[1, 1]",
        "camera.distance_m=[3, 3.5]", "actors.circle_radius_m=[1.5, 1.5]", "humanoid.body_model=anny",
        "environment.backgrounds_dir=null",
    ])
    plan = plan_episode(cfg, 5, 0, 0)
    model = build_scene(plan)
    assert model.nskin > 0
    data = mujoco.MjData(model)
    flows = FlowField.for_plan(model, data, plan, pose_frame)
    assert flows.moving[model.ngeom :].any()  # the skins move
    infos = actor_infos(model, plan)
    with FrameRenderer(model, RenderSettings(width=160, height=120, shadow_size=0)) as renderer:
        pose_frame(model, data, plan, 1)
        _, seg, depth = renderer.render(data, CAMERA_NAME)
    owner, part = owner_maps(model, seg, infos)
    person = owner >= 0
    assert person.sum() > 50 and (part[person] >= model.ngeom).any()  # the person is drawn by its skins
    flow = flows.frame(1, part, depth)
    speed = np.linalg.norm(flow, axis=-1)
    assert np.all(np.isfinite(flow))
    assert np.median(speed[person]) > 1.0  # a walker moves across the image (px/s)
    assert np.all(speed[~person & (part < 0)] == 0.0)  # a static camera: nothing else moves
