"""Scenario planners: (config, seed, shard, episode) -> EpisodePlan, deterministically.

rom     range-of-motion and gesture clips on varied bodies, cameras all around at varied heights/distances
circle  actors walking clockwise and counter-clockwise on circles at uniform speed, car-height static
        cameras at 2-26 m: uniform body-phi coverage (SIM-Circle)
c01     a street with parked cars, poles and other props, pedestrians doing labelled actions, and a camera
        on a car driving along the street (SIM-C01-style validation)
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from simgen.generate.episode import ActorPlan, EpisodePlan
from simgen.humanoid.bodies import Body, body_model
from simgen.mocap.clip import Clip
from simgen.mocap.procedural import MOTIONS
from simgen.render.composite import PANORAMA_FOCAL, horizon_row, place_photo, warp_photo
from simgen.render.effects import sample_effects
from simgen.scene.actors import add_head_motion, find_clips, place, retarget_frames, scenario_clip
from simgen.scene.camera import CameraPose, look_at
from simgen.scene.lighting import apply_lighting, sample_lighting
from simgen.scene.photos import load_photo_set, read_photo
from simgen.scene.scenario_config import ScenarioConfig
from simgen.scene.world import (
    PARKED_CAR_OFFSET,
    EnvironmentParams,
    sample_buildings,
    sample_environment,
    sample_props,
)

#: Action labels of all scenarios (the manifest's table; persons/action indexes it).
ACTIONS: tuple[str, ...] = (
    "walk",
    "run",
    "walk_circle",
    "turn",
    "stand",
    "look_around",
    "hitchhike",
    "wave",
    "rom",
    "cross",
    "mocap",
    "trip_fall",
)
#: Random streams of an episode beside the main one (bodies, motions, cameras, layout): the looks of a frame come
#: from their own streams, so turning photos, light or effects on or off never changes anything else of a seed.
STREAMS = {"photos": 1, "lighting": 2, "effects": 3, "scenery": 4}


def episode_rng(seed: int, shard: int, episode: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(shard), int(episode)]))


def stream_rng(seed: int, shard: int, episode: int, stream: str) -> np.random.Generator:
    """The episode's random stream `stream` (a SeedSequence spawned from the episode's own)."""
    ss = np.random.SeedSequence([int(seed), int(shard), int(episode)], spawn_key=(STREAMS[stream],))
    return np.random.default_rng(ss)


def plan_episode(cfg: ScenarioConfig, seed: int, shard: int, episode: int) -> EpisodePlan:
    """The deterministic plan of one episode of a scenario."""
    rng = episode_rng(seed, shard, episode)
    scene_id = shard * cfg.episodes_per_shard + episode
    planner = PLANNERS[cfg.kind]
    plan = planner(cfg, rng, scene_id)
    T = plan.num_frames
    if not plan.frame_indices:
        plan.frame_indices = [t * cfg.frame_stride for t in range(T)]
    plan.frame_dt = 1.0 / cfg.fps
    if cfg.environment.buildings:
        length = max(cfg.environment.street_length_m, 60.0)
        plan.env.buildings = sample_buildings(
            stream_rng(seed, shard, episode, "scenery"), plan.env, cfg.environment.buildings, length
        )
    if cfg.lighting.enabled:
        plan.env = apply_lighting(plan.env, sample_lighting(stream_rng(seed, shard, episode, "lighting"), cfg.lighting))
    fx = stream_rng(seed, shard, episode, "effects")
    plan.sensor = [sample_effects(fx, cfg.sensor, cfg.render.jpeg_quality) for _ in range(T)]
    _photos(cfg, plan, stream_rng(seed, shard, episode, "photos"))
    return plan


# --- shared pieces ----------------------------------------------------------------------------


def _body(cfg: ScenarioConfig, rng: np.random.Generator) -> tuple[Body, int, object, int]:
    """An actor's body and appearance, drawn from their seed ranges with the scenario's body model."""
    bseed = int(rng.integers(cfg.actors.body_seeds[0], cfg.actors.body_seeds[1] + 1))
    aseed = int(rng.integers(cfg.actors.appearance_seeds[0], cfg.actors.appearance_seeds[1] + 1))
    model = body_model(cfg.humanoid.body_model)
    body = model.sample_body(bseed)
    return body, bseed, model.sample_appearance(aseed, body), aseed


def _clip_frames(cfg: ScenarioConfig, clip: Clip, rng: np.random.Generator) -> np.ndarray:
    """Clip frame indices of the rendered frames: a random window, looping short clips."""
    n = cfg.frames_per_episode
    span = (n - 1) * cfg.frame_stride + 1
    start = int(rng.integers(0, max(1, clip.num_frames - span + 1)))
    return np.minimum(start + cfg.frame_stride * np.arange(n), clip.num_frames - 1)


def _duration(cfg: ScenarioConfig) -> float:
    return (cfg.frames_per_episode * cfg.frame_stride + 2) / cfg.fps


def _clip_files(cfg: ScenarioConfig) -> list[Path]:
    return find_clips(cfg.actors.clips) if cfg.actors.clips else []


def _procedural(name: str, cfg: ScenarioConfig, rng: np.random.Generator, **params) -> Clip:
    if name not in MOTIONS:
        raise ValueError(f"actors.motions: unknown built-in motion {name!r}; known: {', '.join(MOTIONS)}")
    seed = int(rng.integers(0, 2**31))
    return MOTIONS[name](seed=seed, duration=max(_duration(cfg), 1.0), fps=cfg.fps, **params)


def _motion_clip(
    cfg: ScenarioConfig, rng: np.random.Generator, names: list[str], clips: list[Path], **params
) -> tuple[Clip, str]:
    """A clip for one actor: a mocap file (share `clip_share`) or a built-in motion; returns (clip, action)."""
    if clips and rng.random() < cfg.actors.clip_share:
        path = clips[int(rng.integers(0, len(clips)))]
        return scenario_clip(str(path), cfg.fps), "mocap"
    name = names[int(rng.integers(0, len(names)))]
    if name == "trip_fall":  # a walk that the caller turns into a fall (_trip_and_fall)
        return _procedural("walk", cfg, rng), "trip_fall"
    clip = _procedural(name, cfg, rng, **params.get(name, {}))
    return clip, _action_of(clip, name)


def _action_of(clip: Clip, name: str) -> str:
    action = getattr(clip, "action", "") or name
    if action in ACTIONS:
        return action
    return {"walk_circle_cw": "walk_circle", "walk_circle_ccw": "walk_circle", "turn_in_place": "turn"}.get(
        name, "mocap"
    )


def _trajectory(
    cfg: ScenarioConfig,
    rng: np.random.Generator,
    clip: Clip,
    body: Body,
    look_around: bool,
    frames: np.ndarray | None = None,
) -> np.ndarray:
    frames = _clip_frames(cfg, clip, rng) if frames is None else frames
    qpos = retarget_frames(clip, body, frames)
    if look_around:
        times = frames / clip.fps
        qpos = add_head_motion(qpos, rng, times, limits=body.joint_limits)
    return qpos


def _recentre(qpos: np.ndarray) -> np.ndarray:
    """Move a trajectory so that its first root position is above the origin (keeps the height)."""
    q = qpos.copy()
    q[:, :2] -= q[0, :2]
    return q


def _camera(
    position: np.ndarray,
    target: np.ndarray,
    fovy: float,
    cfg: ScenarioConfig,
    yaw_off: float = 0.0,
    pitch_off: float = 0.0,
) -> CameraPose:
    fwd = np.asarray(target, float) - position
    yaw = np.arctan2(fwd[1], fwd[0]) + np.radians(yaw_off)
    horiz = np.hypot(fwd[0], fwd[1])
    pitch = np.arctan2(fwd[2], horiz) + np.radians(pitch_off)
    direction = np.array([np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), np.sin(pitch)])
    return CameraPose(
        np.asarray(position, float), look_at(position, position + direction), fovy, cfg.render.width, cfg.render.height
    )


def _pitch(cam: CameraPose) -> float:
    forward = -np.asarray(cam.xmat)[:, 2]
    return float(np.arcsin(np.clip(forward[2], -1.0, 1.0)))


def _photos(cfg: ScenarioConfig, plan: EpisodePlan, rng: np.random.Generator) -> None:
    """Choose the episode's photo and how it is used (environment.photo_modes), from the photo stream."""
    folder = cfg.environment.backgrounds_dir
    if not folder:
        return
    photos = load_photo_set(str(folder))
    if rng.random() >= cfg.environment.background_share:
        return
    modes = sorted(cfg.environment.photo_modes)
    weights = np.array([cfg.environment.photo_modes[m] for m in modes], float)
    mode = modes[int(rng.choice(len(modes), p=weights / weights.sum()))]
    pool = photos.backdrops if mode == "backdrop" else photos.backgrounds
    name = pool[int(rng.integers(0, len(pool)))]
    T, W, H = plan.num_frames, cfg.render.width, cfg.render.height
    if mode == "world":
        for kind in ("road", "sidewalk", "ground"):
            if photos.textures.get(kind):
                files = photos.textures[kind]
                plan.env.photo_textures[kind] = read_photo(photos, files[int(rng.integers(0, len(files)))])
        if photos.textures.get("facade"):
            files = photos.textures["facade"]
            plan.env.photo_textures["facades"] = [read_photo(photos, files[int(i)])
                                                  for i in rng.permutation(len(files))[:4]]
        if photos.skies:
            sky = photos.skies[int(rng.integers(0, len(photos.skies)))]
            plan.env.sky_image = read_photo(photos, sky)
            plan.background_names = [sky] * T
            return
        mode = "sky"  # a plain folder of photos: the photo fills the sky
    photo = read_photo(photos, name)
    plan.background_mode = mode
    plan.background_names = [name] * T
    if mode == "backdrop":
        plan.env.backdrop = True
        panorama = name.startswith("panorama/")
        focal = PANORAMA_FOCAL * photo.shape[1] / 512.0 if panorama else None
        views, cache = [], {}
        x_jitter = float(rng.uniform(0, 1))
        for cam in plan.cameras:
            key = (round(cam.fovy, 6), round(_pitch(cam), 6))
            if key not in cache:
                place = place_photo(photo.shape[:2], photos.horizon(name), W, H, horizon_row(H, cam.fovy, _pitch(cam)),
                                    np.random.default_rng(int(x_jitter * 2**31)), cam.K[1, 1], focal)
                cache[key] = warp_photo(photo, place, W, H)
            views.append(cache[key])
        plan.backgrounds = views
    else:
        place = place_photo(photo.shape[:2], photos.horizon(name), W, H, H * 0.5, rng)
        plan.backgrounds = [warp_photo(photo, place, W, H)] * T


