"""Garments painted on the body texels: tops (necklines, sleeves, hems, closures, pockets, prints), bottoms
(waistbands, flies, pockets, seams, hems), socks and shoes.

Each garment is cut by body coordinates (``fields.BodyFields``): sleeves by arm_t, hems by height and leg_t,
necklines by height and azimuth around the neck, shoes along the foot. The front differs from the back as in
real clothes: plackets, buttons, zips, prints, flies and front pockets on the front; yokes, back pockets, plain
backs or a jersey number behind.
"""

from __future__ import annotations

import numpy as np

from simgen.humanoid.looks.body_mesh import REGION_INDEX as R
from simgen.humanoid.looks.complexion import _blend
from simgen.humanoid.looks.fabric import Noise, fabric_colour, print_art
from simgen.humanoid.looks.fields import ARM_REGIONS, LEG_REGIONS, TORSO, BodyFields
from simgen.humanoid.looks.look import Bottom, Look, Shoes, Socks, Top

ARMS = tuple(r for s in ARM_REGIONS.values() for r in s)
LEGS = tuple(r for s in LEG_REGIONS.values() for r in s[:2])
FEET = (R["left_foot"], R["right_foot"])
METAL = np.array([0.62, 0.62, 0.6], np.float32)


def _line(x: np.ndarray, at: float, half: float) -> np.ndarray:
    return np.abs(x - at) < half


class Ctx:
    """Shortcuts to one body's texel coordinates and the landmark heights garments are cut by."""

    def __init__(self, F: BodyFields, noise: Noise):
        self.F, self.noise = F, noise
        self.x, self.y, self.z = F.pos[:, 0], F.pos[:, 1], F.pos[:, 2]
        sc = F.scalars
        self.s = sc["scale"]
        self.zh, self.zk, self.za, self.zs, self.znb = sc["z_hip"], sc["z_knee"], sc["z_ankle"], sc["z_shoulder"], \
            sc["z_neck_base"]
        self.xc = sc["x_axis"]
        self.tm = sc["texel_m"]
        lm = F.landmarks
        self.xn = float(lm["neck"][0])
        self.torso = F.where(*TORSO)
        self.front = self.x > self.xc
        neck = F.region == R["neck"]
        rho = np.hypot(self.x - self.xn, self.y)
        self.rho = rho
        self.r_neck = float(np.median(rho[neck])) if neck.any() else 0.055 * self.s
        self.nang = np.arctan2(self.y, self.x - self.xn)  # azimuth around the neck axis
        self.lowest_hem = np.inf  # an untucked top reaches at least this low (set from the bottoms' waist)

    def hem_z(self, hem: float) -> float:
        return min(self.zh - hem * (self.zh - self.za), self.lowest_hem)


def _neck_open(c: Ctx, top: Top, idx: np.ndarray) -> np.ndarray:
    """Which texels idx (torso and neck) fall in the neck opening of top: above a cut line that dips at the front,
    near the neck axis. High collars and turtlenecks cut higher up the neck instead."""
    x, y, z, rho = c.x[idx], c.y[idx], c.z[idx], c.rho[idx]
    fw = np.clip(np.cos(c.nang[idx]), 0, 1)  # 1 at the front
    s = c.s
    kind = top.neckline
    margin = 0.03 * s
    if kind in ("turtle", "high") and not top.open_front:
        rise = (0.075 if kind == "turtle" else 0.05) * s
        return z > c.znb + rise - 0.01 * s * fw
    if kind in ("crew", "collar", "polo", "turtle", "high", "hood"):
        dip = (0.012 + 0.028 * fw ** 1.5) * s
        if kind in ("collar", "polo"):
            dip = dip + 0.04 * s * np.clip(1 - np.abs(y) / (0.03 * s), 0, 1) * (fw > 0.8)
        if kind == "hood":
            dip = dip + 0.03 * s * fw ** 2
    elif kind == "v":
        dip = (0.012 + 0.02 * fw + 0.1 * s * np.clip(1 - np.abs(y) / (0.065 * s), 0, 1) * (fw > 0.3))
        margin = 0.05 * s
    elif kind == "scoop":
        dip = (0.03 + 0.09 * fw ** 1.2) * s
        margin = 0.065 * s
    else:  # lapel: a deep V
        dip = (0.012 + 0.24 * s * np.clip(1 - np.abs(y) / (0.1 * s), 0, 1) * (fw > 0.3)) * np.ones_like(z)
        margin = 0.09 * s
    if top.kind == "tank":
        dip = dip + 0.04 * s * fw
        margin = margin + 0.02 * s
    cut = (z > c.znb - dip) & ((rho < c.r_neck + margin + (c.znb - z).clip(0) * 0.6) | (c.F.region[idx] == R["neck"]))
    if top.kind == "tank":  # armholes
        w = c.F.scalars["shoulder_half"]
        cut |= (np.abs(y) > 0.55 * w) & (z > c.zs - 0.1 * s) & (x > -1)
    return cut


