"""MuJoCo humanoids: skeleton, joint table, body models (lofted, Anny), MJCF builder, appearance, body/head frames.

Importing this package does not import mujoco (the builders import it when called), so a worker can
still choose its GL backend first (``simgen.render.backend.configure_backend``).
"""

from simgen.humanoid.bodies import BODY_MODELS, BodyModel, body_model, skeleton_of
from simgen.humanoid.bodies.anny import AnnyBody, sample_anny_body
from simgen.humanoid.bodies.lofted import Appearance, BodyParams, Garment, dimensions, sample_appearance, sample_body
from simgen.humanoid.frames import body_forward, body_up, head_forward, head_up, pedrec_joints_world
from simgen.humanoid.joints import ACTOR_NQ, HINGE_NAMES, actor_qpos_slice, hinge_qpos_addresses
from simgen.humanoid.mjcf import actor_spec, add_actor, build_model, humanoid_xml, scene_spec

__all__ = [
    "ACTOR_NQ",
    "BODY_MODELS",
    "AnnyBody",
    "BodyModel",
    "body_model",
    "sample_anny_body",
    "skeleton_of",
    "HINGE_NAMES",
    "Appearance",
    "BodyParams",
    "Garment",
    "actor_qpos_slice",
    "actor_spec",
    "add_actor",
    "body_forward",
    "body_up",
    "build_model",
    "dimensions",
    "head_forward",
    "head_up",
    "hinge_qpos_addresses",
    "humanoid_xml",
    "pedrec_joints_world",
    "sample_appearance",
    "sample_body",
    "scene_spec",
]
