# Curriculum step 1: 2D pose, on the real sets, then on the simulated ones.
inherit: base.yaml
name: stage1_2d
out: runs/stage1_2d
stages:
  - {name: 2d_real, tasks: [joints_2d], datasets: [coco, h36m]}
  - {name: 2d_sim, tasks: [joints_2d], datasets: [sim_rom, sim_circle]}
