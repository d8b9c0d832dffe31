# Curriculum step 2: adds 3D pose; starts from step 1's weights.
inherit: stage1_2d.yaml
name: stage2_3d
out: runs/stage2_3d
init_checkpoint: ../runs/stage1_2d/last.pt
stages:
  - {name: 3d_real, tasks: [joints_2d, joints_3d], datasets: [coco, h36m]}
  - {name: 3d_sim, tasks: [joints_2d, joints_3d], datasets: [sim_rom, sim_circle]}
