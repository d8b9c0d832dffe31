"""Trips and falls simulated with MuJoCo dynamics, starting from the kinematic (retargeted) motion.

At the trip the actor keeps the position and velocity of its kinematic motion, one foot is stopped (the
trip), and from then on the body moves under gravity and contact with the ground: the hinges hold the
pose at the trip with a muscle tone that fades, so the person pitches forward and comes to rest on the
floor. Collision geoms (capsules, boxes) collide with the floor only, as in the humanoid model.
"""

from __future__ import annotations

import mujoco
import numpy as np

from simgen.humanoid.bodies import Body
from simgen.humanoid.joints import ACTOR_NQ, ROOT_JOINT_NAME
from simgen.humanoid.mjcf import actor_spec

TIMESTEP = 0.002
PREFIX = "a/"


def _quat_diff_to_angvel(q0: np.ndarray, q1: np.ndarray, dt: float) -> np.ndarray:
    """World angular velocity taking unit quaternion q0 to q1 in dt (wxyz)."""
    res = np.zeros(3)
    mujoco.mju_subQuat(res, q1, q0)  # body-frame rotation vector from q0 to q1
    local = res / dt
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, q0)
    return R.reshape(3, 3) @ local


def fall_model(body: Body) -> mujoco.MjModel:
    """One humanoid (collision geoms, no visuals) on a floor plane, for dynamics."""
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    spec.option.timestep = TIMESTEP
    floor = spec.worldbody.add_geom()
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [50.0, 50.0, 0.1]
    floor.contype = floor.conaffinity = 1
    frame = spec.worldbody.add_frame()
    spec.attach(actor_spec(body, visual=False), prefix=PREFIX, frame=frame)
    return spec.compile()


def simulate_fall(
    body: Body,
    before: np.ndarray,
    dt_before: float,
    frame_dt: float,
    n_frames: int,
    rng: np.random.Generator,
    ground_z: float = 0.0,
) -> np.ndarray:
    """qpos (n_frames, ACTOR_NQ) of a trip-and-fall following the kinematic frames `before` (>= 2 rows, spaced
    `dt_before` s): frame 0 is one `frame_dt` after the last kinematic frame. Coordinates are the world's; the
    walking surface is at `ground_z`."""
    if len(before) < 2:
        raise ValueError("simulate_fall needs at least two kinematic frames before the trip")
    model = fall_model(body)
    data = mujoco.MjData(model)
    jid = model.joint(f"{PREFIX}{ROOT_JOINT_NAME}").id
    qa, va = int(model.jnt_qposadr[jid]), int(model.jnt_dofadr[jid])
    q_prev, q_now = before[-2].copy(), before[-1].copy()
    q_prev[2] -= ground_z
    q_now[2] -= ground_z
    data.qpos[qa : qa + ACTOR_NQ] = q_now
    vel = np.zeros(model.nv)
    vel[va : va + 3] = (q_now[:3] - q_prev[:3]) / dt_before
    vel[va + 3 : va + 6] = _quat_diff_to_angvel(q_prev[3:7], q_now[3:7], dt_before)
    vel[va + 6 : va + 6 + ACTOR_NQ - 7] = (q_now[7:] - q_prev[7:]) / dt_before
    # the trip: the body pitches forward over a stopped foot, the hips keep going
    forward = vel[va : va + 2] / max(np.linalg.norm(vel[va : va + 2]), 1e-6)
    vel[va : va + 2] += forward * rng.uniform(0.3, 0.9)
    data.qvel[:] = vel
    # hold the trip pose with a fading muscle tone (passive springs on every hinge)
    hinge = np.array([j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE])
    model.qpos_spring[model.jnt_qposadr[hinge]] = q_now[7:]
    tone0 = rng.uniform(20.0, 60.0) * body.mass / 70.0
    mujoco.mj_forward(model, data)
    out = np.empty((n_frames, ACTOR_NQ))
    steps_per_frame = max(1, int(round(frame_dt / TIMESTEP)))
    t = 0.0
    for k in range(n_frames):
        for _ in range(steps_per_frame):
            model.jnt_stiffness[hinge] = tone0 * np.exp(-t / 0.5)
            mujoco.mj_step(model, data)
            t += TIMESTEP
        q = data.qpos[qa : qa + ACTOR_NQ].copy()
        if not np.all(np.isfinite(q)):
            raise RuntimeError("fall simulation diverged")
        q[2] += ground_z
        out[k] = q
    return out