def _count(cfg: ScenarioConfig, rng: np.random.Generator) -> int:
    return int(rng.integers(cfg.actors.count[0], cfg.actors.count[1] + 1))


def _u(rng: np.random.Generator, r: tuple[float, float]) -> float:
    return float(rng.uniform(r[0], r[1]))


# --- circle -----------------------------------------------------------------------------------


def plan_circle(cfg: ScenarioConfig, rng: np.random.Generator, scene_id: int) -> EpisodePlan:
    a = cfg.actors
    T = cfg.frames_per_episode
    n = max(1, _count(cfg, rng))
    r0 = _u(rng, a.circle_radius_m)
    omega = _u(rng, a.speed_mps) / r0  # one angular speed per episode: every actor laps in the same time
    lap = a.circle_sampling == "lap"
    if lap:  # the episode's frames spread evenly over one lap
        lap_s = 2 * np.pi / omega
        frames = np.unique(np.round(np.arange(T) * lap_s / T * cfg.fps).astype(np.int64))
        duration = frames[-1] / cfg.fps + 0.5
    else:
        frames = None
        duration = _duration(cfg)
    actors = []
    for k in range(n):
        radius = r0 + k * a.spacing_m
        clockwise = bool(rng.random() < 0.5)
        body, bseed, app, aseed = _body(cfg, rng)
        speed = float(np.clip(omega * radius, 0.5, 2.2))
        clip = MOTIONS["walk_circle_cw" if clockwise else "walk_circle_ccw"](
            seed=int(rng.integers(0, 2**31)),
            duration=max(duration, 1.0),
            fps=cfg.fps,
            radius=radius,
            speed=speed,
            start_angle_deg=float(rng.uniform(0, 360)),
        )
        qpos = _trajectory(cfg, rng, clip, body, bool(rng.random() < a.look_around_share), frames)
        actors.append(ActorPlan(f"p{k}/", k, body, app, qpos, ["walk_circle"] * len(qpos), bseed, aseed))
    r_max = r0 + (n - 1) * a.spacing_m
    env = sample_environment(
        rng,
        cfg.environment.layout,
        props=cfg.environment.props,
        street_length=cfg.environment.street_length_m,
        keep_clear=[(0.0, 0.0, r_max + 1.0)],
        shadows=cfg.environment.shadows,
    )
    lo = max(cfg.camera.distance_m[0], r_max + 1.5)
    dist = float(rng.uniform(lo, max(lo, cfg.camera.distance_m[1])))
    azim = rng.uniform(0, 2 * np.pi)
    height = _u(rng, cfg.camera.height_m)
    pos = np.array([dist * np.cos(azim), dist * np.sin(azim), height])
    target = np.array([0.0, 0.0, 0.9])
    cam = _camera(
        pos,
        target,
        _u(rng, cfg.camera.fovy_deg),
        cfg,
        _u(rng, cfg.camera.yaw_offset_deg) * 0.3,
        _u(rng, cfg.camera.pitch_deg),
    )
    n_frames = len(actors[0].qpos)
    plan = EpisodePlan(scene_id, env, actors, [cam] * n_frames, [])
    if frames is not None:
        plan.frame_indices = [int(f) for f in frames]
    return plan


