# Shared settings of the paper's curriculum (PedRecNet, ResNet-50, 256x192). The stage files inherit this
# file and change only what differs. Relative paths are relative to this folder (so ../data is data/ in the
# repository root); see docs/training.md for the dataset layouts.
name: pedrec
seed: 0
out: runs/pedrec
device: auto
precision: auto           # GPU: AMP (fp16 autocast + grad scaling); CPU: bf16 only where native and faster, else fp32
channels_last: auto       # GPU: on; CPU: kept only where measured faster (docs/training.md, "Precision")
data:
  train:
    - {kind: coco, name: coco, path: ../data/coco/annotations/person_keypoints_train2017.json,
       images: ../data/coco/train2017, mebow: ../data/mebow/train_hoe.json}
    - {kind: h36m, name: h36m, path: ../data/h36m/h36m_train.npz, images: ../data/h36m/images,
       cameras: ../data/h36m/cameras.pkl, subsample: 10}
    - {kind: pedrec, name: sim_rom, path: ../data/sim/rom}
    - {kind: pedrec, name: sim_circle, path: ../data/sim/circle}
  val:
    - {kind: pedrec, name: sim_c01_val, path: ../data/sim/c01_val, max_samples: 5000}
  epoch_size: 0           # 0: the sizes of the sources used by a stage add up (the paper's concatenation)
  batch_size: 48
  val_batch_size: 96
  workers: 8
model:
  backbone: resnet50
  input_height: 256
  input_width: 192
  orientation_loss: bins_ce
  orientation_frame: camera # the paper's frame; "allocentric" trains relative to the viewing ray
augment: {enabled: true, scale: 0.25, rotation_deg: 30.0, rotation_prob: 0.5, flip_prob: 0.5}
optim: {weight_decay: 0.01, pct_start: 0.3, div_factor: 25.0, final_div_factor: 10000.0, freeze_bn: true}
# One cycle = 10 epochs with the backbone frozen (1cycle to lr) + 5 unfrozen (backbone_lr / unfrozen_lr),
# repeated 5 times (the paper's schedule).
stage_defaults: {cycles: 5, frozen_epochs: 10, unfrozen_epochs: 5, lr: 0.004, backbone_lr: 0.0002,
                 unfrozen_lr: 0.0004}
stages:
  - {name: all_tasks, tasks: [joints_2d, joints_3d, visibility, orientation]}
