# SIM-Circle: actors walk clockwise and counter-clockwise on circles at uniform speed, seen by car-height static
# cameras at 2-26 m. The point is orientation coverage: body phi is uniform over a dataset.
# `simgen render --scenario circle` renders this small default (a few hundred person-frames); scale it up with
# e.g. --set shards=200 --set episodes_per_shard=10.
name: circle
kind: circle
description: actors walking on circles (cw and ccw) at uniform speed; uniform body orientation
shards: 4
episodes_per_shard: 3
frames_per_episode: 16
frame_stride: 6
fps: 30
render:                           # photo scale (persons ~70-290 px tall, median ~130; docs/rendering.md)
  width: 960
  height: 720
  msaa_samples: 0
  shadow_size: 1024
  image_format: jpg
  jpeg_quality: [70, 95]
camera:
  mount: static
  height_m: [0.9, 1.6]
  distance_m: [2.5, 12.0]
  fovy_deg: [40.0, 65.0]
  pitch_deg: [-4.0, 4.0]
  yaw_offset_deg: [-40.0, 40.0]
actors:
  count: [2, 4]
  motions: [walk_circle_ccw, walk_circle_cw]
  circle_radius_m: [1.5, 6.0]
  speed_mps: [0.8, 1.7]
  look_around_share: 0.5
  spacing_m: 1.2
environment:
  layout: plaza
  props: {tree: 3, pole: 3, bin: 2, bench: 2, planter: 1, sign: 1}
  shadows: true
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
