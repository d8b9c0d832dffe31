#!/usr/bin/env bash
# The sim-to-sim experiment's first recipe, from nothing: render SIM-ROM and SIM-Circle training sets and a
# SIM-C01-style validation set (disjoint seeds, body and appearance seed ranges and motion clips), train the CPU
# configuration in four 1cycle cycles, evaluate on the validation set and on the real persons, and write
# docs/v1/results.md + results.json. Its lessons made the second recipe, experiments/sim_to_sim_v2.sh
# (docs/v2/results.md).
# Every step resumes: run it again after an interruption.
#   bash experiments/sim_to_sim.sh            (about 2 h 30 min on 2 CPU cores)
# On a rerun, finished steps are skipped: render_seconds then counts only what was rendered in this run.
# Scale with EPOCHS (cycle 1) / EPOCHS2 / EPOCHS3 / EPOCHS4 and the *_SHARDS of experiments/common.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
RUN=runs/sim_to_sim_cpu
EPOCHS=${EPOCHS:-20}
EPOCHS2=${EPOCHS2:-15}
EPOCHS3=${EPOCHS3:-34}
CIRCLE3_WEIGHT=${CIRCLE3_WEIGHT:-15.0}
ROM3_WEIGHT=${ROM3_WEIGHT:-3.0}
EPOCHS4=${EPOCHS4:-8}
# shellcheck source=experiments/common.sh
source experiments/common.sh
mkdir -p docs/v1

set_rom
set_circle
set_c01_val
"$BIN/simgen" stats "$OUT/rom" "$OUT/circle" "$OUT/c01_val" --out "$OUT/stats" >/dev/null

train "$RUN" --config configs/sim_to_sim_cpu.yaml --set "stages.0.unfrozen_epochs=$EPOCHS"

# Cycle 2 (the paper repeats its 1cycle schedule): twice the training data, from cycle 1's weights.
set_rom2
set_circle2
RUN2=${RUN}_c2
train "$RUN2" --config configs/sim_to_sim_cpu.yaml --set "out=$RUN2" --set "init_checkpoint=$RUN/last.pt" \
  --set "stages.0.unfrozen_epochs=$EPOCHS2" \
  --set "data.train.2={kind: pedrec, name: sim_rom2, path: ../$OUT/rom2, weight: 1.0}" \
  --set "data.train.3={kind: pedrec, name: sim_circle2, path: ../$OUT/circle2, weight: 2.0}"

# Cycle 3: more and more varied training data (plazas with parked cars, poles, trees, bins and hydrants that
# occlude people), and orientation learned relative to the viewing ray (model.orientation_frame: allocentric): a crop
# cannot show where in the image it was cut, so camera-frame phi is off by the ray angle (up to 30 deg at a
# wide-angle image's edge). At evaluation the prediction goes back to the camera frame through the predicted
# hip pixel and the image's K (pedrec.eval.inference), as at inference time.
set_circle3
set_rom3
RUN3=${RUN}_c3
# Source weights roughly follow the sets' sizes (thousands of person-frames); validation during training is
# monitoring only (the reported numbers come from pedrec eval on the whole set with last.pt).
ALLOCENTRIC_DATA=(
  --set model.orientation_frame=allocentric --set data.val.0.max_samples=256
  --set data.train.0.weight=1.2 --set data.train.1.weight=2.8
  --set "data.train.2={kind: pedrec, name: sim_rom2, path: ../$OUT/rom2, weight: 1.2}"
  --set "data.train.3={kind: pedrec, name: sim_circle2, path: ../$OUT/circle2, weight: 3.0}"
  --set "data.train.4={kind: pedrec, name: sim_rom3, path: ../$OUT/rom3, weight: $ROM3_WEIGHT}"
  --set "data.train.5={kind: pedrec, name: sim_circle3, path: ../$OUT/circle3, weight: $CIRCLE3_WEIGHT}"
)
train "$RUN3" --config configs/sim_to_sim_cpu.yaml --set "out=$RUN3" --set "init_checkpoint=$RUN2/last.pt" \
  --set "stages.0.unfrozen_epochs=$EPOCHS3" "${ALLOCENTRIC_DATA[@]}"
evaluate "$RUN3" c01_val

# Cycle 4, a short one with the rest of the 2 h budget: SIM-ROM falls (trip_fall seen from all around; the
# validation's falls are other seeds and bodies), since falls scored worst after cycle 3.
set_rom4_falls
RUN4=${RUN}_c4
train "$RUN4" --config configs/sim_to_sim_cpu.yaml --set "out=$RUN4" --set "init_checkpoint=$RUN3/last.pt" \
  --set "stages.0.unfrozen_epochs=$EPOCHS4" --set stages.0.backbone_lr=0.001 --set stages.0.unfrozen_lr=0.001 \
  "${ALLOCENTRIC_DATA[@]}" \
  --set "data.train.6={kind: pedrec, name: sim_rom4_falls, path: ../$OUT/rom4_falls, weight: 3.0}"
evaluate "$RUN4" c01_val
# The same validation scenes at the paper's 1080 rows (it rendered 1920x1080): people three times as tall in
# pixels. Same seed and settings otherwise, so the same scenes, people and poses.
set_c01_val_1080
evaluate "$RUN4" c01_val_1080
"$BIN/python" experiments/write_results.py --run "$RUN4" --also-trained "$RUN" --also-trained "$RUN2" \
  --also-trained "$RUN3" --data "$OUT" --render-seconds "$render_s" --out docs/v1