def top_mask(c: Ctx, top: Top) -> tuple[np.ndarray, np.ndarray]:
    """(covered texel indices, the neck texels among them) of a top: cut by height, sleeve and neckline."""
    F = c.F
    hz = c.hem_z(top.hem)
    body = np.flatnonzero((c.torso | F.where(*LEGS) | (F.region == R["neck"])) & (c.z >= hz))
    body = body[~_neck_open(c, top, body)]
    arm = np.flatnonzero((F.arm_t >= 0) & (F.arm_t <= top.sleeve))
    neck = body[F.region[body] == R["neck"]]
    return np.concatenate([body, arm]), neck


def paint_top(col: np.ndarray, c: Ctx, top: Top, look: Look, inner_visible: bool = False) -> np.ndarray:
    """Paint a top; returns the covered texels (after an open front is cut out of them)."""
    F, s = c.F, c.s
    idx, neck = top_mask(c, top)
    if top.open_front:
        zc = c.zs - (0.22 if top.neckline == "lapel" else 0.0) * s
        w = (0.028 + 0.006 * (top.kind == "coat")) * s
        y, z = c.y[idx], c.z[idx]
        wv = np.where(z > zc, w + (z - zc) * (0.55 if top.neckline == "lapel" else 0.15), w)
        opening = (np.abs(y) < wv) & c.front[idx] & ~np.isin(F.region[idx], ARMS)
        idx = idx[~opening]
    fab = top.fabric
    col[idx] = fabric_colour(fab, F.pu[idx], F.pv[idx], c.noise, idx, c.tm)
    ys, zs = c.y[idx], c.z[idx]
    front = c.front[idx]
    on_arm = np.isin(F.region[idx], ARMS)
    on_body = ~on_arm
    hz = c.hem_z(top.hem)
    trim = np.asarray(top.trim_rgb, np.float32)
    if fab.pattern == "colorblock":  # contrasting yoke and sleeves
        yoke = on_arm | (zs > c.zs - 0.07 * s)
        col[idx[yoke]] = fabric_colour(fab.__class__(rgb=fab.rgb2, weave=fab.weave), F.pu[idx[yoke]],
                                       F.pv[idx[yoke]], c.noise, idx[yoke], c.tm)
    if top.kind == "puffer":  # quilted channels
        along = np.where(on_arm, F.pv[idx] / 0.075, zs / (0.085 * s))
        q = 0.8 + 0.2 * np.sin(np.pi * (along - np.floor(along)))
        col[idx] *= q[:, None]
    # Seams, hems and cuffs.
    dark = np.float32(0.8)
    side = on_body & _line(np.abs(F.ang[idx]), np.pi / 2, 0.005 / max(F.scalars["shoulder_half"], 0.05))
    col[idx[side]] *= dark
    if top.sleeve > 0.05:
        arm_seam = on_arm & _line(F.arm_t[idx], 0.06, 0.008)
        col[idx[arm_seam]] *= dark
    ribbed = top.kind in ("sweater", "hoodie", "puffer") or top.kind == "jacket" and fab.weave == "synthetic"
    band = (0.05 if ribbed else 0.012) * s
    hem_band = on_body & (zs < hz + band) if top.hem <= 0.12 else np.zeros(len(idx), bool)
    cuff = on_arm & (F.arm_t[idx] > top.sleeve - (0.06 if ribbed else 0.015))
    for m in (hem_band, cuff):
        if ribbed:
            rib = 0.93 + 0.07 * (np.sin(F.pu[idx[m]] * 2 * np.pi / 0.006) > 0)
            col[idx[m]] = col[idx[m]] * rib[:, None] * 0.95
        else:
            col[idx[m]] *= 0.9
    if top.hem > 0.12:
        col[idx[on_body & _line(zs, hz + 0.01 * s, 0.003 * s)]] *= 0.85
    # Neckline trim.
    edge_band = np.isin(idx, neck) & (c.z[idx] > c.znb + 0.02 * s)
    col[idx[edge_band]] *= 0.93
    _collar_details(col, c, top, idx, front, on_body)
    # Closures on the front centre line.
    centre = front & on_body & (np.abs(ys) < 0.03 * s)
    if top.closure == "buttons" and not top.open_front:
        plk = centre & (np.abs(ys) < 0.014 * s)
        col[idx[plk & _line(ys, 0.013 * s, 0.0018)]] *= 0.7
        zb = zs[plk]
        step = 0.085 * s
        zt = c.znb - 0.035 * s
        k = np.round((zt - zb) / step)
        d = np.hypot(ys[plk], zb - (zt - k * step))
        btn = (d < 0.0055 * s) & (k >= 0)
        bcol = trim if top.kind not in ("shirt", "blouse") else np.array([0.9, 0.9, 0.86], np.float32)
        _blend(col, idx[plk][btn], bcol * 0.9, 0.95)
    elif top.closure == "zipper" and not top.open_front:
        z_m = centre & (np.abs(ys) < 0.004 * s)
        _blend(col, idx[z_m], METAL * 0.5 if top.kind != "hoodie" else trim * 0.8, 0.9)
        pull = centre & (np.abs(ys - 0.004 * s) < 0.006 * s) & _line(zs, c.znb - 0.02 * s, 0.015 * s)
        _blend(col, idx[pull], METAL, 0.9)
    elif top.closure == "placket":
        plk = centre & (zs > c.znb - 0.12 * s) & (np.abs(ys) < 0.014 * s)
        col[idx[plk & (np.abs(np.abs(ys) - 0.013 * s) < 0.002)]] *= 0.75
    if top.open_front:  # edges of the opening cast a little shadow and show the facing
        edge = front & on_body & (np.abs(ys) < 0.05 * s + np.maximum(zs - c.zs + 0.22 * s, 0) * 0.6)
        col[idx[edge]] *= 0.92
    # Pockets.
    if top.pockets:
        _top_pockets(col, c, top, idx, ys, zs, front, on_body, hz)
    # Prints (front) and numbers (back).
    if top.print != "none" and not top.open_front:
        _prints(col, c, top, idx, ys, zs, front, on_body)
    # Wrinkles: inside the elbow and at the waist.
    wr = on_arm & (np.abs(F.arm_t[idx] - 0.5) < 0.12)
    if wr.any():
        t = F.arm_t[idx[wr]]
        env = np.exp(-((t - 0.5) / 0.06) ** 2)
        fold = np.sin(F.pv[idx[wr]] * 2 * np.pi / 0.028 + 2.5 * c.noise("mid", idx[wr]))
        col[idx[wr]] *= (1 + 0.09 * env * fold)[:, None]
    wa = on_body & _line(zs, c.zh + 0.12 * s, 0.06 * s)
    if wa.any():
        fold = np.sin(zs[wa] * 2 * np.pi / 0.03 + 3 * c.noise("mid", idx[wa]))
        col[idx[wa]] *= (1 + 0.04 * fold)[:, None]
    _shadow_below(col, c, idx, hz, top.sleeve)
    return idx


