# SIM-ROM: range-of-motion sweeps and gestures on varied bodies, cameras all around the actor at varied heights
# and distances (a new viewpoint every frame).
name: rom
kind: rom
description: range-of-motion and gesture clips, cameras all around
shards: 4
episodes_per_shard: 3
frames_per_episode: 16
frame_stride: 3
fps: 30
render:                           # photo scale (persons ~150-500 px tall; docs/rendering.md)
  width: 960
  height: 720
camera:
  mount: orbit
  height_m: [0.3, 3.5]
  distance_m: [2.0, 10.0]
  fovy_deg: [35.0, 65.0]
  pitch_deg: [-5.0, 5.0]
  yaw_offset_deg: [-20.0, 20.0]
actors:
  count: [1, 1]
  motions: [rom, rom, look_around, wave, hitchhike, turn_in_place]
  clips: []          # add BVH / ASF+AMC files or folders here to mix real mocap in
  clip_share: 0.5
  look_around_share: 0.3
environment:
  layout: plaza
  props: {bench: 1, bollard: 2, sign: 1}
  backgrounds_dir: assets/photos   # the shipped photo set (scenes/assets/photos); any folder of images works
  background_share: 1.0
  photo_modes: {backdrop: 0.6, world: 0.4}
  buildings: 10
sensor:                            # camera effects (simgen/render/effects.py); a zero range turns one off
  noise_std: [0.0, 4.0]
  shot_noise: [0.0, 0.6]
  blur_share: 0.3
  blur_sigma_px: [0.3, 1.2]
  exposure_time_s: [0.002, 0.02]
  exposure: [0.85, 1.15]
  white_balance: [-0.06, 0.06]
  vignetting: [0.0, 0.35]
  gamma: [0.9, 1.1]
  tone: [0.0, 0.3]
  chromatic_aberration_px: [0.0, 0.8]
  downscale_share: 0.3
  downscale: [0.5, 0.9]
  recompress_share: 0.3
  recompress_quality: [40, 90]
lighting:                          # per-episode sun and sky (simgen/scene/lighting.py)
  sun_elevation_deg: [25, 75]
  overcast_share: 0.3
  shadow_softness: [0.0, 1.0]
humanoid:
  body_model: anny        # skinned Anny/MakeHuman bodies; lofted = the cheap baseline
