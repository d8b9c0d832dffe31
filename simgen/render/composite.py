"""Putting rendered people on real photographs.

Backdrop compositing: the scene is rendered as usual (same geometry, so the same labels), but its ground, road,
sidewalks and facades are flat grey shadow catchers. In the output, every pixel of a catcher shows the photograph,
darkened by the catcher's shadow factor (rendered brightness over its unshadowed brightness), so people and props
cast their shadows onto the photo; people and props stay rendered, and the sky shows the photo. The photo is placed
so that its horizon row lies on the rendered horizon (given by the camera pitch) and, for panorama views with a
known field of view, at the scale of the rendered camera, so that people stand on its ground at a plausible size.

Sky compositing (any folder of photos without geometry): a fitted photo only where nothing was rendered.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from simgen.scene.owners import BACKGROUND

PANORAMA_FOCAL = 256.0  # px: the 90-degree, 512 px cube faces of the shipped panorama views


@dataclass(frozen=True)
class Placement:
    """Where a photo goes in the frame: scale and the top-left of the frame in the scaled photo (px)."""

    scale: float
    x0: float
    y0: float


def horizon_row(height: int, fovy_deg: float, pitch_rad: float) -> float:
    """Image row (px from the top) of the horizon of a camera pitched by `pitch_rad` (up positive)."""
    f = 0.5 * height / np.tan(np.radians(fovy_deg) / 2)
    return 0.5 * height + f * np.tan(pitch_rad)


def place_photo(
    photo_hw: tuple[int, int],
    horizon_frac: float,
    width: int,
    height: int,
    horizon_px: float,
    rng: np.random.Generator,
    focal_px: float | None = None,
    photo_focal: float | None = None,
    zoom: tuple[float, float] = (1.0, 1.3),
) -> Placement:
    """Scale and offset of a photo (h, w) so that it covers the frame and its horizon row lands on `horizon_px`
    (as close as covering allows); with both focal lengths known, the scale makes the photo's camera match."""
    ph, pw = photo_hw
    cover = max(width / pw, height / ph)
    if focal_px is not None and photo_focal is not None:
        scale = max(cover, focal_px / photo_focal)
    else:
        scale = cover * float(rng.uniform(*zoom))
    y0 = horizon_frac * ph * scale - horizon_px
    y0 = float(np.clip(y0, 0.0, ph * scale - height))
    x0 = float(rng.uniform(0.0, max(0.0, pw * scale - width)))
    return Placement(scale, x0, y0)


def warp_photo(photo: np.ndarray, p: Placement, width: int, height: int) -> np.ndarray:
    """The frame-sized view of `photo` under placement `p` (area-averaged when shrinking)."""
    m = np.float32([[p.scale, 0, -p.x0], [0, p.scale, -p.y0]])
    interp = cv2.INTER_AREA if p.scale < 1 else cv2.INTER_LINEAR
    return cv2.warpAffine(photo, m, (width, height), flags=interp, borderMode=cv2.BORDER_REFLECT)


NEAR_MARGIN_M = 2.0  # props up to this far behind the farthest visible person are among the people, and stay
SHADOW_SLACK_M = 0.5  # a caught shadow is kept within a caster's shadow length (+ this) of it
FLAT_HEIGHTS_M = (0.0, 0.12)  # the ground and road, the sidewalk tops (simgen.scene.world.SIDEWALK_HEIGHT)
FLAT_TOL_M = 0.015
LIT_PERCENTILE = 95  # of the flat catchers' brightness: their unshadowed colour


def world_points(depth: np.ndarray, u: np.ndarray, v: np.ndarray, K: np.ndarray,
                 cam_to_world_mm: np.ndarray) -> np.ndarray:
    """(N, 3) world points (m) seen at pixels (u, v) (N,) with depth (N,) (m along the camera axis)."""
    z = depth.astype(np.float64)
    y = (K[1, 2] - v - 0.5) * z / K[1, 1]
    x = (u + 0.5 - K[0, 2] + K[0, 1] * y / np.maximum(z, 1e-9)) * z / K[0, 0]
    R, t = cam_to_world_mm[:3, :3], cam_to_world_mm[:3, 3] / 1000.0
    return np.stack([R[i, 0] * x + R[i, 1] * y + R[i, 2] * z + t[i] for i in range(3)], axis=-1)


