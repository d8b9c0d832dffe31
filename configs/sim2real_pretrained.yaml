# The recommended sim-to-real recipe for users with a network and a GPU: ImageNet-initialised ResNet-50 at the
# paper's 256x192, trained on simgen renders in their realistic defaults (Anny bodies with clothes, photo backdrops
# and textures, randomised light, camera effects) mixed with real 2D data, with photometric augmentation and random
# erasing. Orientation is learnt relative to the viewing ray (allocentric), which is what a crop shows.
#
# COCO (with MEBOW body orientation) is mixed in where it is on disk and left out with a message where it is not
# (`optional: true`); the sim sets are required. Render them first:
#   simgen render --scenario circle --seed 401 --set shards=256 --out data/sim/circle
#   simgen render --scenario rom --seed 402 --set shards=256 --out data/sim/rom
#   simgen render --scenario c01 --seed 200 --set shards=16 --out data/sim/c01_val
#   pedrec train --config configs/sim2real_pretrained.yaml
# `model.pretrained: imagenet` uses torchvision's weights API: it downloads once where there is a network and
# loads torch's hub cache file when it is there (docs/training.md). Not measured here: this project's machine has
# no network and no GPU, so the ladder in docs/results.md trains from random initialisation on a CPU.
inherit: base.yaml
name: sim2real_pretrained
out: runs/sim2real_pretrained
model:
  backbone: resnet50
  pretrained: imagenet
  orientation_frame: allocentric
data:
  train:
    - {kind: pedrec, name: sim_circle, path: ../data/sim/circle, weight: 0.45}
    - {kind: pedrec, name: sim_rom, path: ../data/sim/rom, weight: 0.3}
    - {kind: coco, name: coco, path: ../data/coco/annotations/person_keypoints_train2017.json,
       images: ../data/coco/train2017, mebow: ../data/mebow/train_hoe.json, weight: 0.25, optional: true}
  val:
    - {kind: pedrec, name: sim_c01_val, path: ../data/sim/c01_val, max_samples: 5000}
  epoch_size: 100000
augment:
  photometric: {prob: 0.8}
stage_defaults: {}
stages:
  - {name: all_tasks, tasks: [joints_2d, joints_3d, visibility, orientation], cycles: 2, frozen_epochs: 2,
     unfrozen_epochs: 8, lr: 0.004, backbone_lr: 0.0004, unfrozen_lr: 0.001}
