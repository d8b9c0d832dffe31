"""The static world of a scene: ground, road and sidewalks, building facades, sky, sun and props (cars, poles,
bins, trees, hydrants, benches, bollards, signs, planters).

Everything is randomised per episode from a numpy Generator (sample_environment) and added to an
mujoco.MjSpec (add_environment). World frame: z up, metres; the street runs along x, centred on y = 0.
Textures are generated in numpy (asphalt grain, paving tiles, grass) unless the episode gives photo textures
(`photo_textures`, `sky_image`: the photo-textured world, simgen.scene.photos) or is a backdrop episode
(`backdrop`: ground and facades are flat grey shadow catchers that the compositor replaces by a photograph).
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass, field

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

LAYOUTS = ("street", "plaza")
PROP_KINDS = ("car", "pole", "bin", "tree", "hydrant", "bench", "bollard", "sign", "planter")
#: Car body colours in roughly their share of real traffic (white, black, grey, silver lead), HSV-free RGB.
CAR_COLOURS = (
    ((0.92, 0.92, 0.9), 0.24), ((0.05, 0.05, 0.06), 0.2), ((0.35, 0.36, 0.38), 0.16), ((0.66, 0.67, 0.68), 0.13),
    ((0.08, 0.14, 0.35), 0.09), ((0.55, 0.06, 0.06), 0.08), ((0.25, 0.17, 0.1), 0.03), ((0.12, 0.3, 0.16), 0.03),
    ((0.85, 0.6, 0.1), 0.02), ((0.4, 0.55, 0.75), 0.02),
)
#: Car classes: length, width, body height (m) and their shares.
CAR_CLASSES = (((3.9, 1.7, 0.62), 0.3), ((4.6, 1.8, 0.66), 0.4), ((4.8, 1.9, 0.85), 0.22), ((5.3, 2.0, 1.25), 0.08))
SIDEWALK_HEIGHT = 0.12
SHADOW_CLIP = 0.75  # the sun's shadow map covers +-SHADOW_CLIP * stat.extent metres
PARKED_CAR_OFFSET = 1.1  # parked cars' centre line, metres inside the kerb


@dataclass(frozen=True)
class Prop:
    kind: str
    x: float
    y: float
    yaw_deg: float = 0.0
    scale: float = 1.0
    rgb: tuple[float, float, float] = (0.5, 0.5, 0.5)
    size: tuple[float, float, float] = (0.0, 0.0, 0.0)  # cars: length, width, body height (0 = default)


@dataclass(frozen=True)
class Building:
    x: float
    y: float
    length: float  # along the facade
    depth: float
    height: float
    yaw_deg: float = 0.0
    rgb: tuple[float, float, float] = (0.6, 0.58, 0.55)


@dataclass
class EnvironmentParams:
    layout: str = "street"
    road_width: float = 7.0
    sidewalk_width: float = 3.0
    ground_rgb: tuple[float, float, float] = (0.35, 0.35, 0.33)
    road_rgb: tuple[float, float, float] = (0.22, 0.22, 0.23)
    sidewalk_rgb: tuple[float, float, float] = (0.55, 0.53, 0.5)
    sky_top: tuple[float, float, float] = (0.35, 0.55, 0.85)
    sky_bottom: tuple[float, float, float] = (0.8, 0.85, 0.9)
    sun_dir: tuple[float, float, float] = (0.4, 0.3, -0.85)
    sun_rgb: tuple[float, float, float] = (0.8, 0.78, 0.72)
    ambient_rgb: tuple[float, float, float] = (0.35, 0.35, 0.38)
    shadows: bool = True
    texture_seed: int = 0
    props: list[Prop] = field(default_factory=list)
    buildings: list[Building] = field(default_factory=list)
    sky_fill_rgb: tuple[float, float, float] | None = None  # light from the sky (None: a share of sky_bottom)
    shadow_softness: float = 0.0  # sun bulb radius, m
    headlight: float = 0.0
    backdrop: bool = False  # flat grey ground and facades (shadow catchers for the backdrop compositor)
    photo_textures: dict = field(default_factory=dict, compare=False)  # kind -> RGB uint8 (road, sidewalk, ...)
    sky_image: object = field(default=None, compare=False)  # (6W, W, 3) uint8 skybox strip or None

    def ground_height(self, x: float, y: float) -> float:
        """Height (m) of the walkable surface at (x, y): sidewalks are raised by the kerb."""
        if self.layout == "street" and self.road_width / 2 <= abs(y) <= self.road_width / 2 + self.sidewalk_width:
            return SIDEWALK_HEIGHT
        return 0.0


def _rgb(h: float, s: float, v: float) -> tuple[float, float, float]:
    return tuple(float(c) for c in colorsys.hsv_to_rgb(h % 1.0, s, v))


def _ground_color(rng: np.random.Generator) -> tuple[float, float, float]:
    kind = rng.choice(["grass", "dirt", "paving"])
    if kind == "grass":
        return _rgb(rng.uniform(0.2, 0.33), rng.uniform(0.3, 0.6), rng.uniform(0.3, 0.55))
    if kind == "dirt":
        return _rgb(rng.uniform(0.06, 0.12), rng.uniform(0.2, 0.45), rng.uniform(0.3, 0.55))
    return _rgb(rng.uniform(0, 1), rng.uniform(0, 0.08), rng.uniform(0.35, 0.6))


def sample_environment(
    rng: np.random.Generator,
    layout: str = "street",
    *,
    props: dict[str, int] | None = None,
    street_length: float = 60.0,
    keep_clear: list[tuple[float, float, float]] | None = None,
    shadows: bool = True,
) -> EnvironmentParams:
    """Randomise ground, sky, light and props. `props` gives the count per kind; `keep_clear` lists
    (x, y, radius) discs where no prop may stand (actor paths, the camera)."""
    if layout not in LAYOUTS:
        raise ValueError(f"unknown layout {layout!r}, expected one of {LAYOUTS}")
    elev = np.radians(rng.uniform(35, 80))  # a low sun makes long shadow-map acne on the props
    azim = rng.uniform(0, 2 * np.pi)
    sun_dir = (-np.cos(elev) * np.cos(azim), -np.cos(elev) * np.sin(azim), -np.sin(elev))
    warmth = rng.uniform(-0.08, 0.1)
    intensity = rng.uniform(0.55, 1.0)
    sun_rgb = tuple(float(np.clip(intensity * (1 + k * warmth), 0, 1)) for k in (1.0, 0.3, -1.0))
    amb = rng.uniform(0.3, 0.5)
    env = EnvironmentParams(
        layout=layout,
        road_width=float(rng.uniform(5.5, 9.0)),
        sidewalk_width=float(rng.uniform(2.0, 4.5)),
        ground_rgb=_ground_color(rng),
        road_rgb=_rgb(rng.uniform(0, 1), rng.uniform(0, 0.05), rng.uniform(0.18, 0.4)),
        sidewalk_rgb=_rgb(rng.uniform(0.05, 0.12), rng.uniform(0, 0.15), rng.uniform(0.45, 0.75)),
        sky_top=_rgb(rng.uniform(0.55, 0.65), rng.uniform(0.1, 0.7), rng.uniform(0.5, 0.95)),
        sky_bottom=_rgb(rng.uniform(0.5, 0.7), rng.uniform(0.0, 0.2), rng.uniform(0.7, 1.0)),
        sun_dir=tuple(float(c) for c in sun_dir),
        sun_rgb=sun_rgb,
        ambient_rgb=tuple(float(amb * c) for c in (1.0, 1.0, 1.05)),
        shadows=shadows,
        texture_seed=int(rng.integers(0, 2**31)),
    )
    env.props = sample_props(rng, env, props or {}, street_length, keep_clear or [])
    return env


def sample_buildings(rng: np.random.Generator, env: EnvironmentParams, count: int, length: float) -> list[Building]:
    """`count` building blocks: along both sides of the street behind the sidewalks, or on a ring around a plaza
    (far enough that they stand behind every person the cameras see)."""
    out = []
    for k in range(int(count)):
        h = float(rng.uniform(6.0, 22.0))
        rgb = _rgb(rng.uniform(0.03, 0.12), rng.uniform(0.05, 0.35), rng.uniform(0.45, 0.85))
        if env.layout == "street":
            side = 1.0 if k % 2 else -1.0
            seg = max(length, 20.0) / max(1, (count + 1) // 2)
            x = -max(length, 20.0) / 2 + seg * (k // 2 + 0.5) + float(rng.uniform(-0.15, 0.15)) * seg
            depth = float(rng.uniform(6.0, 12.0))
            y = side * (env.road_width / 2 + env.sidewalk_width + float(rng.uniform(0.3, 2.0)) + depth / 2)
            out.append(Building(x, y, seg * float(rng.uniform(0.8, 1.0)), depth, h, 0.0, rgb))
        else:
            a = 2 * np.pi * (k + float(rng.uniform(-0.3, 0.3))) / max(1, count)
            r = float(rng.uniform(42.0, 60.0))
            out.append(Building(float(r * np.cos(a)), float(r * np.sin(a)), float(rng.uniform(14.0, 30.0)),
                                float(rng.uniform(8.0, 14.0)), h, float(np.degrees(a) + 90.0), rgb))
    return out


def sample_props(
    rng: np.random.Generator,
    env: EnvironmentParams,
    counts: dict[str, int],
    length: float,
    keep_clear: list[tuple[float, float, float]],
) -> list[Prop]:
    """Place `counts[kind]` props of each kind in `env`, away from the `keep_clear` discs (x, y, radius)."""
    unknown = set(counts) - set(PROP_KINDS)
    if unknown:
        raise ValueError(f"unknown prop kind(s) {sorted(unknown)}, expected {PROP_KINDS}")
    props: list[Prop] = []
    half_road = env.road_width / 2
    for kind in PROP_KINDS:
        for _ in range(int(counts.get(kind, 0))):
            for _attempt in range(30):
                side = rng.choice([-1.0, 1.0])
                x = float(rng.uniform(-length / 2, length / 2))
                if env.layout == "plaza":
                    r, a = rng.uniform(4, length / 2), rng.uniform(0, 2 * np.pi)
                    x, y = float(r * np.cos(a)), float(r * np.sin(a))
                    yaw = float(rng.uniform(0, 360))
                elif kind == "car":  # parked along the kerb, facing along the street
                    y, yaw = side * (half_road - PARKED_CAR_OFFSET), float(rng.choice([0.0, 180.0]) + rng.normal(0, 3))
                else:  # on the sidewalk near the kerb
                    y, yaw = side * (half_road + rng.uniform(0.4, 1.0)), float(rng.uniform(0, 360))
                radius = 2.6 if kind == "car" else 1.1 if kind == "bench" else 0.6
                if all((x - cx) ** 2 + (y - cy) ** 2 > (radius + cr) ** 2 for cx, cy, cr in keep_clear) and all(
                    (x - p.x) ** 2 + (y - p.y) ** 2 > (radius + 0.8) ** 2 for p in props
                ):
                    break
            else:
                continue  # no free spot: leave this prop out
            size = (0.0, 0.0, 0.0)
            if kind == "car":
                colours, shares = zip(*CAR_COLOURS, strict=True)
                base = np.array(colours[int(rng.choice(len(colours), p=np.array(shares) / sum(shares)))])
                rgb = tuple(float(c) for c in np.clip(base * rng.uniform(0.9, 1.08), 0, 1))
                classes, cshares = zip(*CAR_CLASSES, strict=True)
                size = classes[int(rng.choice(len(classes), p=np.array(cshares) / sum(cshares)))]
            elif kind == "tree":
                rgb = _rgb(rng.uniform(0.22, 0.38), rng.uniform(0.4, 0.8), rng.uniform(0.25, 0.55))
            else:
                rgb = _rgb(rng.uniform(0, 1), rng.uniform(0, 0.6), rng.uniform(0.2, 0.8))
            props.append(Prop(kind, x, y, yaw, float(rng.uniform(0.85, 1.15)), rgb, size))
    return props


# --- textures ---------------------------------------------------------------------------------


def _noise_texture(
    rng: np.random.Generator, rgb: tuple[float, float, float], size: int, grain: float, blotch: float
) -> np.ndarray:
    import cv2

    base = np.array(rgb) * 255.0
    fine = cv2.GaussianBlur(rng.normal(0, grain, (size, size)).astype(np.float32), (0, 0), 0.8)[..., None]
    coarse = rng.normal(0, blotch, (size // 8, size // 8)).astype(np.float32)
    coarse = cv2.resize(coarse, (size, size), interpolation=cv2.INTER_CUBIC)[..., None]
    img = base * float(1.0 + 0.08 * rng.normal()) + fine + coarse
    return np.clip(img, 0, 255).astype(np.uint8)


def _tile_texture(rng: np.random.Generator, rgb: tuple[float, float, float], size: int, tiles: int) -> np.ndarray:
    img = _noise_texture(rng, rgb, size, 10.0, 6.0).astype(np.float64)
    step = size // tiles
    for t in range(tiles):
        img[t * step : t * step + 2] *= 0.7
        img[:, t * step : t * step + 2] *= 0.7
        for u in range(tiles):
            img[t * step + 2 : (t + 1) * step, u * step + 2 : (u + 1) * step] *= rng.uniform(0.9, 1.1)
    return np.clip(img, 0, 255).astype(np.uint8)


def _add_texture(spec: mujoco.MjSpec, name: str, img: np.ndarray, repeat: tuple[float, float]) -> str:
    tex = spec.add_texture()
    tex.name = f"tex_{name}"
    tex.type = mujoco.mjtTexture.mjTEXTURE_2D
    tex.height, tex.width, tex.nchannel = img.shape[0], img.shape[1], 3
    tex.data = np.ascontiguousarray(img).tobytes()
    mat = spec.add_material()
    mat.name = f"mat_{name}"
    mat.textures[int(mujoco.mjtTextureRole.mjTEXROLE_RGB)] = tex.name
    mat.texrepeat = list(repeat)
    mat.specular = 0.1
    mat.shininess = 0.1
    return mat.name


def _quat_z(yaw_deg: float) -> list[float]:
    x, y, z, w = Rotation.from_euler("z", yaw_deg, degrees=True).as_quat()
    return [w, x, y, z]


def _geom(parent, gtype, size, pos, rgba=None, material=None, quat=None, name=None, castshadow=True):
    g = parent.add_geom()
    g.castshadow = castshadow  # flat ground casting onto itself only makes shadow acne
    g.type = gtype
    g.size = list(size) + [0.0] * (3 - len(size))
    g.pos = list(pos)
    if quat is not None:
        g.quat = quat
    if rgba is not None:
        g.rgba = list(rgba)
    if material is not None:
        g.material = material
    if name is not None:
        g.name = name
    return g


# --- building ---------------------------------------------------------------------------------


GREY = (0.5, 0.5, 0.5)  # backdrop shadow catchers: flat, untextured, not specular
BACKDROP_GEOMS = ("ground", "road", "sidewalk-1", "sidewalk+1", "centreline", "building")  # name prefixes
FLAT_GEOMS = ("ground", "road", "centreline")  # catchers that are horizontal everywhere (shadows are caught on them)
RAISED_FLAT_GEOMS = ("sidewalk",)  # catchers with a horizontal top and vertical sides


def _photo_texture(spec, name: str, img: np.ndarray, repeat: tuple[float, float]) -> str:
    import cv2

    img = cv2.resize(np.ascontiguousarray(img), (256, 256), interpolation=cv2.INTER_AREA)
    return _add_texture(spec, name, img, repeat)


def _grey(spec: mujoco.MjSpec) -> str:
    mat = spec.add_material()
    mat.name = "mat_catcher"
    mat.rgba = [*GREY, 1.0]
    mat.specular = 0.0
    mat.shininess = 0.0
    mat.reflectance = 0.0
    return mat.name


def _surface(spec, env: EnvironmentParams, rng, kind: str, procedural, repeat) -> str:
    """The material of a walkable surface: grey catcher (backdrop), a photo texture, or a procedural texture."""
    if env.backdrop:
        return "mat_catcher"
    if kind in env.photo_textures:
        metres = {"ground": 6.0, "road": 5.0, "sidewalk": 3.0}[kind]  # one texture tile covers this many metres
        return _photo_texture(spec, kind, env.photo_textures[kind], (repeat[0] / metres, repeat[1] / metres))
    return _add_texture(spec, kind, procedural(), repeat)


def add_environment(spec: mujoco.MjSpec, env: EnvironmentParams, extent: float = 80.0) -> None:
    """Add ground, road, sidewalks, buildings, sky, lights and props to `spec` (all static, in the worldbody)."""
    rng = np.random.default_rng(env.texture_seed)
    wb = spec.worldbody
    T = mujoco.mjtGeom
    if env.backdrop:
        _grey(spec)
    ground = _surface(spec, env, rng, "ground", lambda: _noise_texture(rng, env.ground_rgb, 128, 14.0, 10.0),
                      (extent / 2,) * 2)
    _geom(wb, T.mjGEOM_PLANE, (extent, extent, 0.1), (0, 0, 0), material=ground, name="ground", castshadow=False)
    if env.layout == "street":
        road = _surface(spec, env, rng, "road", lambda: _noise_texture(rng, env.road_rgb, 128, 9.0, 5.0),
                        (extent / 3, 3))
        _geom(
            wb,
            T.mjGEOM_BOX,
            (extent, env.road_width / 2, 0.002),
            (0, 0, 0.002),
            material=road,
            name="road",
            castshadow=False,
        )
        walk = _surface(spec, env, rng, "sidewalk", lambda: _tile_texture(rng, env.sidewalk_rgb, 128, 4),
                        (extent / 1.5, 2))
        for side in (-1, 1):
            y = side * (env.road_width / 2 + env.sidewalk_width / 2)
            _geom(
                wb,
                T.mjGEOM_BOX,
                (extent, env.sidewalk_width / 2, SIDEWALK_HEIGHT / 2),
                (0, y, SIDEWALK_HEIGHT / 2),
                material=walk,
                name=f"sidewalk{side:+d}",
                castshadow=False,
            )
        line = dict(material="mat_catcher") if env.backdrop else dict(rgba=(0.92, 0.92, 0.88, 1))
        for k in range(int(extent / 3)):  # dashed centre line
            x = -extent + 6 * k
            _geom(wb, T.mjGEOM_BOX, (1.5, 0.07, 0.001), (x, 0, 0.005), castshadow=False, name=f"centreline{k}",
                  **line)
    facades = env.photo_textures.get("facades", [])
    for i, b in enumerate(env.buildings):
        if env.backdrop:
            mat = dict(material="mat_catcher")
        elif facades:
            img = facades[i % len(facades)]
            mat = dict(material=_photo_texture(spec, f"facade{i}", img, (1.0, 1.0)))
        else:
            mat = dict(rgba=(*b.rgb, 1.0))
        body = wb.add_body()
        body.name = f"building{i}"
        body.pos = [b.x, b.y, 0.0]
        body.quat = _quat_z(b.yaw_deg)
        _geom(body, T.mjGEOM_BOX, (b.length / 2, b.depth / 2, b.height / 2), (0, 0, b.height / 2),
              name=f"building{i}", castshadow=False, **mat)
    sky = spec.add_texture()
    sky.name = "sky"
    sky.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
    if env.sky_image is not None and not env.backdrop:
        strip = np.ascontiguousarray(env.sky_image)
        sky.width, sky.height, sky.nchannel = strip.shape[1], strip.shape[0], 3
        sky.data = strip.tobytes()
    else:
        sky.builtin = mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
        sky.rgb1, sky.rgb2 = list(env.sky_top), list(env.sky_bottom)
        sky.width, sky.height = 256, 1536
    sun = wb.add_light()
    sun.name = "sun"
    sun.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    sun.dir = list(env.sun_dir)
    sun.pos = [0, 0, 30]
    sun.diffuse = list(env.sun_rgb)
    sun.specular = [0.1, 0.1, 0.1]
    sun.ambient = list(env.ambient_rgb)
    sun.castshadow = bool(env.shadows)
    sun.bulbradius = float(env.shadow_softness)
    # Skylight: a soft fill from above and from the far side, so people facing away from the sun are not
    # black silhouettes (MuJoCo has no global illumination).
    for k, direction in enumerate(([0.0, 0.0, -1.0], [-env.sun_dir[0], -env.sun_dir[1], -0.5])):
        fill = wb.add_light()
        fill.name = f"fill{k}"
        fill.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
        fill.dir = direction
        fill.pos = [0, 0, 30]
        if k == 0:
            sky = env.sky_fill_rgb if env.sky_fill_rgb is not None else [0.25 * c for c in env.sky_bottom]
            fill.diffuse = list(sky)
        else:
            fill.diffuse = [0.18, 0.18, 0.18]
        fill.specular = [0, 0, 0]
        fill.castshadow = False
    spec.visual.headlight.active = int(env.headlight > 0)
    spec.visual.headlight.diffuse = [env.headlight] * 3
    spec.visual.headlight.ambient = [0.0] * 3
    # Clip planes are multiples of stat.extent: pin it so near = 0.1 m and far = 400 m in every scene.
    spec.stat.extent = 20.0
    spec.visual.map.znear = 0.005
    spec.visual.map.zfar = 20.0
    spec.visual.map.shadowclip = SHADOW_CLIP
    for i, p in enumerate(env.props):
        _add_prop(wb, p, i, env.ground_height(p.x, p.y))


def _add_prop(wb, p: Prop, index: int, base_z: float = 0.0) -> None:
    T = mujoco.mjtGeom
    body = wb.add_body()
    body.name = f"prop{index}_{p.kind}"
    body.pos = [p.x, p.y, base_z]
    body.quat = _quat_z(p.yaw_deg)
    s = p.scale
    rgba = (*p.rgb, 1.0)
    dark = (0.08, 0.08, 0.08, 1.0)
    first = len(body.geoms) if hasattr(body, "geoms") else 0
    if p.kind == "car":
        length, width, bh = p.size if p.size[0] > 0 else (4.3 * s, 1.8, 0.7)
        top = 0.3 + bh  # body from 0.3 m (wheels) up
        _geom(body, T.mjGEOM_BOX, (length / 2, width / 2, bh / 2), (0, 0, 0.3 + bh / 2), rgba=rgba)
        cabin = 0.28 if bh < 1.0 else 0.06  # vans have a short cabin on a tall body
        _geom(body, T.mjGEOM_BOX, (length * 0.27, width / 2 - 0.07, cabin), (-0.1 * length, 0, top + cabin),
              rgba=rgba)
        _geom(body, T.mjGEOM_BOX, (length * 0.28, width / 2 - 0.05, cabin * 0.66), (-0.1 * length, 0, top + cabin),
              rgba=(0.1, 0.13, 0.16, 1))
        for wx in (-1, 1):  # lights
            _geom(body, T.mjGEOM_BOX, (0.02, 0.18, 0.06), (wx * length / 2, width / 2 - 0.25, 0.3 + bh * 0.7),
                  rgba=(0.95, 0.95, 0.85, 1) if wx > 0 else (0.7, 0.05, 0.05, 1))
            _geom(body, T.mjGEOM_BOX, (0.02, 0.18, 0.06), (wx * length / 2, -(width / 2 - 0.25), 0.3 + bh * 0.7),
                  rgba=(0.95, 0.95, 0.85, 1) if wx > 0 else (0.7, 0.05, 0.05, 1))
        for wx in (-1, 1):
            for wy in (-1, 1):
                _geom(
                    body,
                    T.mjGEOM_CYLINDER,
                    (0.33, 0.11),
                    (wx * length * 0.33, wy * (width / 2 - 0.05), 0.33),
                    rgba=dark,
                    quat=[0.7071068, 0.7071068, 0, 0],
                )
    elif p.kind == "pole":
        h = 3.2 * s
        _geom(body, T.mjGEOM_CYLINDER, (0.05, h / 2), (0, 0, h / 2), rgba=(0.35, 0.36, 0.38, 1))
        _geom(body, T.mjGEOM_BOX, (0.02, 0.3, 0.3), (0, 0, h - 0.35), rgba=rgba)
    elif p.kind == "bin":
        _geom(body, T.mjGEOM_CYLINDER, (0.28 * s, 0.45 * s), (0, 0, 0.45 * s), rgba=rgba)
    elif p.kind == "tree":
        h = 2.6 * s
        _geom(body, T.mjGEOM_CYLINDER, (0.12, h / 2), (0, 0, h / 2), rgba=(0.3, 0.2, 0.12, 1))
        _geom(body, T.mjGEOM_ELLIPSOID, (1.2 * s, 1.2 * s, 1.5 * s), (0, 0, h + 0.9 * s), rgba=rgba)
    elif p.kind == "hydrant":
        _geom(body, T.mjGEOM_CYLINDER, (0.12, 0.35), (0, 0, 0.35), rgba=(0.75, 0.1, 0.08, 1))
        _geom(body, T.mjGEOM_SPHERE, (0.13,), (0, 0, 0.72), rgba=(0.75, 0.1, 0.08, 1))
    elif p.kind == "bench":
        wood = (0.45, 0.3, 0.18, 1.0)
        _geom(body, T.mjGEOM_BOX, (0.8 * s, 0.22, 0.03), (0, 0, 0.45), rgba=wood)
        _geom(body, T.mjGEOM_BOX, (0.8 * s, 0.03, 0.18), (0, -0.22, 0.72), rgba=wood)
        for lx in (-0.7, 0.7):
            _geom(body, T.mjGEOM_BOX, (0.03, 0.22, 0.22), (lx * s, 0, 0.22), rgba=(0.2, 0.2, 0.22, 1))
    elif p.kind == "bollard":
        _geom(body, T.mjGEOM_CYLINDER, (0.08, 0.45 * s), (0, 0, 0.45 * s), rgba=rgba)
    elif p.kind == "sign":
        _geom(body, T.mjGEOM_CYLINDER, (0.035, 1.2), (0, 0, 1.2), rgba=(0.6, 0.6, 0.62, 1))
        _geom(body, T.mjGEOM_CYLINDER, (0.32, 0.01), (0, 0, 2.25), rgba=rgba, quat=[0.7071068, 0.7071068, 0, 0])
    elif p.kind == "planter":
        _geom(body, T.mjGEOM_BOX, (0.5 * s, 0.5 * s, 0.3), (0, 0, 0.3), rgba=(0.55, 0.53, 0.5, 1))
        _geom(body, T.mjGEOM_ELLIPSOID, (0.45 * s, 0.45 * s, 0.35 * s), (0, 0, 0.75),
              rgba=(0.15, 0.35 + 0.1 * s, 0.12, 1))
    else:
        raise ValueError(f"unknown prop kind {p.kind!r}")
    if p.kind in ("car", "tree"):
        # Big boxes and ellipsoids under a directional light show shadow-map acne in MuJoCo; they still receive
        # the people's shadows, and the people (what the labels are about) keep theirs.
        for g in body.geoms[first:]:
            g.castshadow = False
