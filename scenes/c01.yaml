# SIM-C01-style validation: a street with parked cars, poles and other occluders, pedestrians doing labelled
# actions (walk, run, cross the road, stand and look around, hitchhike, wave), a camera on a car driving along the
# street, people up to 26 m away. Keep it disjoint from training data: other body/appearance seed ranges, seeds and
# clips (see docs/rendering.md).
name: c01
kind: c01
description: street scene, occluders, moving car camera, pedestrian actions (validation style)
shards: 4
episodes_per_shard: 3
frames_per_episode: 16
frame_stride: 4
fps: 30
render:                           # photo scale (people 26 m away are still ~60 px tall; docs/rendering.md)
  width: 1280
  height: 960
camera:
  mount: car
  height_m: [1.1, 1.6]
  distance_m: [3.0, 26.0]
  fovy_deg: [45.0, 65.0]
  pitch_deg: [-4.0, 2.0]
  yaw_offset_deg: [-25.0, 25.0]
  speed_mps: [2.0, 8.0]
actors:
  count: [3, 6]
  motions: [walk, walk, run, look_around, hitchhike, wave, turn_in_place, trip_fall]
  body_seeds: [200000, 300000]         # disjoint from the training scenarios' default range
  appearance_seeds: [200000, 300000]
  look_around_share: 0.3
environment:
  layout: street
  props: {car: 8, pole: 6, bin: 3, tree: 4, hydrant: 2, bench: 2, bollard: 3, sign: 2, planter: 2}
  street_length_m: 80
  backgrounds_dir: assets/photos   # the shipped photo set (scenes/assets/photos); any folder of images works
  background_share: 1.0
  photo_modes: {backdrop: 0.6, world: 0.4}
  buildings: 12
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
