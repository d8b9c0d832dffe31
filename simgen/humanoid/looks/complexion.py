"""Skin and face painting: skin tone with its natural variation, eyes, lash lines, brows, lips, beards, the scalp.

Face features are placed in face coordinates taken from the landmarks (eye and mouth points, the eye distance
as the scale), so they land on the face of any body shape; the irises are cut on the eyeball by the angle from
its forward axis. Everything writes into the texel colour array in place.
"""

from __future__ import annotations

import numpy as np

from simgen.humanoid.looks.body_mesh import REGION_INDEX as R
from simgen.humanoid.looks.fabric import Noise
from simgen.humanoid.looks.fields import BodyFields
from simgen.humanoid.looks.look import Look

_RED = np.array([0.07, -0.035, -0.03], np.float32)


def _blend(col: np.ndarray, idx: np.ndarray, rgb, alpha: np.ndarray | float) -> None:
    a = alpha[:, None] if isinstance(alpha, np.ndarray) else alpha
    col[idx] += (np.asarray(rgb, np.float32) - col[idx]) * a


def _smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def paint_skin(col: np.ndarray, F: BodyFields, look: Look, noise: Noise) -> None:
    """Skin everywhere (later layers cover it), with blotchy tone variation, redness and freckles."""
    skin = np.asarray(look.skin.rgb, np.float32)
    var = 1.0 + 0.035 * noise("low") + 0.018 * noise("mid") + 0.012 * noise("fine")
    col[:] = skin[None, :] * var[:, None]
    lm, p = F.landmarks, F.pos
    red = look.skin.redness
    # Redder: ears, nose, cheeks, lips area, knuckles/hands, elbows and knees.
    face = np.flatnonzero(F.where(R["face"], R["head"]))
    eyes_mid = 0.5 * (lm["left_eye"] + lm["right_eye"])
    s = F.scalars["ipd"] / 0.062
    q = p[face]
    w = np.zeros(len(face), np.float32)
    for side in (1.0, -1.0):
        cheek = eyes_mid + np.array([-0.01, side * 0.04, -0.035], np.float32) * s
        w += np.exp(-((q - cheek) ** 2).sum(1) / (0.022 * s) ** 2)
    w += 0.8 * np.exp(-((q - lm["nose"]) ** 2).sum(1) / (0.014 * s) ** 2)
    for ear in ("left_ear", "right_ear"):
        w += 0.9 * np.exp(-((q - lm[ear]) ** 2).sum(1) / (0.03 * s) ** 2)
    col[face] += _RED * (red * np.clip(w, 0, 1.2))[:, None]
    hands = np.flatnonzero(F.where(R["left_hand"], R["right_hand"]))
    col[hands] += _RED * (0.5 * red)
    joints = np.flatnonzero((np.abs(F.leg_t - 0.5) < 0.06) | (np.abs(F.arm_t - 0.5) < 0.05))
    col[joints] += _RED * (0.4 * red)
    if look.skin.freckles > 0:
        fr = np.flatnonzero(F.where(R["face"], R["chest"], R["upper_back"], R["left_upper_arm"],
                                    R["right_upper_arm"], R["left_forearm"], R["right_forearm"]))
        spots = np.clip((noise("fine", fr) - (2.6 - 1.2 * look.skin.freckles)) * 2.0, 0, 1)
        _blend(col, fr, skin * np.array([0.78, 0.6, 0.48], np.float32), spots * 0.7)
    # Deep skin: lighter palms and soles is left to the hand shading; cavities next.
    _cavities(col, F, look)


def _cavities(col: np.ndarray, F: BodyFields, look: Look) -> None:
    skin = np.asarray(look.skin.rgb, np.float32)
    sock = np.flatnonzero(F.region == R["eye_sockets"])
    col[sock] = skin * np.array([0.55, 0.4, 0.4], np.float32) + np.array([0.05, 0.0, 0.0], np.float32)
    mouth = np.flatnonzero(F.region == R["mouth_inside"])
    z = F.pos[mouth, 2]
    tongue = z < F.landmarks["mouth"][2] - 0.004
    col[mouth] = np.where(tongue[:, None], np.array([0.55, 0.25, 0.25], np.float32),
                          np.array([0.28, 0.08, 0.08], np.float32))


