"""Headwear and glasses fitted to one head: baseball caps (visor forward or backward), beanies (some with a
pompom), brimmed hats and sun hats with a band, headscarves; glasses and sunglasses. All follow the head."""

from __future__ import annotations

import numpy as np

from simgen.humanoid.looks.accessory import Accessory
from simgen.humanoid.looks.complexion import _smoothstep
from simgen.humanoid.looks.hair import Head, cap_surface, edge_taper
from simgen.humanoid.looks.look import Headwear, Look
from simgen.humanoid.looks.shapes import blob, double_sided, grid_faces, orient_outward, tube


def _band_cover(head: Head, front: float, side: float, back: float):
    """A cover function: 1 above a band line at front/side/back heights above the eyes (m, scaled)."""
    s = head.s
    c2 = (front + back - 2 * side) / 4
    a, b = side + c2, (front - back) / 2

    def cover(points):
        shp = points.shape[:-1]
        p = points.reshape(-1, 3)
        th = np.arctan2(p[:, 1], p[:, 0] - head.ears[0])
        h = (a + b * np.cos(th) + c2 * np.cos(2 * th)) * s
        return _smoothstep(-0.003 * s, 0.004 * s, p[:, 2] - head.eyes[2] - h).reshape(shp)

    return cover


def _knit_texture(rgb, rgb2, seed: int, cuff: bool, size: int = 64) -> np.ndarray:
    rng = np.random.default_rng(seed)
    c = np.asarray(rgb, np.float32)
    u = np.arange(size)[None, :]
    rib = 0.9 + 0.1 * (np.sin(u * 2 * np.pi / 4) > 0)
    img = np.broadcast_to(c, (size, size, 3)) * rib[..., None]
    img = img * (1 + 0.04 * rng.standard_normal((size, size, 1)))
    if cuff:  # a folded cuff over the bottom rows (v near 0 = the bottom rows of the image)
        img[int(size * 0.72):] *= 0.85
        if rng.random() < 0.4:
            img[int(size * 0.78):int(size * 0.86)] = np.asarray(rgb2, np.float32)
    return (np.clip(img, 0, 1) * 255 + 0.5).astype(np.uint8)


def headwear_parts(head: Head, hw: Headwear, hair_volume: float, seed: int) -> list[Accessory]:
    kind = hw.kind
    if kind == "none":
        return []
    s = head.s
    under = 0.5 * hair_volume * s
    out: list[Accessory] = []
    rgb = tuple(hw.rgb)
    if kind in ("cap", "cap_back"):
        cover = _band_cover(head, 0.038, 0.03, 0.0)
        v, f, uv = cap_surface(head, lambda T, P, t: (0.006 * s + under) * edge_taper(t, 0.1) + 0.002 * s, cover,
                               rows=12, cols=32, theta_max=1.9)
        out.append(Accessory(name="cap", vertices=v, faces=f, rgb=rgb, texture=None, uv=None, skin=("head",)))
        out.append(_visor(head, 0.0 if kind == "cap" else np.pi, 0.033, 0.026, -0.004, 0.004 * s + under, rgb))
        btn = head.map.point(np.array([0.0]), np.array([0.0]), 0.008 * s + under)[0]
        v, f = blob(btn, np.array([0.007, 0.007, 0.004]) * s, rows=4, cols=6)
        out.append(Accessory(name="cap_button", vertices=v, faces=f, rgb=rgb, texture=None, uv=None, skin=("head",)))
    elif kind == "beanie":
        cover = _band_cover(head, 0.03, -0.008, -0.035)
        v, f, uv = cap_surface(head, lambda T, P, t: (0.009 * s + under) * edge_taper(t, 0.08) + 0.002 * s, cover,
                               rows=14, cols=32, theta_max=2.1)
        tex = _knit_texture(hw.rgb, hw.rgb2, seed, cuff=True)
        uv = uv.copy()
        uv[:, 1] = np.clip((uv[:, 1] - uv[:, 1].min()) / max(np.ptp(uv[:, 1]), 1e-6), 0, 1)
        out.append(Accessory(name="beanie", vertices=v, faces=f, rgb=rgb, texture=tex, uv=uv, skin=("head",)))
        if seed % 2 == 0:
            top = head.map.point(np.array([0.0]), np.array([0.0]), 0.03 * s + under)[0]
            v, f = blob(top, np.array([0.025, 0.025, 0.022]) * s, rows=6, cols=8)
            out.append(Accessory(name="pompom", vertices=v, faces=f, rgb=tuple(hw.rgb2), texture=None, uv=None,
                                 skin=("head",)))
    elif kind in ("hat", "sunhat"):
        out += _brimmed(head, hw, under, wide=kind == "sunhat")
    elif kind == "headscarf":
        lm = head.lm

        def cover(points):
            shp = points.shape[:-1]
            p = points.reshape(-1, 3)
            th = np.arctan2(p[:, 1], p[:, 0] - head.ears[0])
            face = (np.abs(th) < 1.05) & (p[:, 2] < head.eyes[2] + 0.032 * s) & (p[:, 0] > head.ears[0])
            return (~face).astype(np.float32).reshape(shp) * _smoothstep(lm["chin"][2] - 0.06 * s,
                                                                          lm["chin"][2] - 0.02 * s,
                                                                          p[:, 2]).reshape(shp)

        v, f, uv = cap_surface(head, lambda T, P, t: (0.008 * s + under) * edge_taper(t, 0.1) + 0.003 * s, cover,
                               rows=18, cols=36, theta_max=2.6)
        out.append(Accessory(name="headscarf", vertices=v, faces=f, rgb=rgb, texture=None, uv=None,
                             skin=("head", "neck")))
    return out


