"""Per-frame differential IK with mink on a model of one humanoid (no visual meshes, same kinematics).

Tasks: one stacked position task on the mapped PedRec sites, mink FrameTasks on the pelvis (pose), chest and head
(orientation), a weak posture task for the otherwise free DOFs (wrists, toes); mink's ConfigurationLimit keeps every
hinge inside its range. Each frame starts from the previous solution with the root moved onto the frame's pelvis
target, then runs a few Gauss-Newton steps (dt = 1, gain 1).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from pedrec.skeleton import JOINT_NAMES
from simgen.humanoid.bodies import Body, body_to_dict
from simgen.humanoid.frames import pedrec_site_ids
from simgen.humanoid.joints import ACTOR_NQ
from simgen.retarget.targets import HumanoidRest, SourceTargets

#: IK weights: position cost per metre, orientation cost per radian.
POSITION_COST = 1.0
END_POSITION_COST = 0.5  # hand and foot ends: short, noisy bones in most rigs
PELVIS_ORIENTATION_COST = 1.0
TORSO_ORIENTATION_COST = 0.4
HEAD_ORIENTATION_COST = 0.6
POSTURE_COST = 0.02
DAMPING = 1e-4
SOLVER = "daqp"
RESTART_M = 0.05  # a site farther than this from its target after the warm-started steps triggers a restart

_MODEL_CACHE: OrderedDict[str, object] = OrderedDict()


def ik_model(body: Body) -> object:
    """A compiled MjModel of one humanoid without visual meshes (kinematics, sites and collision geoms only)."""

    from simgen.humanoid.mjcf import actor_spec

    key = repr(sorted(body_to_dict(body).items()))
    if key in _MODEL_CACHE:
        _MODEL_CACHE.move_to_end(key)
        return _MODEL_CACHE[key]
    model = actor_spec(body, visual=False).compile()
    _MODEL_CACHE[key] = model
    while len(_MODEL_CACHE) > 8:
        _MODEL_CACHE.popitem(last=False)
    return model


def humanoid_rest(model: object) -> HumanoidRest:
    """PedRec site positions of the rest pose with the pelvis at the origin."""
    import mujoco

    data = mujoco.MjData(model)
    data.qpos[:] = 0.0
    data.qpos[3] = 1.0
    mujoco.mj_kinematics(model, data)
    return HumanoidRest(np.array(data.site_xpos[pedrec_site_ids(model, "")]))


def _stacked_site_task(model: object, site_ids: np.ndarray, costs: np.ndarray) -> object:
    import mink
    import mujoco

    class SitePositionsTask(mink.Task):
        """Positions of several sites at once: error (3N,) = current - target, one mj_jacSite per site."""

        def __init__(self) -> None:
            super().__init__(cost=np.repeat(costs, 3), gain=1.0, lm_damping=0.0)
            self.site_ids = np.asarray(site_ids)
            self.targets = np.zeros((len(site_ids), 3))
            self._jac = np.zeros((3 * len(site_ids), model.nv))

        def compute_error(self, configuration: object) -> np.ndarray:
            return (configuration.data.site_xpos[self.site_ids] - self.targets).ravel()

        def compute_jacobian(self, configuration: object) -> np.ndarray:
            for i, sid in enumerate(self.site_ids):
                mujoco.mj_jacSite(model, configuration.data, self._jac[3 * i : 3 * i + 3], None, int(sid))
            return self._jac

    return SitePositionsTask()


def _rot(axis: tuple[float, float, float], angle: float) -> np.ndarray:
    x, y, z = axis
    c, s = np.cos(angle), np.sin(angle)
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def _limb_angles(parent: np.ndarray, d1: np.ndarray, d2: np.ndarray, leg: bool, side: str) -> tuple[float, ...]:
    """Closed-form (flex, abd, rot, bend) of a shoulder+elbow or hip+knee whose rest limb points down (-z):
    d1, d2 are the world directions of the upper and lower segment, ``parent`` the parent body's rotation."""
    sg = 1.0 if side == "left" else -1.0
    d = parent.T @ d1
    abd = float(np.arcsin(np.clip(sg * d[1], -1.0, 1.0)))
    flex = float(np.arctan2(d[0], -d[2]))
    r_fa = _rot((0.0, -1.0, 0.0), flex) @ _rot((sg, 0.0, 0.0), abd)
    u = r_fa.T @ parent.T @ d2
    bend = float(np.arccos(np.clip(-u[2], -1.0, 1.0)))
    if bend < 1e-3:
        return flex, abd, 0.0, bend
    # the elbow bends the forearm towards +x of the upper arm, the knee the shin towards -x
    rot = float(np.arctan2(sg * u[1], u[0])) if not leg else float(np.arctan2(-sg * u[1], -u[0]))
    return flex, abd, rot, bend


