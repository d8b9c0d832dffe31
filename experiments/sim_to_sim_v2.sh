#!/usr/bin/env bash
# The sim-to-sim experiment's second recipe: everything the first run (experiments/sim_to_sim.sh, four 1cycle
# cycles, docs/v1/results.md) learned, from the first epoch: ray-relative orientation labels, occluder-rich plazas,
# SIM-ROM falls and CMU clips, all training sets in one 1cycle schedule (configs/sim_to_sim_v2_cpu.yaml).
# Same validation sets, model and 2 h CPU budget. Writes docs/v2/results.md + results.json (the first recipe's
# results are in docs/v1/).
# Every step resumes: run it again after an interruption (a killed epoch is redone and not counted).
#   bash experiments/sim_to_sim_v2.sh          (about 2 h 30 min on 2 CPU cores)
# On a rerun, finished steps are skipped: render_seconds then counts only what was rendered in this run.
set -euo pipefail
cd "$(dirname "$0")/.."
RUN=runs/sim_to_sim_v2_cpu
# shellcheck source=experiments/common.sh
source experiments/common.sh

for s in rom circle rom2 circle2 circle3 rom3 rom4_falls circle5 rom5 c01_val c01_val_1080 circle_fresh; do "set_$s"; done

train "$RUN" --config configs/sim_to_sim_v2_cpu.yaml
evaluate "$RUN" c01_val
evaluate "$RUN" c01_val_1080
evaluate "$RUN" circle_fresh  # how far the validation scenario is from the training one
"$BIN/python" experiments/write_results.py --run "$RUN" --data "$OUT" --render-seconds "$render_s" --out docs/v2 \
  --notes experiments/results_notes_v2.md --script experiments/sim_to_sim_v2.sh
