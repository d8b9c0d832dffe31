"""The skeleton of a lofted body: joint centres, sites and collision geoms from its segment dimensions.

The collision geoms (capsules, boxes for the soles, an ellipsoid head) carry the anthropometric segment masses (de
Leva) and collide with the floor only. The PedRec sites lie strictly inside the body surface, so each projects
inside the person's silhouette from any view.
"""

from __future__ import annotations

from simgen.humanoid.bodies.lofted.params import BodyParams, dimensions
from simgen.humanoid.bodies.lofted.shapes import Sizes, face_x, side_sign
from simgen.humanoid.skeleton import MASS_SHARES, Collider, Skeleton, body_part


def lofted_skeleton(params: BodyParams) -> Skeleton:
    """The skeleton of a lofted body: joint centres, sites and collision geoms from its segment dimensions."""
    d = dimensions(params)
    sz = Sizes(d)
    offsets: dict[str, tuple[float, float, float]] = {
        "pelvis": (0.0, 0.0, d.hip_z),
        "lumbar": (0.0, 0.0, d.lumbar_dz),
        "chest": (0.0, 0.0, d.chest_dz),
        "neck": (0.0, 0.0, d.shoulder_dz),
        "head": (0.0, 0.0, d.neck),
    }
    sites: dict[str, tuple[str, tuple[float, float, float]]] = {
        "hip_center": ("pelvis", (0.0, 0.0, 0.0)),
        "spine_center": ("lumbar", (0.0, 0.0, 0.5 * d.torso - d.lumbar_dz)),
        "neck": ("neck", (0.0, 0.0, 0.0)),
    }
    cols: list[Collider] = []

    def col(name: str, body: str, kind: str, size, **kw) -> None:
        cols.append(Collider(name, body, kind, MASS_SHARES[body_part(body)] * d.mass, tuple(size), **kw))

    def trunk_capsule(body: str, half_width: float, radius: float, z: float) -> None:
        """A left-right capsule filling a trunk section (kept at least a little long for very round bodies)."""
        half = max(0.2 * radius, half_width - radius)
        col(body, body, "capsule", (radius, 0.0, 0.0), fromto=(0.0, -half, z, 0.0, half, z))

    trunk_capsule("pelvis", sz.hips, 0.9 * sz.pelvis_depth, 0.0)
    trunk_capsule("lumbar", sz.waist, 0.9 * sz.waist_depth, 0.5 * d.chest_dz)
    trunk_capsule("chest", sz.chest, 0.9 * sz.chest_depth, 0.55 * d.shoulder_dz)
    col("neck", "neck", "capsule", (0.8 * sz.neck, 0.0, 0.0), fromto=(0.0, 0.0, 0.0, 0.0, 0.0, d.neck))
    hh = d.head
    col("head", "head", "ellipsoid", (0.42 * hh, 0.31 * hh, 0.48 * hh), pos=(0.0, 0.0, 0.52 * hh))
    nose_x = face_x(0.40, 0.0)
    eye_x = face_x(0.55, 0.13) - 0.02  # the eye balls bulge 3% of the head height out of the face
    sites["nose"] = ("head", ((nose_x + 0.04) * hh, 0.0, 0.40 * hh))
    for side in ("left", "right"):
        sg = side_sign(side)
        sites[f"{side}_eye"] = ("head", ((eye_x + 0.01) * hh, sg * 0.13 * hh, 0.55 * hh))
        sites[f"{side}_ear"] = ("head", (-0.01 * hh, sg * 0.32 * hh, 0.5 * hh))
    sites["head_lower"] = ("head", (0.0, 0.0, 0.0))
    sites["head_upper"] = ("head", (-0.02 * hh, 0.0, 0.96 * hh))
    for side in ("left", "right"):
        sg = side_sign(side)
        ua, fa, hand = f"{side}_upper_arm", f"{side}_forearm", f"{side}_hand"
        offsets[ua] = (0.0, sg * d.shoulder_half, d.shoulder_dz - 0.012 * d.height)
        offsets[fa] = (0.0, 0.0, -d.upper_arm)
        offsets[hand] = (0.0, 0.0, -d.forearm)
        col(ua, ua, "capsule", (0.45 * (sz.ua_top + sz.elbow), 0, 0), fromto=(0, 0, 0, 0, 0, -d.upper_arm))
        col(fa, fa, "capsule", (0.45 * (sz.elbow + sz.wrist), 0, 0), fromto=(0, 0, 0, 0, 0, -d.forearm))
        col(hand, hand, "capsule", (0.8 * sz.hand_t, 0, 0), fromto=(0, 0, -0.15 * d.hand, 0, 0, -0.8 * d.hand))
        sites[f"{side}_shoulder"] = (ua, (0.0, 0.0, 0.0))
        sites[f"{side}_elbow"] = (fa, (0.0, 0.0, 0.0))
        sites[f"{side}_wrist"] = (hand, (0.0, 0.0, 0.0))
        sites[f"{side}_hand_end"] = (hand, (0.0, 0.0, -0.92 * d.hand))

        th, sh, foot, toes = (f"{side}_{b}" for b in ("thigh", "shin", "foot", "toes"))
        fl, az, w = d.foot, d.ankle_z, sz.foot_half_w
        ball = 0.56 * fl
        offsets[th] = (0.0, sg * d.hip_half, 0.0)
        offsets[sh] = (0.0, 0.0, -d.thigh)
        offsets[foot] = (0.0, 0.0, -d.shin)
        offsets[toes] = (ball, 0.0, 0.0)
        col(th, th, "capsule", (0.45 * (sz.thigh_top + sz.knee), 0, 0), fromto=(0, 0, -0.1 * d.thigh, 0, 0, -d.thigh))
        col(sh, sh, "capsule", (0.45 * (sz.knee + sz.ankle), 0, 0), fromto=(0, 0, 0, 0, 0, -d.shin))
        heel = -0.2 * fl
        box_h = 0.5 * min(0.25 * fl, az)
        col(foot, foot, "box", (0.5 * (ball - heel), 0.85 * w, box_h), pos=(0.5 * (heel + ball), 0.0, -az + box_h))
        tl = 0.22 * fl
        tb = 0.5 * 0.1 * fl
        col(toes, toes, "box", (0.45 * tl, 0.7 * w, tb), pos=(0.45 * tl, 0.0, -az + tb))
        sites[f"{side}_hip"] = (th, (0.0, 0.0, 0.0))
        sites[f"{side}_knee"] = (sh, (0.0, 0.0, 0.0))
        sites[f"{side}_ankle"] = (foot, (0.0, 0.0, 0.0))
        sites[f"{side}_foot_end"] = (toes, (0.75 * tl, 0.0, -az + 0.06 * fl))
    return Skeleton(offsets, sites, tuple(cols), dict(params.joint_limits), d.mass, d.height)
