# Curriculum step 4: adds body/head orientation (real: COCO with MEBOW labels); starts from step 3's weights.
inherit: stage3_visibility.yaml
name: stage4_orientation
out: runs/stage4_orientation
init_checkpoint: ../runs/stage3_visibility/last.pt
stages:
  - {name: orient_real, tasks: [joints_2d, joints_3d, visibility, orientation], datasets: [coco, h36m]}
  - {name: orient_sim, tasks: [joints_2d, joints_3d, visibility, orientation], datasets: [sim_rom, sim_circle]}
