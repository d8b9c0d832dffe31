# The sim-to-sim experiment (experiments/sim_to_sim.sh): train on SIM-ROM + SIM-Circle renders, validate on a
# SIM-C01-style street set rendered with other seeds, bodies, appearances and clips. CPU, 2 cores.
# 20 epochs of 4096 samples; from the training speeds measured with quick_cpu.yaml's model: about 30 min on an Intel
# CPU with AMX (bf16, ~46 samples/s), about 70 min on an AMD EPYC with AVX2 only (fp32, ~20 samples/s).
inherit: quick_cpu.yaml
name: sim_to_sim_cpu
out: runs/sim_to_sim_cpu
data:
  train:
    - {kind: pedrec, name: sim_rom, path: ../out/exp/rom, weight: 1.0}
    - {kind: pedrec, name: sim_circle, path: ../out/exp/circle, weight: 2.0}
  val:
    - {kind: pedrec, name: sim_c01_val, path: ../out/exp/c01_val, max_samples: 1024}
  epoch_size: 4096
  batch_size: 32
augment: {enabled: true, scale: 0.25, rotation_deg: 30.0, rotation_prob: 0.0, flip_prob: 0.5}
stages:
  - {name: sim, tasks: [joints_2d, joints_3d, visibility, orientation], cycles: 1, frozen_epochs: 0,
     unfrozen_epochs: 20, backbone_lr: 0.002, unfrozen_lr: 0.002}