def analytic_guess(targets: SourceTargets, t: int, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Hinge angles (NUM_HINGES,) of frame t from the target limb directions (spine, neck and head at 0): a start
    for the IK that avoids the local minima a rest-pose start falls into (e.g. an arm swung forward instead of
    sideways)."""
    from simgen.humanoid.joints import HINGE_NAMES

    p = targets.positions
    q = np.zeros(len(HINGE_NAMES))
    index = {n: i for i, n in enumerate(HINGE_NAMES)}

    def unit(a: str, b: str) -> np.ndarray:
        v = p[b][t] - p[a][t]
        return v / max(float(np.linalg.norm(v)), 1e-9)

    for side in ("left", "right"):
        for leg in (False, True):
            if leg:
                chain, frame, names = (
                    ("hip", "knee", "ankle"),
                    "pelvis",
                    ("hip_flex", "hip_abd", "hip_rot", "knee_flex"),
                )
            else:
                chain = ("shoulder", "elbow", "wrist")
                frame, names = "torso", ("shoulder_flex", "shoulder_abd", "shoulder_rot", "elbow_flex")
            a, b, c = (f"{side}_{j}" for j in chain)
            angles = _limb_angles(targets.frames[frame][t], unit(a, b), unit(b, c), leg, side)
            for n, v in zip(names, angles, strict=True):
                q[index[f"{side}_{n}"]] = v
    return np.clip(q, lo, hi)


@dataclass
class IKResult:
    """Per solved frame: qpos (T, ACTOR_NQ), PedRec sites (T, 26, 3), pelvis/head rotations (T, 3, 3), lowest
    collision-geometry point z (T,), all before the ground shift."""

    qpos: np.ndarray
    sites: np.ndarray
    pelvis: np.ndarray
    head: np.ndarray
    lowest_z: np.ndarray


class LowestPoint:
    """Lowest world z of a set of box/capsule/sphere/ellipsoid geoms (exact for these shapes); the static geom
    facts are read once."""

    def __init__(self, model: object, geom_ids: np.ndarray) -> None:
        import mujoco

        self.ids = np.asarray(geom_ids, dtype=np.int64)
        types = np.asarray(model.geom_type)[self.ids]
        self.size = np.array(model.geom_size)[self.ids]
        self.box = types == mujoco.mjtGeom.mjGEOM_BOX
        self.cap = types == mujoco.mjtGeom.mjGEOM_CAPSULE
        self.sph = types == mujoco.mjtGeom.mjGEOM_SPHERE
        self.ell = ~(self.box | self.cap | self.sph)

    def __call__(self, data: object) -> float:
        rz = data.geom_xmat[self.ids][:, 6:9]  # world z row of each geom frame
        pz = data.geom_xpos[self.ids, 2]
        sz = self.size
        low = np.empty(len(self.ids))
        b, c, s, e = self.box, self.cap, self.sph, self.ell
        low[b] = pz[b] - np.abs(rz[b] * sz[b]).sum(axis=1)
        low[c] = pz[c] - np.abs(rz[c, 2]) * sz[c, 1] - sz[c, 0]
        low[s] = pz[s] - sz[s, 0]
        low[e] = pz[e] - np.sqrt(((rz[e] * sz[e]) ** 2).sum(axis=1))
        return float(low.min())


def lowest_point_z(model: object, data: object, geom_ids: np.ndarray) -> float:
    """Lowest world z of the given box/capsule/sphere/ellipsoid geoms (exact for these shapes)."""
    return LowestPoint(model, geom_ids)(data)


def solve(
    model: object,
    targets: SourceTargets,
    iterations: int = 3,
    first_iterations: int = 25,
    max_extra_iterations: int = 20,
    tolerance_m: float = 0.015,
) -> IKResult:
    """Solve every frame of ``targets`` in order, warm-starting each from the previous one.

    After ``iterations`` steps (``first_iterations`` on the first frame) a frame gets up to
    ``max_extra_iterations`` more while a mapped site is farther than ``tolerance_m`` from its target and the
    steps still reduce that distance (large jumps between frames, e.g. from a T-pose frame into the motion)."""
    import mink

    from simgen.humanoid.joints import HINGE_NAMES
    from simgen.humanoid.mjcf import COLLISION_GROUP

    joints = [j for j in JOINT_NAMES if j in targets.positions and j != "hip_center"]
    all_sites = pedrec_site_ids(model, "")
    site_ids = np.array([all_sites[JOINT_NAMES.index(j)] for j in joints])
    costs = np.array([END_POSITION_COST if j.endswith("_end") else POSITION_COST for j in joints])
    sites_task = _stacked_site_task(model, site_ids, costs)
    pelvis_task = mink.FrameTask(
        "pelvis", "body", position_cost=POSITION_COST, orientation_cost=PELVIS_ORIENTATION_COST
    )
    torso_task = mink.FrameTask("chest", "body", position_cost=0.0, orientation_cost=TORSO_ORIENTATION_COST)
    head_task = mink.FrameTask("head", "body", position_cost=0.0, orientation_cost=HEAD_ORIENTATION_COST)
    posture = mink.PostureTask(model, cost=POSTURE_COST)
    q0 = np.zeros(model.nq)
    q0[3] = 1.0
    posture.set_target(q0)
    tasks = [sites_task, pelvis_task, torso_task, head_task, posture]
    limits = [mink.ConfigurationLimit(model, gain=0.95)]
    lo = np.asarray(model.jnt_range)[1:, 0]
    hi = np.asarray(model.jnt_range)[1:, 1]
    lowest = LowestPoint(model, np.flatnonzero(np.asarray(model.geom_group) == COLLISION_GROUP))
    pelvis_id = model.body("pelvis").id
    head_id = model.body("head").id

    n = len(targets.positions["hip_center"])
    qs = np.empty((n, ACTOR_NQ))
    sites = np.empty((n, len(JOINT_NAMES), 3))
    pel = np.empty((n, 3, 3))
    head = np.empty((n, 3, 3))
    low = np.empty(n)
    conf = mink.Configuration(model, q0)
    q = q0.copy()
    is_limb = np.array([("shoulder" in h or "elbow" in h or "hip_" in h or "knee" in h) for h in HINGE_NAMES])

    def _cost(c: object) -> float:
        e = sites_task.compute_error(c) * sites_task.cost
        return float(e @ e)

    def _iterate(c: object, q: np.ndarray, base: int) -> np.ndarray:
        worst = np.inf
        for k in range(base + max_extra_iterations):
            if k >= base:
                now = float(np.abs(sites_task.compute_error(c)).max())
                if now < tolerance_m or now > 0.95 * worst:
                    break
                worst = now
            v = mink.solve_ik(c, tasks, 1.0, SOLVER, damping=DAMPING, limits=limits)
            q = c.integrate(v, 1.0)
            np.clip(q[7:], lo, hi, out=q[7:])
            c.update(q)
        return q

    tgt_pos = np.stack([targets.positions[j] for j in joints], axis=1)
    for t in range(n):
        r_p = targets.frames["pelvis"][t]
        p_root = targets.positions["hip_center"][t]
        pelvis_task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(r_p), p_root))
        torso_task.set_target(
            mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(targets.frames["torso"][t]), p_root)
        )
        head_task.set_target(
            mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(targets.frames["head"][t]), p_root)
        )
        sites_task.targets = tgt_pos[t]
        # warm start: previous hinges (closed-form limb angles on the first frame), root on the pelvis target
        q[:3] = p_root
        q[3:7] = mink.SO3.from_matrix(r_p).wxyz
        if t == 0:
            q[7:] = analytic_guess(targets, t, lo, hi)
        conf.update(q)
        q = _iterate(conf, q, first_iterations if t == 0 else iterations)
        if t > 0 and float(np.abs(sites_task.compute_error(conf)).max()) > RESTART_M:
            # stuck (a fast motion or a local minimum): retry from the closed-form limb angles, keep the better
            cost_warm = _cost(conf)
            q_warm = q.copy()
            q[7:] = np.where(is_limb, analytic_guess(targets, t, lo, hi), q[7:])
            conf.update(q)
            q = _iterate(conf, q, first_iterations)
            if _cost(conf) > cost_warm:
                q = q_warm
                conf.update(q)
        d = conf.data
        qs[t] = q
        sites[t] = d.site_xpos[all_sites]
        pel[t] = d.xmat[pelvis_id].reshape(3, 3)
        head[t] = d.xmat[head_id].reshape(3, 3)
        low[t] = lowest(d)
    return IKResult(qs, sites, pel, head, low)