def paint_eyes(col: np.ndarray, F: BodyFields, look: Look, noise: Noise) -> None:
    """Sclera, iris (with a darker limbal ring and radial texture), pupil."""
    eyes = np.flatnonzero(F.region == R["eyes"])
    iris = np.asarray(look.face.iris_rgb, np.float32)
    for side, name in ((1, "left"), (-1, "right")):
        c, r = F.eyes[name]
        sel = eyes[F.side[eyes] == side]
        d = F.pos[sel] - c
        d /= np.linalg.norm(d, axis=1, keepdims=True).clip(1e-6)
        cosang = d[:, 0]
        ang = np.degrees(np.arccos(np.clip(cosang, -1, 1)))
        sclera = np.array([0.88, 0.85, 0.82], np.float32) * (1 - 0.12 * _smoothstep(40, 80, ang))[:, None]
        sclera = sclera + np.array([0.04, -0.01, -0.01], np.float32) * _smoothstep(45, 75, ang)[:, None]
        tex = 1.0 + 0.25 * noise("fine", sel)
        ir = iris[None, :] * tex[:, None] * (1 - 0.45 * _smoothstep(22, 30, ang))[:, None]
        m_iris = _smoothstep(31.0, 28.0, ang)
        out = sclera + (ir - sclera) * m_iris[:, None]
        m_pupil = _smoothstep(10.5, 8.0, ang)
        out += (np.array([0.02, 0.02, 0.02], np.float32) - out) * m_pupil[:, None]
        col[sel] = out


def paint_face(col: np.ndarray, F: BodyFields, look: Look, noise: Noise) -> None:
    """Lash lines and lids, brows, lips and the beard on the face and head texels."""
    lm = F.landmarks
    s = F.scalars["ipd"] / 0.062
    idx = np.flatnonzero(F.where(R["face"], R["head"], R["neck"]))
    p = F.pos[idx]
    front = p[:, 0] > 0.5 * (lm["left_ear"][0] + lm["right_ear"][0])
    hair = np.asarray(look.hair.rgb, np.float32)
    brow = np.asarray(look.face.brow_rgb, np.float32)
    skin = np.asarray(look.skin.rgb, np.float32)
    eyes = F.eyes
    for side, name in ((1.0, "left"), (-1.0, "right")):
        c, r = eyes[name]
        d = p - c
        dist = np.linalg.norm(d, axis=1)
        up = d[:, 2] / dist.clip(1e-6)
        fwd = d[:, 0] / dist.clip(1e-6)
        rim = (dist < r + 0.0035 * s) & (fwd > 0.15) & front
        lid = np.flatnonzero(rim)
        strength = np.where(up[lid] > -0.05, 0.85, 0.45) * (1 - _smoothstep(r + 0.001 * s, r + 0.0035 * s,
                                                                             dist[lid]))
        strength = np.clip(strength + look.face.eyeliner * 0.3, 0, 0.95)
        _blend(col, idx[lid], np.array([0.04, 0.03, 0.03], np.float32), strength)
        crease = np.flatnonzero((dist < r + 0.009 * s) & (dist >= r + 0.0035 * s) & (up > 0.25) & (fwd > 0.0)
                                & front)
        col[idx[crease]] *= 0.9
        # Brow: an arch above the eye.
        e = lm[f"{name}_eye"]
        lat = (p[:, 1] - e[1]) * side / s  # + towards the temple
        h = (p[:, 2] - e[2]) / s
        centre = 0.016 + 0.0035 * (1 - ((lat - 0.003) / 0.02) ** 2)
        half = 0.0028 * (0.6 + 0.8 * look.face.brow_weight) * np.clip(1.0 - (lat + 0.012) / 0.045, 0.35, 1.0)
        m = (np.abs(h - centre) < half) & (lat > -0.014) & (lat < 0.024) & front & (p[:, 0] > e[0] - 0.03 * s)
        b = np.flatnonzero(m)
        edge = 1 - _smoothstep(0.6, 1.0, np.abs(h[b] - centre[b]) / half[b])
        dens = np.clip(0.75 + 0.35 * noise("fine", idx[b]), 0, 1) * edge * (0.55 + 0.4 * look.face.brow_weight)
        _blend(col, idx[b], brow, dens)
    # Lips.
    mo = lm["mouth"]
    lx = (p[:, 1] - mo[1]) / s
    lz = (p[:, 2] - mo[2]) / s
    w = 0.024
    shape = np.clip(1 - (lx / w) ** 2, 0, 1)
    bow = 0.0015 * np.exp(-(np.abs(lx) - 0.004) ** 2 / 0.00002)
    upper = (lz > -0.0005) & (lz < 0.0075 * np.sqrt(shape) + bow)
    lower = (lz < 0.0005) & (lz > -0.0105 * np.sqrt(shape))
    near = (p[:, 0] > mo[0] - 0.02 * s) & (np.abs(lx) < w) & front
    lips = np.flatnonzero((upper | lower) & near)
    soft = 0.85 * _smoothstep(0.0, 0.25, shape[lips])
    _blend(col, idx[lips], look.face.lip_rgb, soft)
    col[idx[lips[lower[lips]]]] *= 1.05  # lower lip catches light
    line = np.flatnonzero((np.abs(lz) < 0.0011) & near & (np.abs(lx) < 0.9 * w))
    col[idx[line]] *= 0.45
    # Beard.
    kind = look.face.beard
    if kind != "none":
        ex = 0.5 * (lm["left_ear"] + lm["right_ear"])
        chin = lm["chin"]
        lat_abs = np.abs(p[:, 1]) / s
        jaw = (p[:, 0] > ex[0] + 0.005 * s) & (p[:, 2] > chin[2] - 0.035 * s)
        cheek_line = mo[2] + (0.022 + 0.35 * lat_abs) * s
        if kind in ("stubble", "full"):
            m = jaw & (p[:, 2] < np.minimum(cheek_line, lm["nose"][2] - 0.004 * s))
        elif kind == "moustache":
            m = (lz > 0.004) & (lz < 0.02) & (np.abs(lx) < w + 0.004) & front
        else:  # goatee: moustache + chin
            m = ((lz > 0.004) & (lz < 0.019) & (np.abs(lx) < w + 0.002) | (lz < -0.009) & (np.abs(lx) < 0.022)
                 & (p[:, 2] > chin[2] - 0.012 * s)) & front
        m &= ~np.isin(np.arange(len(idx)), lips)
        bi = np.flatnonzero(m)
        edge = _smoothstep(0.0, 0.01 * s, np.minimum(cheek_line[bi] - p[bi, 2], p[bi, 2] - chin[2] + 0.035 * s))
        if kind == "stubble":
            dens = np.clip(0.22 + 0.04 * noise("fine", idx[bi]), 0, 0.35) * (edge if kind != "moustache" else 1)
            _blend(col, idx[bi], 0.5 * hair + 0.5 * skin * 0.4, dens)
        else:
            dens = np.clip(0.85 + 0.1 * noise("fine", idx[bi]), 0, 0.95) * (edge if kind == "full" else 1.0)
            _blend(col, idx[bi], hair * (1 + 0.15 * noise("fine", idx[bi]))[:, None], dens)