def _shadow_below(col: np.ndarray, c: Ctx, covered: np.ndarray, hz: float, sleeve: float | None) -> None:
    """The garment's edge stands off the body: darken a band just below its hem and past its sleeve ends."""
    F, s = c.F, c.s
    free = np.ones(len(F.pos), bool)
    free[covered] = False
    band = free & (c.z < hz) & (c.z > hz - 0.025 * s) & ~np.isin(F.region, ARMS)
    k = np.flatnonzero(band)
    col[k] *= (0.72 + 0.28 * (hz - c.z[k]) / (0.025 * s))[:, None]
    if sleeve is not None and 0.02 < sleeve < 1.0:
        cuff = np.flatnonzero(free & (F.arm_t > sleeve) & (F.arm_t < sleeve + 0.05))
        col[cuff] *= (0.75 + 0.25 * (F.arm_t[cuff] - sleeve) / 0.05)[:, None]


def _collar_details(col, c: Ctx, top: Top, idx, front, on_body) -> None:
    s = c.s
    zs, ys = c.z[idx], c.y[idx]
    if top.neckline in ("collar", "polo"):
        # Collar points on the upper chest: triangles spreading from the throat, with a shadow under their edge.
        fw = front & on_body & (zs > c.znb - 0.075 * s) & (np.abs(ys) < 0.075 * s)
        a = np.abs(ys[fw]) / s
        top_z = c.znb - zs[fw]
        inside = (top_z < 0.065 - 0.55 * np.abs(a - 0.03)) & (a > 0.004)
        col[idx[fw][inside]] *= 1.06
        rim = np.abs(top_z - (0.065 - 0.55 * np.abs(a - 0.03))) < 0.004
        col[idx[fw][rim & (a > 0.004)]] *= 0.7
    if top.neckline == "lapel":
        fw = front & on_body & (zs > c.zs - 0.24 * s)
        zc = c.zs - 0.22 * s
        edge = 0.028 * s + (zs[fw] - zc).clip(0) * 0.55
        lap = (np.abs(ys[fw]) - edge < 0.045 * s) & (np.abs(ys[fw]) - edge > 0)
        col[idx[fw][lap]] *= 0.9
        notch = np.abs(np.abs(ys[fw]) - edge - 0.045 * s) < 0.0025
        col[idx[fw][notch]] *= 0.7
    if top.neckline == "hood":  # drawstrings and the hood's crossover edge at the front
        fw = front & on_body
        for sgn in (1, -1):
            cord = fw & _line(ys, sgn * 0.035 * s, 0.003 * s) & (zs > c.znb - 0.22 * s) & (zs < c.znb - 0.02 * s)
            _blend(col, idx[cord], top.trim_rgb if top.trim_rgb != top.fabric.rgb else (0.92, 0.92, 0.9), 0.9)
        back = ~front & on_body & (zs > c.znb - 0.06 * s) & (np.abs(ys) < 0.12 * s)
        col[idx[back]] *= 0.9  # the hood's shadow on the upper back


