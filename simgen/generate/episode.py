"""One episode: a planned scene (world, actors with trajectories, camera path) rendered and labelled.

An EpisodePlan is pure data (what happens); render_episode turns it into frames and person records of
a shard. Scenarios (simgen.generate.plan) only make plans, so every scenario shares one exact labeller.
Photos (simgen.render.composite) and camera effects (simgen.render.effects) act on pixels only, after labelling.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

from pedrec.dataset.imageio import encode_image
from pedrec.dataset.writer import ShardWriter
from simgen.humanoid.bodies import Body
from simgen.humanoid.frames import body_forward, head_forward
from simgen.humanoid.joints import actor_qpos_slice
from simgen.humanoid.mjcf import add_actor
from simgen.labels.labeler import ActorInfo, LabelSettings, actor_info, label_actor, owner_maps
from simgen.labels.raycheck import RayTester, geom_owners
from simgen.labels.skin_hits import SkinFrame
from simgen.render.composite import Backdrop, composite_sky
from simgen.render.effects import CameraEffects, apply_effects
from simgen.render.flow import FlowField
from simgen.render.renderer import FrameRenderer, RenderSettings
from simgen.scene.camera import CameraPose, xmat_to_quat
from simgen.scene.lighting import sun_position
from simgen.scene.world import EnvironmentParams, add_environment

CAMERA_NAME = "datacam"
VISIBLE_GEOM_GROUPS = (0, 1, 2)  # MuJoCo's default visible groups; the humanoid's collision geoms sit in 3


@dataclass
class ActorPlan:
    prefix: str  # element name prefix, e.g. "p0/"
    track_id: int
    body: Body  # lofted BodyParams or AnnyBody
    appearance: object  # Appearance (lofted, or the Anny fallback) or a looks Look
    qpos: np.ndarray  # (T, ACTOR_NQ) world-frame trajectory, one row per rendered frame
    actions: list[str]  # (T,) action label per rendered frame
    body_id: int = 0
    appearance_id: int = 0


@dataclass
class EpisodePlan:
    scene_id: int
    env: EnvironmentParams
    actors: list[ActorPlan]
    cameras: list[CameraPose]  # (T,) per rendered frame
    sensor: list[CameraEffects]  # (T,) per rendered frame
    frame_indices: list[int] = field(default_factory=list)  # (T,) frame numbers within the scene
    backgrounds: list[np.ndarray | None] = field(default_factory=list)  # (T,) frame-sized photo view per frame
    background_mode: str = ""  # "backdrop" (people on the photo), "sky" (photo where nothing is drawn) or ""
    background_names: list[str] = field(default_factory=list)  # (T,) frames/background: photo path in its set
    camera_continuous: bool = False  # the camera moves smoothly between frames (its motion blurs the frame)
    frame_dt: float = 0.0  # s per frame index (1 / fps); 0 = no motion blur

    @property
    def num_frames(self) -> int:
        return len(self.cameras)


def build_scene(plan: EpisodePlan) -> mujoco.MjModel:
    """Compile the episode's world with its actors and the data camera."""
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    add_environment(spec, plan.env)
    for a in plan.actors:
        add_actor(spec, a.body, a.appearance, prefix=a.prefix)
    cam = spec.worldbody.add_camera()
    cam.name = CAMERA_NAME
    cam.fovy = 45.0
    return spec.compile()


def actor_infos(model: mujoco.MjModel, plan: EpisodePlan) -> list[ActorInfo]:
    return [
        actor_info(
            model,
            a.prefix,
            a.track_id,
            body_id=a.body_id,
            appearance_id=a.appearance_id,
            body_height_mm=a.body.height * 1000.0,
            visible_groups=VISIBLE_GEOM_GROUPS,
        )
        for a in plan.actors
    ]


def actor_geoms(model: mujoco.MjModel, info: ActorInfo) -> np.ndarray:
    """Every geom of an actor, drawn or not (its colliders bound the body for lofted and skinned bodies alike)."""
    root = model.body_rootid[info.root_body]
    return np.flatnonzero(model.body_rootid[model.geom_bodyid] == root)


