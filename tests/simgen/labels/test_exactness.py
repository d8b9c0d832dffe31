"""Exactness of the rendered labels: projection vs rendered markers, orientation under rotation, occlusion
flags vs an independent ray test (mj_ray for geoms, the numpy-skinned triangles for skins), on both body models:
the lofted meshes and the skinned Anny bodies."""

import mujoco
import numpy as np
import pytest

from pedrec.geometry import angular_error, body_phi_from_joints, project
from pedrec.skeleton import JOINT_INDEX, NUM_JOINTS
from simgen.generate.episode import CAMERA_NAME, ActorPlan, EpisodePlan, actor_infos, build_scene, pose_frame
from simgen.humanoid.bodies import body_model as body_model_entry
from simgen.humanoid.frames import body_forward, head_forward
from simgen.humanoid.joints import ACTOR_NQ, HINGE_NAMES, actor_qpos_slice
from simgen.labels.labeler import LabelSettings, label_actor, owner_maps
from simgen.labels.raycheck import RayTester, geom_owners, ray_visibility
from simgen.labels.skin_hits import SkinFrame
from simgen.render.effects import CameraEffects
from simgen.render.renderer import FrameRenderer, RenderSettings
from simgen.scene.camera import CameraPose, look_at, xmat_to_quat
from simgen.scene.world import EnvironmentParams, Prop

W, H = 640, 480
#: Supersampling of the marker renders: a 2x frame puts ~40 pixels on a marker, enough for a 0.1 px centroid.
MARKER_SS = 2


@pytest.fixture(params=["anny", "lofted"])  # Anny with simgen.humanoid.looks: hair, hats, bags too
def body_model(request):
    return request.param


def _plan(env, n_actors, frames, placer, cam_fn, body_model="lofted"):
    actors = [
        ActorPlan(
            f"p{k}/",
            k,
            body_model_entry(body_model).sample_body(k + 3),
            body_model_entry(body_model).sample_appearance(k, None),
            np.zeros((frames, ACTOR_NQ)),
            ["stand"] * frames,
            k,
            k,
        )
        for k in range(n_actors)
    ]
    plan = EpisodePlan(0, env, actors, [cam_fn(t) for t in range(frames)], [CameraEffects()] * frames)
    model = build_scene(plan)
    for k, a in enumerate(actors):
        q0 = model.qpos0[actor_qpos_slice(model, a.prefix)].copy()
        for t in range(frames):
            a.qpos[t] = placer(k, t, q0.copy())
    return plan, model


def _yaw(q, deg):
    a = np.radians(deg)
    q[3:7] = [np.cos(a / 2), 0, 0, np.sin(a / 2)]
    return q


def _label(plan, model, data, t, infos, renderer, use_rays=True, diagnostics=None):
    pose_frame(model, data, plan, t)
    rgb, seg, depth = renderer.render(data, CAMERA_NAME)
    owner, geom_map = owner_maps(model, seg, infos)
    skins = SkinFrame(model, renderer.skin_vertices()) if model.nskin else None
    rays = RayTester(model, data, plan.cameras[t], geom_owners(model, infos), skins) if use_rays else None
    out = []
    for a, info in zip(plan.actors, infos, strict=True):
        diag = {} if diagnostics is not None else None
        forward, head = body_forward(model, data, a.prefix), head_forward(model, data, a.prefix)
        settings = LabelSettings(1, 1)
        out.append(
            label_actor(
                model, data, info, plan.cameras[t], forward, head, owner, geom_map, depth, settings, rays, diag, skins
            )
        )
        if diagnostics is not None:
            diagnostics.append(diag.get("edge"))
    return out


