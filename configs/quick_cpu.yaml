# A small model on a freshly rendered simgen dataset, on 2 CPU cores (5 epochs of 2048 samples). Measured training
# time per CPU kind (`pedrec train` prints its speed and ETA within its first minute):
#   AMD EPYC, AVX2 only (fp32 chosen, ~17 samples/s): 10 min 20 s from a clean clone on an otherwise idle machine
#     (2026-12-17, then with 1 thread + 1 loader worker; the ETA line at its start said 9 min 43 s); body phi MAE on
#     circle_val 54 deg at the end. The 2 threads below measured 1.3x faster over whole runs (docs/benchmarks.md)
#   Intel with AMX (bf16 chosen, ~40 samples/s): 8 epochs took 8 min 0 s (2026-12-12, cores shared), so these 5
#     take about 5 min there (not remeasured)
# Both renders below take ~55 s together on the EPYC (Anny bodies, photos and effects on).
#   simgen render --scenario circle --seed 0      (-> out/circle-seed0, training)
#   simgen render --scenario circle --seed 1      (-> out/circle-seed1, validation)
#   pedrec train --config configs/quick_cpu.yaml [--set data.train.0.path=DIR]
inherit: base.yaml
name: quick_cpu
out: runs/quick_cpu
device: cpu
precision: auto           # bf16 only where the CPU has it natively and it measured faster; else fp32
channels_last: auto       # kept only where it measured faster (docs/training.md, "Precision")
threads: 2                # both cores on the model, loading in this process (workers: 0): 1.3x 1 thread + 1 worker
data:
  train:
    - {kind: pedrec, name: circle, path: ../out/circle-seed0}
  val:
    - {kind: pedrec, name: circle_val, path: ../out/circle-seed1, max_samples: 512}
  epoch_size: 2048
  batch_size: 32
  val_batch_size: 64
  workers: 0               # with the crop cache a sample loads in ~1 ms against ~50 ms of model (docs/benchmarks.md)
  cache_crops: 50000       # pre-cropped person regions kept in memory (~90 kB each)
  prefetch_factor: 8
model:
  backbone: resnet18
  input_height: 128
  input_width: 96
  deconv_channels: 64
  orientation_loss: bins_ce   # trains from scratch; the paper's soft-argmax L1 stays at chance for minutes
augment: {rotation_prob: 0.0}
log_every: 20
stage_defaults: {}
stages:
  - {name: quick, tasks: [joints_2d, joints_3d, visibility, orientation], cycles: 1, frozen_epochs: 0,
     unfrozen_epochs: 5, backbone_lr: 0.002, unfrozen_lr: 0.002}