# --- rom --------------------------------------------------------------------------------------


def plan_rom(cfg: ScenarioConfig, rng: np.random.Generator, scene_id: int) -> EpisodePlan:
    n = max(1, _count(cfg, rng))
    clips = _clip_files(cfg)
    actors = []
    positions = []
    for k in range(n):
        body, bseed, app, aseed = _body(cfg, rng)
        clip, action = _motion_clip(cfg, rng, cfg.actors.motions, clips)
        if action == "trip_fall":
            qpos, labels = _trip_and_fall(cfg, rng, clip, body)
            qpos = _recentre(qpos)
        else:
            qpos = _recentre(_trajectory(cfg, rng, clip, body, bool(rng.random() < cfg.actors.look_around_share)))
            labels = [action] * cfg.frames_per_episode
        offset = np.array([k * cfg.actors.spacing_m * 1.5, float(rng.uniform(-0.5, 0.5)), 0.0])
        qpos = place(qpos, float(rng.uniform(0, 360)), offset)
        positions.append(offset)
        actors.append(ActorPlan(f"p{k}/", k, body, app, qpos, labels, bseed, aseed))
    centre = np.mean(positions, axis=0)
    env = sample_environment(
        rng,
        cfg.environment.layout,
        props=cfg.environment.props,
        street_length=cfg.environment.street_length_m,
        keep_clear=[(centre[0], centre[1], 3.0)],
        shadows=cfg.environment.shadows,
    )
    cams = []
    fovy = _u(rng, cfg.camera.fovy_deg)
    for t in range(cfg.frames_per_episode):
        # Cameras all around the actors, a new viewpoint per frame: heights and distances vary.
        k = int(rng.integers(0, n))
        hip = actors[k].qpos[t, :3]
        azim = rng.uniform(0, 2 * np.pi)
        dist = _u(rng, cfg.camera.distance_m)
        height = _u(rng, cfg.camera.height_m)
        pos = np.array([hip[0] + dist * np.cos(azim), hip[1] + dist * np.sin(azim), height])
        target = np.array([hip[0], hip[1], hip[2] * 0.9])
        cams.append(
            _camera(pos, target, fovy, cfg, _u(rng, cfg.camera.yaw_offset_deg) * 0.5, _u(rng, cfg.camera.pitch_deg))
        )
    return EpisodePlan(scene_id, env, actors, cams, [])