def _top_pockets(col, c: Ctx, top: Top, idx, ys, zs, front, on_body, hz) -> None:
    s = c.s
    f = front & on_body
    ay = np.abs(ys)
    if top.kind == "hoodie" and not top.open_front and top.closure != "zipper":
        top_z = hz + 0.2 * s
        pocket = f & (zs > hz + 0.03 * s) & (zs < top_z) & (ay < 0.13 * s - (zs - hz) * 0.25)
        col[idx[pocket]] *= 0.96
        rim = f & (zs > hz + 0.03 * s) & (zs < top_z) & _line(ay, 0.13 * s - (zs - hz) * 0.25, 0.0025)
        col[idx[rim]] *= 0.7
        top_rim = f & _line(zs, top_z, 0.0025) & (ay < 0.09 * s)
        col[idx[top_rim]] *= 0.8
    elif top.kind == "shirt":
        pocket = f & (ys > 0.045 * s) & (ys < 0.12 * s) & (zs > c.zs - 0.16 * s) & (zs < c.zs - 0.05 * s)
        rim = pocket & ((ys < 0.05 * s) | (ys > 0.115 * s) | (zs < c.zs - 0.155 * s) | (zs > c.zs - 0.057 * s))
        col[idx[rim]] *= 0.8
    else:  # jackets and coats: welt pockets with flaps at the hips
        pz = min(hz + 0.12 * s, c.zh + 0.1 * s)
        flap = f & (ay > 0.06 * s) & (ay < 0.16 * s) & (zs < pz) & (zs > pz - 0.035 * s)
        col[idx[flap]] *= 0.92
        col[idx[flap & _line(zs, pz - 0.035 * s, 0.002)]] *= 0.6