@pytest.mark.slow
def test_projection_matches_rendered_markers(body_model):
    pos = np.array([0.3, -3.2, 1.2])
    cam = CameraPose(pos, look_at(pos, [0.0, 0.0, 1.0]), 55.0, W, H)
    plan, model = _plan(
        EnvironmentParams(layout="plaza", shadows=False),
        1,
        2,
        lambda k, t, q: _yaw(q, 60 + 90 * t),
        lambda t: cam,
        body_model,
    )
    data = mujoco.MjData(model)
    # A scene with just one marker sphere and the same camera; the marker is moved onto each joint site.
    spec = mujoco.MjSpec()
    spec.stat.extent = 10.0  # clip planes scale with the extent
    marker = spec.worldbody.add_body(name="marker", mocap=True)
    marker.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.012, 0, 0], rgba=[1, 0, 0, 1])
    spec.worldbody.add_camera(name=CAMERA_NAME, pos=pos, quat=xmat_to_quat(cam.xmat), fovy=cam.fovy)
    mmodel = spec.compile()
    mdata = mujoco.MjData(mmodel)
    errors = []
    with FrameRenderer(mmodel, RenderSettings(W * MARKER_SS, H * MARKER_SS, shadow_size=0, depth=False)) as r:
        for t in range(2):
            pose_frame(model, data, plan, t)
            sites = data.site_xpos[actor_infos(model, plan)[0].site_ids].copy()
            uv = project(cam.world_to_cam_mm(sites), cam.K)
            for j in range(NUM_JOINTS):
                mdata.mocap_pos[0] = sites[j]
                mujoco.mj_kinematics(mmodel, mdata)
                mujoco.mj_camlight(mmodel, mdata)
                _, seg, _ = r.render(mdata, CAMERA_NAME)
                rows, cols = np.nonzero(seg[..., 0] == 0)
                assert rows.size > 20, f"marker of joint {j} not rendered"
                centroid = np.array([cols.mean() + 0.5, rows.mean() + 0.5]) / MARKER_SS
                errors.append(np.linalg.norm(centroid - uv[j]))
    rms = float(np.sqrt(np.mean(np.square(errors))))
    assert rms < 0.25, f"projection vs rendered marker RMS {rms:.3f} px"


def test_rotating_actor_changes_phi_by_exactly_d_and_head_tilt_raises_theta(body_model):
    pos = np.array([0.0, -6.0, 1.0])
    cam = CameraPose(pos, look_at(pos, [0.0, 0.0, 1.0]), 50.0, W, H)  # level camera: world up = camera up
    yaws = [10.0, 47.0, 133.5, 250.0, 359.0]
    flex = HINGE_NAMES.index("head_flex") + 7

    def placer(k, t, q):
        q = _yaw(q, yaws[min(t, len(yaws) - 1)])
        if t == len(yaws):
            q[flex] = np.radians(25.0)  # tilt the head down
        return q

    plan, model = _plan(
        EnvironmentParams(layout="plaza", shadows=False), 1, len(yaws) + 1, placer, lambda t: cam, body_model
    )
    data = mujoco.MjData(model)
    infos = actor_infos(model, plan)
    with FrameRenderer(model, RenderSettings(W, H, shadow_size=0)) as r:
        recs = [_label(plan, model, data, t, infos, r)[0] for t in range(len(yaws) + 1)]
    phis = np.array([rec["body_orientation"][1] for rec in recs[: len(yaws)]])
    for i in range(1, len(yaws)):
        d = yaws[i] - yaws[0]
        assert angular_error(phis[i] - phis[0], d) < 0.01
    # Facing +x in the world, seen from -y: the person faces image-right (phi 0) when yaw = 0.
    assert angular_error(phis[0], yaws[0]) < 0.01
    # The geometric read-out of the labelled joints agrees with the root's forward vector on an upright body.
    from_joints = body_phi_from_joints(np.stack([rec["joints_3d"] for rec in recs[: len(yaws)]]))
    assert np.max(angular_error(from_joints, phis)) < 5.0, (from_joints, phis)
    assert recs[-1]["head_orientation"][0] > recs[len(yaws) - 1]["head_orientation"][0] + 10.0
    assert recs[-1]["body_orientation"][0] == pytest.approx(recs[len(yaws) - 1]["body_orientation"][0], abs=1e-6)