# --- c01 --------------------------------------------------------------------------------------

C01_PLACEMENT = {
    # action -> (where, heading): sidewalk walkers go along the street, crossers across it
    "walk": ("sidewalk", "along"),
    "run": ("sidewalk", "along"),
    "cross": ("road", "across"),
    "look_around": ("sidewalk", "any"),
    "stand": ("sidewalk", "any"),
    "hitchhike": ("kerb", "road"),
    "wave": ("sidewalk", "road"),
    "turn_in_place": ("sidewalk", "any"),
}


def plan_c01(cfg: ScenarioConfig, rng: np.random.Generator, scene_id: int) -> EpisodePlan:
    env: EnvironmentParams = sample_environment(rng, "street", props={}, shadows=cfg.environment.shadows)
    T = cfg.frames_per_episode
    duration = (T - 1) * cfg.frame_stride / cfg.fps
    speed = _u(rng, cfg.camera.speed_mps)
    # the camera car drives between the cars parked along both kerbs (world.PARKED_CAR_OFFSET from the kerb)
    lane_offset = max(0.6, env.road_width / 2 - PARKED_CAR_OFFSET - 2.1)
    lane_y = -lane_offset if rng.random() < 0.5 else lane_offset
    direction = 1.0 if lane_y < 0 else -1.0  # drive on the right
    x0 = -direction * (speed * duration) / 2
    height = _u(rng, cfg.camera.height_m)
    fovy = _u(rng, cfg.camera.fovy_deg)
    yaw_off = _u(rng, cfg.camera.yaw_offset_deg)
    pitch_off = _u(rng, cfg.camera.pitch_deg)
    cams = []
    for t in range(T):
        x = x0 + direction * speed * t * cfg.frame_stride / cfg.fps
        pos = np.array([x, lane_y, height])
        cams.append(_camera(pos, pos + np.array([direction * 10.0, 0.0, -0.3]), fovy, cfg, yaw_off, pitch_off))
    # Pedestrians ahead of the car, spread over the distance range.
    n = max(1, _count(cfg, rng))
    clips = _clip_files(cfg)
    half = env.road_width / 2
    actors, clear = [], []
    for k in range(n):
        body, bseed, app, aseed = _body(cfg, rng)
        trip = bool(cfg.actors.motions) and cfg.actors.motions[int(rng.integers(0, len(cfg.actors.motions)))] == (
            "trip_fall"
        )
        if trip:
            clip, action = _procedural("walk", cfg, rng), "walk"
        else:
            clip, action = _motion_clip(
                cfg, rng, [m for m in cfg.actors.motions if m != "trip_fall"] or ["walk"], clips
            )
        name = action if action in C01_PLACEMENT else "walk"
        where, heading = C01_PLACEMENT.get(clip.name, C01_PLACEMENT.get(name, ("sidewalk", "any")))
        if trip:
            where, heading = "sidewalk", "along"
        ahead = _u(rng, cfg.camera.distance_m)
        x = x0 + direction * (ahead + speed * duration * float(rng.uniform(0, 1)))
        side = 1.0 if rng.random() < 0.5 else -1.0
        if where == "road":
            y = side * float(rng.uniform(0.5, half + env.sidewalk_width * 0.5))
            yaw = -side * 90.0 + float(rng.normal(0, 10))
            action = "cross"
        elif where == "kerb":
            y = side * (half + 0.4)
            yaw = -side * 90.0 + float(rng.normal(0, 20))
        else:
            y = side * (half + float(rng.uniform(0.5, env.sidewalk_width - 0.4)))
            yaw = {
                "along": float(rng.choice([0.0, 180.0]) + rng.normal(0, 5)),
                "road": -side * 90.0 + float(rng.normal(0, 25)),
            }.get(heading, float(rng.uniform(0, 360)))
        if trip:
            qpos, labels = _trip_and_fall(cfg, rng, clip, body)
        else:
            qpos = _trajectory(cfg, rng, clip, body, bool(rng.random() < cfg.actors.look_around_share))
            labels = [action] * T
        qpos = place(_recentre(qpos), yaw, np.array([x, y, 0.0]))
        qpos[:, 2] += np.array([env.ground_height(float(px), float(py)) for px, py in qpos[:, :2]])
        clear.append((x, y, 1.0))
        actors.append(ActorPlan(f"p{k}/", k, body, app, qpos, labels, bseed, aseed))
    # Props along the street, clear of pedestrians and of the car's lane.
    props = dict(cfg.environment.props) or {"car": 6, "pole": 5, "bin": 2, "tree": 3, "hydrant": 1}
    lane = [(c.position[0], c.position[1], 2.5) for c in cams[::2]]
    length = max(cfg.environment.street_length_m, 2 * (abs(x0) + cfg.camera.distance_m[1] + speed * duration))
    env.props = sample_props(rng, env, props, length, clear + lane)
    return EpisodePlan(scene_id, env, actors, cams, [], camera_continuous=True)


def _trip_and_fall(
    cfg: ScenarioConfig, rng: np.random.Generator, clip: Clip, body: Body
) -> tuple[np.ndarray, list[str]]:
    """Walk (kinematic, retargeted), trip at a random frame, then fall under MuJoCo dynamics."""
    from simgen.scene.physics import simulate_fall

    T = cfg.frames_per_episode
    frames = _clip_frames(cfg, clip, rng)
    k = int(rng.integers(max(2, T // 4), max(3, T // 2) + 1)) if T >= 4 else max(2, T - 1)
    k = min(k, T)
    walk = retarget_frames(clip, body, frames[:k])
    dt = cfg.frame_stride / cfg.fps
    fall = simulate_fall(body, walk[-2:], dt, dt, T - k, rng) if T > k else np.zeros((0, walk.shape[1]))
    return np.concatenate([walk, fall]), ["walk"] * k + ["trip_fall"] * (T - k)


PLANNERS: dict[str, Callable[[ScenarioConfig, np.random.Generator, int], EpisodePlan]] = {
    "rom": plan_rom,
    "circle": plan_circle,
    "c01": plan_c01,
}