@dataclass(frozen=True)
class Casters:
    """Objects that stand on the ground: world centre (N, 2) m, horizontal radius (N,) m and top height (N,) m."""

    xy: np.ndarray
    radius: np.ndarray
    top: np.ndarray


def casters_of(model, data, geom_groups: list[np.ndarray]) -> Casters:
    """One caster per group of geom ids (a prop's or a person's geoms), from the posed geoms' bounding spheres."""
    xy, radius, top = [], [], []
    for g in geom_groups:
        p = data.geom_xpos[g]
        rb = model.geom_rbound[g]
        c = p[:, :2].mean(axis=0)
        xy.append(c)
        radius.append(float(np.max(np.linalg.norm(p[:, :2] - c, axis=1) + rb)))
        top.append(float(np.max(p[:, 2] + rb)))
    return Casters(np.array(xy).reshape(-1, 2), np.array(radius), np.array(top))


# what a rendered pixel is, in backdrop compositing (a per-geom lookup table of the episode)
RENDERED, WALL, FLAT, RAISED, DROPPED = 0, 1, 2, 3, 4  # WALL..DROPPED show the photo; FLAT and RAISED catch shadows


class Backdrop:
    """Backdrop compositing of one episode: the photo is the background, rendered pixels stay only where they can
    matter to a person.

    The ground, road, sidewalks and facades are flat grey shadow catchers: every catcher pixel shows the photo,
    darkened on the horizontal faces by the shadow factor (rendered brightness over the catchers' unshadowed
    brightness, the same for all of them: one flat grey material under directional light). People always stay
    rendered. A prop stays only in frames where it stands among or in front of the people (its nearest point at
    most NEAR_MARGIN_M behind the farthest visible person): a prop behind everyone can never occlude a person and
    would float on the photo's own scenery, so the photo shows there instead, and shadows are caught only within
    the shadow length of a person or a prop that stays. Only pixels are chosen here; the geometry (and so every
    label) is the same with and without the photo."""

    def __init__(self, model, data, people_geoms: list[np.ndarray], sun_dir, shadows: bool = True) -> None:
        """`people_geoms`: per person, geoms whose bounding spheres cover the body (its colliders do, for any body
        model), the casters of the people's shadows."""
        import mujoco

        from simgen.scene.world import BACKDROP_GEOMS, FLAT_GEOMS, RAISED_FLAT_GEOMS

        n = model.ngeom
        # indexed by part id + 1 (0: nothing drawn; 1..ngeom: geoms; then skins, which are people: RENDERED)
        self.kind = np.full(n + model.nskin + 1, RENDERED, np.uint8)
        self.prop_of = np.full(n + model.nskin + 1, -1, np.int64)
        bodies: dict[int, list[int]] = {}
        for g in range(n):
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
            if name.startswith(BACKDROP_GEOMS):
                self.kind[g + 1] = FLAT if name.startswith(FLAT_GEOMS) else RAISED if name.startswith(
                    RAISED_FLAT_GEOMS) else WALL
                continue
            b = int(model.geom_bodyid[g])
            if (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or "").startswith("prop"):
                bodies.setdefault(b, []).append(g)
        self.prop_geoms = [np.array(gs) for gs in bodies.values()]
        for k, gs in enumerate(self.prop_geoms):
            self.prop_of[gs + 1] = k
        self.props = casters_of(model, data, self.prop_geoms)
        self.people_geoms = people_geoms
        self.shadows = shadows
        d = np.asarray(sun_dir, float)
        self.shadow_per_m = float(np.hypot(d[0], d[1])) / max(-d[2], 0.05)  # shadow length per metre of height

    def kept_props(self, cam, owner: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """(P,) bool: the props that stay rendered in this frame."""
        person = owner >= 0
        if not self.prop_geoms or not person.any():
            return np.zeros(len(self.prop_geoms), bool)
        far = float(depth[person].max())
        centre = np.column_stack([self.props.xy, self.props.top / 2])
        nearest = cam.world_to_cam_mm(centre)[:, 2] / 1000.0 - self.props.radius
        return nearest <= far + NEAR_MARGIN_M

    def composite(self, rgb: np.ndarray, photo_view: np.ndarray, owner: np.ndarray, geom_map: np.ndarray,
                  depth: np.ndarray, cam, model, data) -> np.ndarray:
        """The frame on the photo: people and the props that stay, rendered; everything else the photo, with the
        caught shadows of what stays."""
        keep = self.kept_props(cam, owner, depth)
        lut = self.kind.copy()
        lut[(self.prop_of >= 0) & ~np.append(keep, True)[self.prop_of]] = DROPPED
        kind = np.take(lut, geom_map + 1)  # geom_map: the part map of owner_maps (-1, a geom id, ngeom + skin id)
        kind[owner == BACKGROUND] = WALL  # the sky: the photo as it is
        shaded = photo_view
        if self.shadows:
            found = self._shadows(rgb, kind, depth, cam, model, data, keep)
            if found is not None:
                ys, xs, f = found
                shaded = photo_view.copy()
                shaded[ys, xs] = (shaded[ys, xs] * f[:, None] + 0.5).astype(np.uint8)
        show = cv2.compare(kind, RENDERED, cv2.CMP_GT)  # 255 where the photo shows
        out = rgb.copy()
        cv2.copyTo(shaded, show, out)
        # soft silhouettes, as a lens gives: blend the rendered edge pixels with the photo
        alpha = cv2.GaussianBlur(show, (3, 3), 0.6)
        edge = cv2.findNonZero(cv2.inRange(alpha, 1, 254))
        if edge is not None:
            xs, ys = edge.reshape(-1, 2).T
            a = alpha[ys, xs].astype(np.float32)[:, None] * np.float32(1 / 255)
            out[ys, xs] = (rgb[ys, xs] * (1 - a) + shaded[ys, xs] * a + 0.5).astype(np.uint8)
        return out

    def _shadows(self, rgb, kind, depth, cam, model, data, keep):
        """(rows, cols, factor) of the caught shadow pixels, or None: horizontal catcher pixels darker than the
        catchers' unshadowed brightness, within the shadow length of a person or a kept prop."""
        K, T = cam.K, cam.cam_to_world_mm()
        raised = cv2.findNonZero(cv2.compare(kind, RAISED, cv2.CMP_EQ))
        if raised is not None:  # sidewalks: their tops catch shadows, the kerb sides keep the photo as it is
            xs, ys = raised.reshape(-1, 2).T
            h = world_points(depth[ys, xs], xs, ys, K, T)[:, 2]
            top = np.zeros(h.shape, bool)
            for z in FLAT_HEIGHTS_M:
                top |= np.abs(h - z) < FLAT_TOL_M
            kind[ys[top], xs[top]] = FLAT
        flat = cv2.compare(kind, FLAT, cv2.CMP_EQ)
        gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
        hist = cv2.calcHist([gray], [0], flat, [256], [0, 256]).ravel()
        if not hist.sum():
            return None
        ref = int(np.searchsorted(np.cumsum(hist), LIT_PERCENTILE / 100.0 * hist.sum()))
        if ref <= 1:
            return None
        dark = cv2.findNonZero(cv2.bitwise_and(flat, cv2.compare(gray, ref, cv2.CMP_LT)))
        if dark is None:
            return None
        xs, ys = dark.reshape(-1, 2).T
        people = [g for g in self.people_geoms if len(g)]
        casters = [casters_of(model, data, people)] if people else []
        if keep.any():
            casters.append(Casters(self.props.xy[keep], self.props.radius[keep], self.props.top[keep]))
        if not casters:
            return None
        xy = np.concatenate([c.xy for c in casters])
        reach = np.concatenate([c.radius + np.maximum(c.top, 0.0) * self.shadow_per_m for c in casters])
        p = world_points(depth[ys, xs], xs, ys, K, T)[:, :2]
        d2 = ((p[:, None, :] - xy[None, :, :]) ** 2).sum(axis=-1)
        near = (d2 <= (reach + SHADOW_SLACK_M)[None, :] ** 2).any(axis=1)
        f = gray[ys[near], xs[near]].astype(np.float32) / np.float32(ref)
        return ys[near], xs[near], f


def composite_sky(rgb: np.ndarray, photo_view: np.ndarray, owner: np.ndarray) -> np.ndarray:
    """The photo where nothing was rendered (the sky), with a soft edge."""
    alpha = cv2.GaussianBlur((owner == BACKGROUND).astype(np.float32), (3, 3), 0.6)[..., None]
    return (rgb * (1 - alpha) + photo_view * alpha + 0.5).astype(np.uint8)
