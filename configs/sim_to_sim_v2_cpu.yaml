# The sim-to-sim experiment's second recipe (experiments/sim_to_sim_v2.sh): what the first run
# (experiments/sim_to_sim.sh, docs/v1/results.md) learned, from the first epoch and in one 1cycle schedule:
# ray-relative orientation labels, occluder-rich plazas, SIM-ROM falls and CMU clips. Same validation set,
# same model. 78 epochs of 4096 samples; measured time per CPU kind:
#   Intel with AMX (bf16 chosen): 116.4 min (docs/results.md, 2 shared cores)
#   AMD EPYC, AVX2 only (fp32 chosen): ~4.4 h at the 20 samples/s of idle cores; the ETA line of `pedrec train`
#     said 5 h 13 min (17.0 samples/s) with the cores shared (load 4). The 2 h budget holds only on the first.
inherit: sim_to_sim_cpu.yaml
name: sim_to_sim_v2_cpu
out: runs/sim_to_sim_v2_cpu
model: {orientation_frame: allocentric}   # a crop does not show its viewing ray (docs/training.md)
data:
  # weights follow the sets' sizes (thousands of person-frames), falls twice over
  train:
    - {kind: pedrec, name: sim_rom, path: ../out/exp/rom, weight: 1.2}
    - {kind: pedrec, name: sim_circle, path: ../out/exp/circle, weight: 2.8}
    - {kind: pedrec, name: sim_rom2, path: ../out/exp/rom2, weight: 1.2}
    - {kind: pedrec, name: sim_circle2, path: ../out/exp/circle2, weight: 3.0}
    - {kind: pedrec, name: sim_rom3, path: ../out/exp/rom3, weight: 3.0}
    - {kind: pedrec, name: sim_circle3, path: ../out/exp/circle3, weight: 15.0}
    - {kind: pedrec, name: sim_rom4_falls, path: ../out/exp/rom4_falls, weight: 3.0}
    - {kind: pedrec, name: sim_circle5, path: ../out/exp/circle5, weight: 7.8}
    - {kind: pedrec, name: sim_rom5, path: ../out/exp/rom5, weight: 3.0}
  val:
    - {kind: pedrec, name: sim_c01_val, path: ../out/exp/c01_val, max_samples: 256}   # monitoring only
stages:
  - {name: sim, tasks: [joints_2d, joints_3d, visibility, orientation], cycles: 1, frozen_epochs: 0,
     unfrozen_epochs: 78, backbone_lr: 0.002, unfrozen_lr: 0.002}