def _band_points(head: Head, phi: np.ndarray, front: float, side: float, back: float, lift: float) -> np.ndarray:
    """Points on the band line (at the given heights above the eyes) at azimuths phi, lifted off the skin."""
    s = head.s
    c2 = (front + back - 2 * side) / 4
    a, b = side + c2, (front - back) / 2
    h = head.eyes[2] + (a + b * np.cos(phi) + c2 * np.cos(2 * phi)) * s
    # Find the polar angle on the sphere map whose surface point has height h at each azimuth.
    th = np.linspace(0.2, 2.4, 80)
    out = []
    for p_, h_ in zip(phi, h, strict=True):
        pts = head.map.point(th, np.full_like(th, p_), lift)
        k = int(np.argmin(np.abs(pts[:, 2] - h_)))
        out.append(pts[k])
    return np.array(out)


def _visor(head: Head, phi0: float, front: float, side: float, back: float, lift: float, rgb) -> Accessory:
    s = head.s
    phis = phi0 + np.linspace(-0.95, 0.95, 13)
    rel = np.angle(np.exp(1j * (phis - phi0)))
    base = _band_points(head, np.angle(np.exp(1j * phis)), front, side, back, lift)
    L = 0.075 * s * np.cos(rel * 0.85) ** 0.6
    out_dir = np.stack([np.cos(phis), np.sin(phis), np.zeros_like(phis)], 1)
    fwd = np.array([np.cos(phi0), np.sin(phi0), 0.0])
    dirs = 0.6 * out_dir + 0.4 * fwd
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    rows = []
    for t in (0.0, 0.5, 1.0):
        p = base + dirs * (L * t)[:, None]
        p[:, 2] -= 0.28 * L * t + 0.01 * s * t * t * np.abs(np.cos(rel))  # tilted down, curved
        rows.append(p)
    v = np.concatenate(rows)
    f = grid_faces(3, len(phis))
    n = np.tile(np.array([0.0, 0.0, 1.0]), (len(v), 1))
    v2, f2, _ = double_sided(v.astype(np.float32), _orient_up(v, f), n.astype(np.float32), 0.004 * s)
    return Accessory(name="visor", vertices=v2, faces=f2, rgb=tuple(rgb), texture=None, uv=None, skin=("head",))


