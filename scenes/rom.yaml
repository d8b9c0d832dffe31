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
render:
  width: 480
  height: 360
camera:
  mount: orbit
  height_m: [0.3, 3.5]
  distance_m: [2.0, 14.0]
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
  props: {}
humanoid:
  body_model: anny        # skinned Anny/MakeHuman bodies; lofted = the cheap baseline
