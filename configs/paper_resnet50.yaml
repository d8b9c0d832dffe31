# The paper's whole schedule in one run (GPU): the four task steps on real data (COCO + H36M), then the
# same four on simulation data, each 5 cycles of 10 frozen + 5 unfrozen epochs, batch 48, AdamW 1e-2.
inherit: base.yaml
name: paper_resnet50
out: runs/paper_resnet50
stages:
  - {name: real_2d, tasks: [joints_2d], datasets: [coco, h36m]}
  - {name: real_3d, tasks: [joints_2d, joints_3d], datasets: [coco, h36m]}
  - {name: real_visibility, tasks: [joints_2d, joints_3d, visibility], datasets: [coco, h36m]}
  - {name: real_orientation, tasks: [joints_2d, joints_3d, visibility, orientation], datasets: [coco, h36m]}
  - {name: sim_2d, tasks: [joints_2d], datasets: [sim_rom, sim_circle]}
  - {name: sim_3d, tasks: [joints_2d, joints_3d], datasets: [sim_rom, sim_circle]}
  - {name: sim_visibility, tasks: [joints_2d, joints_3d, visibility], datasets: [sim_rom, sim_circle]}
  - {name: sim_orientation, tasks: [joints_2d, joints_3d, visibility, orientation], datasets: [sim_rom, sim_circle]}
