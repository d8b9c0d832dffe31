#!/usr/bin/env bash
# A probe beyond the 2 h budget, run after experiments/sim_to_sim_v2.sh: does the street set's weakness on gestures
# come from never seeing them at street distances? Six more low-lr epochs from the v2 model, once with ROM
# gestures/falls/clips at 10-28 m from car height (rom_far) added to the data, once without (the control), and once
# with the same motions on the street layout at the street set's camera heights and distances (rom_street).
# Findings: docs/v2/results.md, "How far the validation scenario is from the training one".
#   bash experiments/probe_rom_far.sh          (about 40 min on 2 CPU cores)
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=experiments/common.sh
source experiments/common.sh
set_rom_far
COMMON=(--config configs/sim_to_sim_v2_cpu.yaml --set init_checkpoint=runs/sim_to_sim_v2_cpu/last.pt
  --set stages.0.unfrozen_epochs=6 --set stages.0.backbone_lr=0.0005 --set stages.0.unfrozen_lr=0.0005)
train runs/probe_rom_far "${COMMON[@]}" --set out=runs/probe_rom_far \
  --set "data.train.9={kind: pedrec, name: sim_rom_far, path: ../$OUT/rom_far, weight: 6.0}"
evaluate runs/probe_rom_far c01_val
train runs/probe_control "${COMMON[@]}" --set out=runs/probe_control
evaluate runs/probe_control c01_val
set_rom_street
train runs/probe_rom_street "${COMMON[@]}" --set out=runs/probe_rom_street \
  --set "data.train.9={kind: pedrec, name: sim_rom_street, path: ../$OUT/rom_street, weight: 6.0}"
evaluate runs/probe_rom_street c01_val
