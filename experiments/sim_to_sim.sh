#!/usr/bin/env bash
# The sim-to-sim experiment, from nothing: render SIM-ROM and SIM-Circle training sets and a SIM-C01-style
# validation set (disjoint seeds, body and appearance seed ranges and motion clips), train the CPU configuration,
# evaluate on the validation set and on the real persons, and write docs/results.md + docs/results.json.
# Every step resumes: run it again after an interruption.
#   bash experiments/sim_to_sim.sh            (about 1 hour on 2 CPU cores)
# Scale with ROM_SHARDS / CIRCLE_SHARDS / C01_SHARDS / EPOCHS.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-.venv/bin}
export MUJOCO_GL=${MUJOCO_GL:-egl}
OUT=out/exp
RUN=runs/sim_to_sim_cpu
SHARED=${SHARED:-../shared/data}
ROM_SHARDS=${ROM_SHARDS:-24}
CIRCLE_SHARDS=${CIRCLE_SHARDS:-24}
C01_SHARDS=${C01_SHARDS:-10}
EPOCHS=${EPOCHS:-20}
mkdir -p "$OUT" docs
start=$(date +%s)

# Training data: built-in procedural motions (+ the SNU-rig CMU clips for ROM when ../shared is there),
# bodies and appearances from seeds 0..100000.
ROM_CLIPS="[]"
[ -d "$SHARED/cmu_mocap/snu_30fps_19joint" ] && ROM_CLIPS="[$SHARED/cmu_mocap/snu_30fps_19joint]"
"$BIN/simgen" render --scenario rom --seed 100 --out "$OUT/rom" --set shards="$ROM_SHARDS" \
  --set actors.clips="$ROM_CLIPS" --quiet
"$BIN/simgen" render --scenario circle --seed 101 --out "$OUT/circle" --set shards="$CIRCLE_SHARDS" --quiet
# Validation: a street scene, other seeds, bodies/appearances from 200000..300000, other clips
# (the MotionBuilder- and DAZ-rig CMU clips when available).
C01_CLIPS="[]"
[ -d "$SHARED/cmu_mocap/mb_friendly" ] && C01_CLIPS="[$SHARED/cmu_mocap/mb_friendly, $SHARED/cmu_mocap/daz_friendly]"
"$BIN/simgen" render --scenario c01 --seed 200 --out "$OUT/c01_val" --set shards="$C01_SHARDS" \
  --set actors.clips="$C01_CLIPS" --set actors.clip_share=0.3 --quiet
render_end=$(date +%s)
for d in rom circle c01_val; do "$BIN/simgen" validate "$OUT/$d"; done
"$BIN/simgen" stats "$OUT/rom" "$OUT/circle" "$OUT/c01_val" --out "$OUT/stats" >/dev/null

RESUME=""
[ -f "$RUN/last.pt" ] && RESUME="--resume"
"$BIN/pedrec" train --config configs/sim_to_sim_cpu.yaml --set "stages.0.unfrozen_epochs=$EPOCHS" $RESUME
train_end=$(date +%s)
"$BIN/pedrec" eval --checkpoint "$RUN/last.pt" --data "$OUT/c01_val" --out "$RUN/eval_c01" --flip-test \
  --bf16 $([ -d "$SHARED/real_persons" ] && echo --sim2real "$SHARED")
"$BIN/python" experiments/write_results.py --run "$RUN" --data "$OUT" --render-seconds $((render_end - start)) \
  --train-seconds $((train_end - render_end)) --out docs