def _prints(col, c: Ctx, top: Top, idx, ys, zs, front, on_body) -> None:
    F, s = c.F, c.s
    sh = F.scalars["shoulder_half"]
    pr = np.asarray(top.print_rgb, np.float32)
    pu = F.ang[idx] * sh * 0.75
    if top.print in ("band", "stripe_chest"):
        zc = c.zs - 0.11 * s
        if top.print == "band":
            m = on_body & (np.abs(zs - zc) < 0.035 * s)
        else:
            m = on_body & front & np.any([_line(zs, zc + k * 0.03 * s, 0.007 * s) for k in (-1, 0, 1)], axis=0)
        _blend(col, idx[m], pr, 0.95)
        return
    if top.print == "logo":
        cu, cz, w, h = 0.075 * s, c.zs - 0.07 * s, 0.07 * s, 0.055 * s
    elif top.print == "number":
        cu, cz, w, h = 0.07 * s, c.zs - 0.07 * s, 0.06 * s, 0.045 * s
    else:
        cu, cz, w, h = 0.0, c.zs - 0.13 * s, 1.3 * sh, 0.2 * s
    art = print_art(top.print if top.print != "number" else "number", top.print_seed % 100003)
    _stamp(col, idx, front & on_body, pu, zs, cu, cz, w, h, art, pr)
    if top.print == "number":  # the big number is on the back
        bu = np.where(F.ang[idx] > 0, F.ang[idx] - np.pi, F.ang[idx] + np.pi) * sh * 0.75
        _stamp(col, idx, ~front & on_body, -bu, zs, 0.0, c.zs - 0.16 * s, 1.1 * sh, 0.28 * s, art, pr)


def _stamp(col, idx, sel, u, z, cu, cz, w, h, art, rgb) -> None:
    bx = (u - cu) / w + 0.5
    by = 0.5 - (z - cz) / h
    m = sel & (bx >= 0) & (bx < 1) & (by >= 0) & (by < 1)
    if not m.any():
        return
    ah, aw = art.shape
    a = art[(by[m] * ah).astype(int).clip(0, ah - 1), (bx[m] * aw).astype(int).clip(0, aw - 1)]
    _blend(col, idx[m], rgb, a * 0.95)


def bottom_mask(c: Ctx, b: Bottom) -> np.ndarray:
    F = c.F
    if b.kind == "none":
        return np.zeros(0, np.int64)
    zw = c.zh + b.rise * c.s
    torso = np.flatnonzero(c.torso & (c.z <= zw))
    legs = np.flatnonzero(F.where(*LEGS) & (F.leg_t <= b.length) & (c.z <= zw))
    parts = [torso, legs]
    if b.length >= 0.97:
        parts.append(np.flatnonzero(F.where(*FEET) & (c.z > c.za - 0.015 * c.s)))
    return np.concatenate(parts)