def pose_frame(model: mujoco.MjModel, data: mujoco.MjData, plan: EpisodePlan, t: int) -> None:
    """Set every actor's qpos and the camera of frame t, then run forward kinematics."""
    for a in plan.actors:
        data.qpos[actor_qpos_slice(model, a.prefix)] = a.qpos[t]
    cam = plan.cameras[t]
    cid = model.camera(CAMERA_NAME).id
    model.cam_pos[cid] = cam.position
    model.cam_quat[cid] = xmat_to_quat(cam.xmat)
    model.cam_fovy[cid] = cam.fovy
    sun = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_LIGHT, "sun")
    if sun >= 0:  # the sun's shadow map follows the camera (light only)
        model.light_pos[sun] = sun_position(model.light_dir[sun], cam.position, -np.asarray(cam.xmat)[:, 2])
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    mujoco.mj_camlight(model, data)


def render_episode(
    plan: EpisodePlan,
    writer: ShardWriter,
    render: RenderSettings,
    labels: LabelSettings,
    actions: list[str],
    image_format: str = "jpg",
    store_depth: bool = False,
    store_segmentation: bool = False,
    on_frame: Callable[[int], None] | None = None,
) -> int:
    """Render and label every frame of `plan` into `writer`; returns the number of person records."""
    model = build_scene(plan)
    data = mujoco.MjData(model)
    infos = actor_infos(model, plan)
    action_id = {name: i for i, name in enumerate(actions)}
    owners = geom_owners(model, infos)
    records = 0
    flows = FlowField.for_plan(model, data, plan, pose_frame) if _needs_flow(plan) else None
    backdrop = None
    if plan.background_mode == "backdrop":
        pose_frame(model, data, plan, 0)
        backdrop = Backdrop(model, data, [actor_geoms(model, i) for i in infos], plan.env.sun_dir, plan.env.shadows)
    with FrameRenderer(model, render) as renderer:
        for t in range(plan.num_frames):
            pose_frame(model, data, plan, t)
            cam = plan.cameras[t]
            rgb, seg, depth = renderer.render(data, CAMERA_NAME)
            owner, geom_map = owner_maps(model, seg, infos)
            skins = SkinFrame(model, renderer.skin_vertices()) if model.nskin else None
            rays = RayTester(model, data, cam, owners, skins)
            people = []
            for a, info in zip(plan.actors, infos, strict=True):
                rec = label_actor(
                    model,
                    data,
                    info,
                    cam,
                    body_forward(model, data, a.prefix),
                    head_forward(model, data, a.prefix),
                    owner,
                    geom_map,
                    depth,
                    labels,
                    rays,
                    skins=skins,
                )
                if rec is not None:
                    rec["action"] = action_id[a.actions[t]]
                    people.append(rec)
            image = rgb
            if backdrop is not None:
                image = backdrop.composite(rgb, plan.backgrounds[t], owner, geom_map, depth, cam, model, data)
            elif plan.background_mode == "sky":
                image = composite_sky(rgb, plan.backgrounds[t], owner)
            blur = flows is not None and plan.sensor[t].exposure_time_s > 0
            flow = flows.frame(t, geom_map, depth) if blur else None
            image = apply_effects(image, plan.sensor[t], flow)
            extra = {}
            if store_depth:
                extra["depth"] = encode_image(np.clip(depth * 1000.0, 0, 65535).astype(np.uint16), "png")
            if store_segmentation:
                extra["segmentation"] = encode_image(np.clip(owner + 1, 0, 65535).astype(np.uint16), "png")
            quality = plan.sensor[t].jpeg_quality
            frame = writer.add_frame(
                image=encode_image(image, image_format, jpeg_quality=quality),
                width=cam.width,
                height=cam.height,
                K=cam.K,
                cam_to_world=cam.cam_to_world_mm(),
                scene_id=plan.scene_id,
                frame_index=plan.frame_indices[t] if plan.frame_indices else t,
                background=plan.background_names[t] if plan.background_names else "",
                **extra,
            )
            for rec in people:
                writer.add_person(frame=frame, **rec)
            records += len(people)
            if on_frame is not None:
                on_frame(len(people))
    return records


def _needs_flow(plan: EpisodePlan) -> bool:
    return plan.frame_dt > 0 and plan.num_frames > 1 and any(fx.exposure_time_s > 0 for fx in plan.sensor)
