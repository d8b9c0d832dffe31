# The sim-to-real ladder (experiments/sim2real_ladder.sh): one model, input size, data size and training budget for
# every rung; only the renders (rungs a-d) or the training recipe (e, f) change. The budget is a fixed number of
# samples, not minutes, so that a busy machine slows a rung down without shortening it:
#   6 epochs x 4096 samples = 24,576 samples: about 21 min on 2 idle cores of an AVX2-only AMD EPYC (fp32, ~20
#   samples/s); about 10 min on an Intel with AMX (bf16, ~45 samples/s). Short enough for the whole ladder in one
#   sitting; configs/sim2real_pretrained.yaml is the longer recipe for users.
# The rung's sets are given with --set data.train.N.path=... by the script.
inherit: quick_cpu.yaml
name: sim2real_ladder_cpu
out: runs/ladder/a
model: {orientation_frame: allocentric}   # what a crop shows; the real-photo labels are crop-relative
data:
  train:
    - {kind: pedrec, name: sim_circle, path: ../out/ladder/a_circle, weight: 0.6}
    - {kind: pedrec, name: sim_rom, path: ../out/ladder/a_rom, weight: 0.4}
  val:
    - {kind: pedrec, name: sim_c01_val, path: ../out/ladder/c01_val, max_samples: 256}   # monitoring only
  epoch_size: 4096
  batch_size: 32
augment: {enabled: true, scale: 0.25, rotation_deg: 30.0, rotation_prob: 0.0, flip_prob: 0.5}
stages:
  - {name: sim, tasks: [joints_2d, joints_3d, visibility, orientation], cycles: 1, frozen_epochs: 0,
     unfrozen_epochs: 6, backbone_lr: 0.002, unfrozen_lr: 0.002}