def paint_bottom(col: np.ndarray, c: Ctx, b: Bottom) -> np.ndarray:
    """Paint legwear; returns the covered texels."""
    F, s = c.F, c.s
    idx = bottom_mask(c, b)
    if len(idx) == 0:
        return idx
    zw = c.zh + b.rise * s
    fab = b.fabric
    col[idx] = fabric_colour(fab, F.pu[idx], F.pv[idx], c.noise, idx, c.tm)
    ys, zs = c.y[idx], c.z[idx]
    ay = np.abs(ys)
    front = c.front[idx]
    on_leg = np.isin(F.region[idx], LEGS + FEET)
    la = F.limb_ang[idx]
    lt = F.leg_t[idx]
    denim = fab.weave == "denim"
    stitch = np.array([0.78, 0.58, 0.28], np.float32) if denim else np.asarray(fab.rgb, np.float32) * 0.7
    if denim:  # fading on the front of the thighs and the knees, darker creases behind the knees
        fade = on_leg & (np.cos(la) > 0.2)
        amt = np.cos(la[fade]) * (np.exp(-((lt[fade] - 0.28) / 0.17) ** 2) + 0.6 * np.exp(-((lt[fade] - 0.5) / 0.06)
                                                                                            ** 2))
        amt = amt * (0.8 + 0.4 * c.noise("mid", idx[fade]))
        col[idx[fade]] += (np.array([0.75, 0.8, 0.88], np.float32) - col[idx[fade]]) * (0.22 * amt)[:, None]
    # Waistband and belt.
    wb = zs > zw - 0.035 * s
    col[idx[wb]] *= 0.93
    col[idx[_line(zs, zw - 0.035 * s, 0.0018)]] *= 0.7
    if b.belt_rgb is not None and b.kind != "skirt":
        belt = (zs > zw - 0.032 * s) & (zs < zw - 0.004 * s)
        _blend(col, idx[belt], b.belt_rgb, 0.97)
        buckle = belt & front & (ay < 0.022 * s)
        _blend(col, idx[buckle], METAL, 0.95)
        col[idx[buckle & (ay < 0.014 * s) & (np.abs(zs - (zw - 0.018 * s)) < 0.008 * s)]] = \
            np.asarray(b.belt_rgb, np.float32)
    elif b.kind in ("jeans", "trousers", "chinos", "shorts"):
        loops = wb & np.any([_line(F.ang[idx], a, 0.012) for a in (-2.6, -1.2, -0.55, 0.55, 1.2, 2.6)], axis=0)
        col[idx[loops]] *= 0.85
    if not (b.kind in ("joggers", "leggings") or b.kind == "skirt" and fab.weave != "denim"):
        # Fly on the front, front pockets, back pockets or welts.
        fly = front & _line(ys, 0.022 * s, 0.0018) & (zs > zw - 0.14 * s) & (zs < zw - 0.035 * s)
        _blend(col, idx[fly], stitch, 0.8)
        col[idx[front & (ay < 0.003) & (zs > zw - 0.15 * s) & (zs < zw - 0.035 * s)]] *= 0.7
        ry = (ay - 0.055 * s) / (0.085 * s)
        curve = zw - 0.035 * s - 0.075 * s * np.clip(ry, 0, 1) ** 0.6
        pocket = front & (ry > 0) & (ry < 1) & _line(zs, curve, 0.0022)
        col[idx[pocket]] *= 0.65
        back = ~front & ~on_leg | (~front & (zs > c.zh - 0.15 * s))
        if b.kind in ("jeans", "shorts") and denim or b.kind == "skirt":
            bp = back & (ay > 0.03 * s) & (ay < 0.125 * s) & (zs < zw - 0.06 * s) & (zs > zw - 0.2 * s
                                                                                        - 0.02 * s * (ay / s - 0.03))
            col[idx[bp]] *= 0.94
            rim = bp & ((ay < 0.034 * s) | (ay > 0.121 * s) | (zs > zw - 0.064 * s) |
                        (zs < zw - 0.196 * s - 0.02 * s * (ay / s - 0.03)))
            _blend(col, idx[rim], stitch, 0.7)
        else:
            welt = back & (ay > 0.045 * s) & (ay < 0.12 * s) & _line(zs, zw - 0.075 * s, 0.0025)
            col[idx[welt]] *= 0.6
    # Leg seams: outseam and inseam; a pressed crease on dress trousers.
    seam = on_leg & (_line(np.abs(la), np.pi / 2, 0.03))
    if denim:
        _blend(col, idx[seam], stitch, 0.45)
    col[idx[seam]] *= 0.85
    if b.kind == "trousers":
        crease = on_leg & (_line(la, 0.0, 0.02) | _line(np.abs(la), np.pi, 0.02))
        col[idx[crease]] *= 1.08
    if b.kind == "joggers":
        cuff = on_leg & (lt > b.length - 0.06)
        rib = 0.92 + 0.08 * (np.sin(F.pu[idx[cuff]] * 2 * np.pi / 0.006) > 0)
        col[idx[cuff]] *= rib[:, None]
        if fab.seed % 3 == 0:  # athletic side stripe
            stripe = on_leg & _line(np.abs(la), np.pi / 2, 0.1) & (lt < b.length - 0.06)
            _blend(col, idx[stripe], fab.rgb2 if fab.pattern != "plain" else (0.92, 0.92, 0.9), 0.9)
        cord = front & (zs > zw - 0.12 * s) & (zs < zw - 0.01 * s) & np.any([_line(ys, d * 0.012 * s, 0.002)
                                                                            for d in (-1, 1)], axis=0)
        _blend(col, idx[cord], (0.9, 0.9, 0.88), 0.8)
    # Hem, and the shadow it casts on the leg below.
    if b.length < 0.97 and b.kind != "skirt":
        free = np.ones(len(F.pos), bool)
        free[idx] = False
        legs = np.flatnonzero(free & F.where(*LEGS) & (F.leg_t > b.length) & (F.leg_t < b.length + 0.04))
        col[legs] *= (0.75 + 0.25 * (F.leg_t[legs] - b.length) / 0.04)[:, None]
    if b.length < 0.97:
        hem = on_leg & (lt > b.length - (0.03 if b.kind != "skirt" else 0.015))
        col[idx[hem]] *= 0.88 if b.kind != "shorts" or not denim else 1.1
    # Wrinkles at the knees, behind them, in the crotch and stacked at the ankles.
    for t0, w, amp in ((0.5, 0.06, 0.08), (0.96, 0.05, 0.08), (0.08, 0.05, 0.05)):
        m = on_leg & (np.abs(lt - t0) < 2.5 * w)
        if m.any():
            env = np.exp(-((lt[m] - t0) / w) ** 2)
            fold = np.sin(zs[m] * 2 * np.pi / 0.03 + 3 * c.noise("mid", idx[m]) + la[m])
            col[idx[m]] *= (1 + amp * env * fold)[:, None]
    return idx


