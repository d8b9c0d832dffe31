# Curriculum step 3: adds joint visibility; starts from step 2's weights.
inherit: stage2_3d.yaml
name: stage3_visibility
out: runs/stage3_visibility
init_checkpoint: ../runs/stage2_3d/last.pt
stages:
  - {name: vis_real, tasks: [joints_2d, joints_3d, visibility], datasets: [coco, h36m]}
  - {name: vis_sim, tasks: [joints_2d, joints_3d, visibility], datasets: [sim_rom, sim_circle]}