SIDE_HAIRLINE = {"afro": 0.03, "curly": 0.022, "long": 0.012, "bob": 0.012, "ponytail": 0.015, "bun": 0.015,
                 "braids": 0.015}  # hairline height above the eyes at the sides (default 0: sideburns)


def hair_cover(points: np.ndarray, lm: dict[str, np.ndarray], style: str, fringe: bool) -> np.ndarray:
    """(P,) 0..1: how much of a hairstyle's scalp covers each head point (the hairline), ears left bare.

    The hairline lies front_h above the eyes at the front, at eye height at the sides (sideburns; higher for
    styles in SIDE_HAIRLINE) and drops to the nape at the back, as a function of the azimuth around the vertical
    axis through the ears.
    """
    if style == "bald":
        return np.zeros(len(points), np.float32)
    s = float(np.linalg.norm(lm["left_eye"] - lm["right_eye"])) / 0.062
    eyes = 0.5 * (lm["left_eye"] + lm["right_eye"])
    ears = 0.5 * (lm["left_ear"] + lm["right_ear"])
    th = np.arctan2(points[:, 1], points[:, 0] - ears[0])
    front_h = 0.058 if style == "buzz" else 0.032 if fringe else 0.052
    side_h, back_h = SIDE_HAIRLINE.get(style, 0.0), -0.065
    # h(az) = a + b cos(az) + c cos(2 az) through front_h (az 0), side_h (90 deg), back_h (180 deg).
    c2 = (front_h + back_h - 2 * side_h) / 4
    a = side_h + c2
    b = (front_h - back_h) / 2
    h = (a + b * np.cos(th) + c2 * np.cos(2 * th)) * s
    h = np.where(np.abs(th) > np.pi * 0.55, np.minimum(h, -0.045 * s), h)
    cover = _smoothstep(-0.002 * s, 0.006 * s, points[:, 2] - eyes[2] - h)
    for ear in ("left_ear", "right_ear"):
        cover *= _smoothstep(0.022 * s, 0.032 * s, np.linalg.norm(points - lm[ear], axis=1))
    return cover.astype(np.float32)


def scalp_mask(F: BodyFields, look: Look) -> tuple[np.ndarray, np.ndarray]:
    """(texels, coverage 0..1) of the scalp that look's hair covers (the painted hairline)."""
    idx = np.flatnonzero(F.where(R["head"], R["face"]))
    cover = hair_cover(F.pos[idx], F.landmarks, look.hair.style, look.hair.fringe)
    keep = cover > 0.02
    return idx[keep], cover[keep]


def paint_scalp(col: np.ndarray, F: BodyFields, look: Look, noise: Noise) -> None:
    """Hair colour on the scalp under the hair (a buzz cut shows skin through it)."""
    idx, cover = scalp_mask(F, look)
    if len(idx) == 0:
        return
    hair = np.asarray(look.hair.rgb, np.float32)
    dens = 0.55 if look.hair.style == "buzz" else 0.97
    tex = (1.0 + 0.18 * noise("fine", idx) + 0.08 * noise("streak", idx))[:, None]
    col[idx] += (hair[None, :] * tex - col[idx]) * (cover * dens)[:, None]