def _sock_top(c: Ctx, socks: Socks) -> float:
    s = c.s
    return {"none": -1.0, "ankle": c.za + 0.01 * s, "crew": c.za + 0.1 * s, "knee": c.zk - 0.05 * s,
            "tights": c.zh + 0.08 * s}[socks.length]


def paint_socks(col: np.ndarray, c: Ctx, socks: Socks) -> None:
    if socks.length == "none":
        return
    F = c.F
    top = _sock_top(c, socks)
    regs = FEET + LEGS + ((TORSO) if socks.length == "tights" else ())
    idx = np.flatnonzero(F.where(*regs) & (c.z <= top))
    rgb = np.asarray(socks.rgb, np.float32)
    if socks.length == "tights":  # sheer: skin shows through
        _blend(col, idx, rgb, 0.75)
        return
    rib = 0.95 + 0.05 * (np.sin(F.pu[idx] * 2 * np.pi / 0.005) > 0)
    col[idx] = rgb[None, :] * rib[:, None]
    col[idx[c.z[idx] > top - 0.015 * c.s]] *= 0.92


def _foot_coords(c: Ctx, side: str, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(along, across) the foot: along 0 at the ankle, 1 at the toe tip (heel negative); across in metres."""
    lm = c.F.landmarks
    a, t = lm[f"{side}_ankle"], lm[f"{side}_toe"]
    d = (t - a)[:2]
    L = float(np.linalg.norm(d))
    d = d / max(L, 1e-6)
    q = c.F.pos[idx, :2] - a[:2]
    return (q @ d) / max(L, 1e-6), q @ np.array([-d[1], d[0]], np.float32)


def paint_shoes(col: np.ndarray, c: Ctx, sh: Shoes, look: Look) -> None:
    F, s = c.F, c.s
    upper = np.asarray(sh.rgb, np.float32)
    sole = np.asarray(sh.sole_rgb, np.float32)
    accent = np.asarray(sh.accent_rgb, np.float32)
    hs = {"sneakers": 0.024, "runners": 0.03, "boots": 0.028, "dress": 0.014, "flats": 0.01, "sandals": 0.016,
          "heels": 0.012}[sh.kind] * s
    for side in ("left", "right"):
        foot_r, shin_r = LEG_REGIONS[side][2], LEG_REGIONS[side][1]
        idx = np.flatnonzero(F.where(foot_r, shin_r) & (c.z < c.za + max(sh.shaft, 0.03) * s + 0.02))
        if len(idx) == 0:
            continue
        fx, fy = _foot_coords(c, side, idx)
        z = c.z[idx]
        nz = F.normal[idx, 2]
        on_foot = F.region[idx] == foot_r
        if sh.kind in ("sneakers", "runners"):
            cov = z < c.za + 0.012 * s
        elif sh.kind == "boots":
            cov = z < c.za + sh.shaft * s
        elif sh.kind == "dress":
            zc = c.za - 0.012 * s - 0.035 * s * np.clip(fx / 0.35, 0, 1)
            cov = (z < zc) | (fx > 0.35) & on_foot
        elif sh.kind in ("flats", "heels"):
            cov = (z < hs + 0.022 * s) | (fx > 0.62) & on_foot | (fx < -0.05) & (z < c.za - 0.03 * s)
        else:  # sandals: sole and straps, the rest is the bare foot
            cov = (z < hs) | ((_line(fx, 0.55, 0.05) | _line(fx, 0.2, 0.035)) & on_foot) | \
                (_line(z, c.za - 0.005 * s, 0.007 * s) & (fx < 0.15))
        cov &= on_foot | (z < c.za + max(sh.shaft, 0.012) * s)
        ci = idx[cov]
        fxc, fyc, zc_, nzc = fx[cov], fy[cov], z[cov], nz[cov]
        leather = sh.kind in ("boots", "dress", "flats", "heels", "sandals")
        grain = 1 + (0.04 * c.noise("low", ci) if leather else 0.05 * c.noise("fine", ci))
        col[ci] = upper[None, :] * grain[:, None]
        if sh.kind == "runners":  # mesh upper with a darker toe and overlays
            col[ci] *= (1 + 0.08 * np.sign(np.sin(F.pu[ci] * 900) * np.sin(F.pv[ci] * 900)))[:, None]
        if sh.kind in ("sneakers", "runners"):
            swoosh = (np.abs(F.normal[ci, 1]) > 0.45) & _line(zc_, hs + 0.018 * s + 0.025 * s * (fxc - 0.1),
                                                              0.006 * s) & (fxc > -0.15) & (fxc < 0.65)
            _blend(col, ci[swoosh], accent, 0.95)
            heel = (fxc < -0.12) & (zc_ < hs + 0.04 * s)
            _blend(col, ci[heel], accent if sh.kind == "runners" else upper * 0.85, 0.8)
            lace_zone = (nzc > 0.3) & (fxc > 0.08) & (fxc < 0.55) & (np.abs(fyc) < 0.018 * s)
            bars = lace_zone & (np.sin(fxc * 2 * np.pi / 0.07) > 0.1)
            lace = np.array([0.92, 0.92, 0.9], np.float32) if upper.mean() < 0.5 or sh.kind == "runners" else upper
            col[ci[lace_zone]] *= 0.85
            _blend(col, ci[bars], lace, 0.9)
            toe = (fxc > 0.85) & (zc_ < hs + 0.014 * s)
            _blend(col, ci[toe], sole, 0.9)
        elif sh.kind == "boots":
            front = (nzc > -0.2) & (fxc > 0.0) & (np.abs(fyc) < 0.02 * s) & (zc_ > c.za - 0.04 * s)
            laces = front & (np.sin(zc_ * 2 * np.pi / 0.016) > 0.3)
            col[ci[laces]] *= 0.6
            col[ci[_line(zc_, c.za + sh.shaft * s - 0.01 * s, 0.004)]] *= 0.8
        elif sh.kind == "dress":
            throat = _line(fxc, 0.36, 0.012) & (nzc > 0.2)
            col[ci[throat]] *= 0.7
            toe = fxc > 0.75
            col[ci[toe]] *= 1.08
        sole_m = zc_ < hs
        col[ci[sole_m]] = sole
        col[ci[_line(zc_, hs, 0.0015)]] *= 0.7
        col[ci[zc_ < 0.004]] *= 0.6
        if sh.kind == "heels":  # a darker heel under the back of the foot
            col[ci[(fxc < -0.1) & (zc_ < 0.03 * s)]] = upper * 0.5
