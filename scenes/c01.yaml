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
render:
  width: 480
  height: 360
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
  props: {car: 8, pole: 6, bin: 3, tree: 4, hydrant: 2}
  street_length_m: 80
humanoid:
  body_model: anny        # skinned Anny/MakeHuman bodies; lofted = the cheap baseline