def _orient_up(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    return np.where((n[:, 2] >= 0)[:, None], f, f[:, ::-1]).astype(np.int32)


def _brimmed(head: Head, hw: Headwear, under: float, wide: bool) -> list[Accessory]:
    s = head.s
    band = (0.035, 0.025, 0.005)
    cols = 28
    phis = np.linspace(-np.pi, np.pi, cols, endpoint=False)
    base = _band_points(head, phis, *band, under + 0.006 * s)
    centre_xy = base[:, :2].mean(0)
    rad = base[:, :2] - centre_xy
    height = (0.085 if not wide else 0.07) * s
    top_z = head.top_z + under + 0.02 * s
    rows = []
    for t in np.linspace(0, 1, 5):
        ring = np.concatenate([centre_xy + rad * (1.0 - 0.12 * t ** 2), np.full((cols, 1), 0.0)], 1)
        ring[:, 2] = base[:, 2] + (max(top_z, base[:, 2].max() + height) - base[:, 2]) * t
        rows.append(ring)
    v = np.concatenate(rows + [[np.r_[centre_xy, rows[-1][:, 2].mean() + 0.008 * s]]])
    f = grid_faces(5, cols, wrap=True)
    j = np.arange(cols)
    f = np.concatenate([f, np.stack([np.full(cols, len(v) - 1), 4 * cols + j, 4 * cols + (j + 1) % cols], 1)])
    ctr = np.r_[centre_xy, base[:, 2].mean() + 0.04 * s]
    crown = Accessory(name="hat", vertices=v.astype(np.float32), faces=orient_outward(v, f, ctr), rgb=tuple(hw.rgb),
                      texture=None, uv=None, skin=("head",))
    w = (0.11 if wide else 0.055) * s
    inner = base + np.concatenate([rad / np.linalg.norm(rad, axis=1, keepdims=True) * 0.002, np.zeros((cols, 1))],
                                  1)
    unit = np.concatenate([rad / np.linalg.norm(rad, axis=1, keepdims=True), np.zeros((cols, 1))], 1)
    outer = inner + unit * w
    outer[:, 2] -= (0.25 if wide else 0.1) * w  # droop
    brim_v = np.concatenate([inner, 0.5 * (inner + outer) + np.array([0, 0, 0.004 * s]), outer])
    bf = _orient_up(brim_v, grid_faces(3, cols, wrap=True))
    n = np.tile(np.array([0.0, 0.0, 1.0], np.float32), (len(brim_v), 1))
    bv, bf, _ = double_sided(brim_v.astype(np.float32), bf, n, 0.004 * s)
    brim = Accessory(name="hat_brim", vertices=bv, faces=bf, rgb=tuple(hw.rgb), texture=None, uv=None,
                     skin=("head",))
    band_ring = np.concatenate([rows[0] + np.concatenate([unit[:, :2] * 0.002, np.zeros((cols, 1))], 1),
                                rows[1] + np.concatenate([unit[:, :2] * 0.002, np.zeros((cols, 1))], 1)])
    band_ring[cols:, 2] = band_ring[:cols, 2] + 0.022 * s
    rf = orient_outward(band_ring, grid_faces(2, cols, wrap=True), ctr)
    ribbon_acc = Accessory(name="hat_band", vertices=band_ring.astype(np.float32), faces=rf, rgb=tuple(hw.rgb2),
                           texture=None, uv=None, skin=("head",))
    return [crown, brim, ribbon_acc]


def glasses_parts(head: Head, kind: str, look: Look) -> list[Accessory]:
    """Glasses: two rims, a bridge and the temples back to the ears; sunglasses add dark lenses."""
    if kind == "none":
        return []
    lm, s = head.lm, head.s
    rng = np.random.default_rng(look.seed + 5)
    frame_rgb = tuple(float(x) for x in (rng.choice([[0.05, 0.05, 0.05], [0.3, 0.18, 0.1], [0.55, 0.55, 0.56],
                                                     [0.6, 0.45, 0.2]])))
    w, h = 0.024 * s, 0.017 * s * (1.0 if kind == "glasses" else 1.15)
    out_v, out_f = [], []
    n0 = 0
    lens_v, lens_f = [], []
    for side in ("left", "right"):
        e = lm[f"{side}_eye"]
        c = np.array([e[0] + 0.012 * s, e[1] * 1.05, e[2]])
        ang = np.linspace(0, 2 * np.pi, 14)
        ring = c + np.stack([0.004 * s * np.cos(ang) ** 2, w * np.cos(ang), h * np.sin(ang)], 1)
        v, f = tube(ring, np.full(len(ring), 0.0018 * s), sides=5, caps=False)
        out_v.append(v)
        out_f.append(f + n0)
        n0 += len(v)
        if kind == "sunglasses":
            disc = np.concatenate([[c + np.array([0.001, 0, 0])], ring[:-1]])
            k = len(ring) - 1
            df = np.stack([np.zeros(k, int), 1 + np.arange(k), 1 + (np.arange(k) + 1) % k], 1)
            lens_v.append(disc)
            lens_f.append(df)
        temple_end = lm[f"{side}_ear"] + np.array([0.005 * s, 0, 0.006 * s])
        path = np.stack([c + np.array([0, np.sign(e[1]) * w, 0.004 * s]), temple_end])
        path = np.stack([path[0] + (path[1] - path[0]) * t for t in np.linspace(0, 1, 4)])
        v, f = tube(path, np.full(4, 0.0016 * s), sides=4)
        out_v.append(v)
        out_f.append(f + n0)
        n0 += len(v)
    le, re = lm["left_eye"], lm["right_eye"]
    bridge = np.array([[le[0] + 0.013 * s, le[1] * 1.05 - w, le[2] + 0.004 * s],
                       [0.5 * (le[0] + re[0]) + 0.016 * s, 0.0, le[2] + 0.006 * s],
                       [re[0] + 0.013 * s, re[1] * 1.05 + w, re[2] + 0.004 * s]])
    v, f = tube(bridge, np.full(3, 0.0016 * s), sides=4)
    out_v.append(v)
    out_f.append(f + n0)
    parts = [Accessory(name="glasses", vertices=np.concatenate(out_v).astype(np.float32),
                       faces=np.concatenate(out_f).astype(np.int32), rgb=frame_rgb, texture=None, uv=None,
                       skin=("head",))]
    if lens_v:
        v = np.concatenate(lens_v)
        f = np.concatenate([lens_f[0], lens_f[1] + len(lens_v[0])])
        n = np.tile(np.array([1.0, 0.0, 0.0], np.float32), (len(v), 1))
        f = np.where((np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])[:, 0] >= 0)[:, None], f, f[:, ::-1])
        v2, f2, _ = double_sided(v.astype(np.float32), f.astype(np.int32), n, 0.001)
        parts.append(Accessory(name="sunglass_lenses", vertices=v2, faces=f2, rgb=(0.04, 0.04, 0.05), texture=None,
                               uv=None, skin=("head",)))
    return parts

