# The prior ladder (experiments/prior_ladder.sh, docs/results.md): PedRecNet on BlazePose GHUM full, fine-tuned from
# its real-photo pose weights (the mediapipe==0.10.14 wheel; `make setup` installs it), at BlazePose's native
# 256x256, on CPU. One epoch with the backbone frozen lets the new heads settle on the prior's features, then the
# whole network trains with a small backbone learning rate (BlazePose has no BatchNorm: at 2e-4 its encoder
# collapsed to constant outputs within 100 steps in a throw-away check, at 3e-5 it did not; docs/model.md).
# The rung's sets are given with --set data.train=... by the script; alone this config trains on the default renders
#   simgen render --scenario circle --seed 0 ; simgen render --scenario circle --seed 1
inherit: quick_cpu.yaml
name: sim2real_prior_cpu
out: runs/prior/photo
model:
  backbone: blazepose_full
  pretrained: blazepose
  input_height: 256
  input_width: 256
  deconv_channels: 64
  orientation_frame: allocentric   # what a crop shows; the real-photo labels are crop-relative
data:
  epoch_size: 2048
  batch_size: 32
augment: {enabled: true, scale: 0.25, rotation_deg: 30.0, rotation_prob: 0.0, flip_prob: 0.5, photometric: {prob: 0.8}}
stages:
  - {name: sim_and_coco, tasks: [joints_2d, joints_3d, visibility, orientation], cycles: 1, frozen_epochs: 1,
     unfrozen_epochs: 5, lr: 0.002, backbone_lr: 0.00003, unfrozen_lr: 0.001}