@pytest.mark.slow
def test_occlusion_flags_agree_with_ray_test(body_model):
    props = [
        Prop("car", 1.5, 2.0, 0.0, 1.0, (0.6, 0.1, 0.1)),
        Prop("pole", -0.8, 1.2),
        Prop("bin", 0.4, 1.0),
        Prop("tree", -2.5, 3.5),
    ]
    env = EnvironmentParams(layout="street", props=props, shadows=False)
    frames = 8
    rng = np.random.default_rng(0)
    limits = body_model_entry("lofted").sample_body(0).joint_limits

    def placer(k, t, q):
        q[0] = -1.6 + 1.1 * k + 0.35 * t
        q[1] = 3.0 + 0.9 * (k % 2)
        for i, name in enumerate(HINGE_NAMES):  # varied limb poses, not only the rest pose
            lo, hi = np.radians(limits[name.replace("left_", "").replace("right_", "")])
            q[7 + i] = 0.4 * rng.uniform(lo, hi)
        return _yaw(q, 40.0 * t + 70 * k)

    def cam_fn(t):
        pos = np.array([-0.5 + 0.4 * t, -4.0, 1.0 + 0.1 * t])
        return CameraPose(pos, look_at(pos, [0.0, 3.0, 0.8]), 60.0, W, H)

    plan, model = _plan(env, 4, frames, placer, cam_fn, body_model)
    data = mujoco.MjData(model)
    infos = actor_infos(model, plan)
    agree = total = occluded = self_occluded = edges = pixel_agree = pixel_total = 0
    with FrameRenderer(model, RenderSettings(W, H, shadow_size=0)) as r:
        for t in range(frames):
            edge_masks: list = []
            recs = _label(plan, model, data, t, infos, r, diagnostics=edge_masks)
            pixel_only = _label(plan, model, data, t, infos, r, use_rays=False)
            for info, rec, pix, edge in zip(infos, recs, pixel_only, edge_masks, strict=True):
                if rec is None:
                    continue
                ray = ray_visibility(model, data, info, infos, plan.cameras[t])
                m = rec["joint_in_frame"]
                assert np.array_equal(m, ray.in_frame)
                same = (rec["joint_occluded"] == ray.occluded) & (rec["joint_self_occluded"] == ray.self_occluded)
                agree += int(same[m].sum())
                total += int(m.sum())
                edges += int(edge[m].sum())
                occluded += int(rec["joint_occluded"][m].sum())
                self_occluded += int(rec["joint_self_occluded"][m].sum())
                # The depth/segmentation test alone, on joints whose pixel neighbourhood is unambiguous:
                inner = m & ~edge
                same_pix = (pix["joint_occluded"] == ray.occluded) & (pix["joint_self_occluded"] == ray.self_occluded)
                pixel_agree += int(same_pix[inner].sum())
                pixel_total += int(inner.sum())
    assert total > 300
    assert occluded > 10 and self_occluded > 10, "the scene must actually exercise both kinds of occlusion"
    assert agree / total >= 0.99, f"labels agree with mj_ray on {agree}/{total} joints"
    assert pixel_agree / pixel_total >= 0.995, f"depth/segmentation alone agrees on {pixel_agree}/{pixel_total}"
    assert edges / total < 0.15, f"{edges}/{total} joints needed a ray: the maps should decide most joints"


def test_nose_hidden_from_behind(body_model):
    pos = np.array([0.0, -4.0, 1.5])
    cam = CameraPose(pos, look_at(pos, [0.0, 0.0, 1.2]), 50.0, W, H)
    # yaw 90: facing +y, away from the camera -> the face joints are self-occluded, the back ones visible
    plan, model = _plan(
        EnvironmentParams(layout="plaza", shadows=False),
        1,
        2,
        lambda k, t, q: _yaw(q, 90.0 if t == 0 else -90.0),
        lambda t: cam,
        body_model,
    )
    data = mujoco.MjData(model)
    infos = actor_infos(model, plan)
    with FrameRenderer(model, RenderSettings(W, H, shadow_size=0)) as r:
        back, front = (_label(plan, model, data, t, infos, r)[0] for t in range(2))
    nose = JOINT_INDEX["nose"]
    assert back["joint_self_occluded"][nose] and not back["joint_occluded"][nose]
    assert not front["joint_self_occluded"][nose] and not front["joint_occluded"][nose]
    assert back["body_orientation"][1] == pytest.approx(90.0, abs=3.0)  # facing away from the camera
    assert front["body_orientation"][1] == pytest.approx(270.0, abs=3.0)
