#!/usr/bin/env bash
# The sim-to-real ladder: what each realism step buys on real photographs. Every rung trains the same model (ResNet-18,
# 128x96, allocentric orientation), on the same number of rendered person-frames, for the same number of samples
# (configs/sim2real_ladder_cpu.yaml); each rung adds one thing to the one below:
#   a  today's lofted bodies in the old scenes (no photos, fixed light, the old sensor noise/blur/exposure only)
#   b  Anny bodies with clothes, hair, shoes and bags
#   c  + photo backdrops and photo-textured ground, facades and skies, buildings and street furniture
#   d  + randomised sun and sky and the full camera effects (the scenes' defaults)
#   e  d's renders + the training recipe: photometric augmentation and random erasing
#   f  e + real 2D data: the 116 COCO train persons of ../shared/data/coco_train_mini
#   f_long  f's recipe at the longer budget LADDER_LONG_EPOCHS x LADDER_EPOCH_SIZE (default 14 x 4096 samples)
#   f_longer  f_long's weights trained LADDER_LONGER_EPOCHS more epochs (default 12; a warm restart of the schedule)
#   f_longest  f_longer's weights trained LADDER_LONGEST_EPOCHS more epochs (default 20)
#   f_leg4  f_longest's weights trained LADDER_LEG4_EPOCHS more epochs (default 30)
#   f_data2x  f_leg4's leg with twice the rendered person-frames: d's sets plus as many again from new render seeds
#             (other people, clips and views; the pair to f_leg4: same init, recipe and number of samples)
# Each rung is scored on the real persons (pedrec sim2real: body phi against the development labels, 2D OKS AP) and
# on a SIM-C01-style street set in the realistic look. Writes docs/random_init/results.md + results.json + the ladder plot.
# Every step resumes: run it again after an interruption.
#   bash experiments/sim2real_ladder.sh [RUNG ...]      (default: a b c d e f f_long f_longer f_longest f_leg4)
#   (f_data2x runs only when named)
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=experiments/common.sh
source experiments/common.sh
OUT=${LADDER_OUT:-out/ladder}
mkdir -p "$OUT"
LADDER_CIRCLE_SHARDS=${LADDER_CIRCLE_SHARDS:-64}
LADDER_ROM_SHARDS=${LADDER_ROM_SHARDS:-96}
LADDER_VAL_SHARDS=${LADDER_VAL_SHARDS:-10}
WORKERS=${WORKERS:-2}
# The training budget of every rung (configs/sim2real_ladder_cpu.yaml: 6 x 4096 samples); smaller for a dry run.
LADDER_EPOCHS=${LADDER_EPOCHS:-6}
LADDER_EPOCH_SIZE=${LADDER_EPOCH_SIZE:-4096}
LADDER_LONG_EPOCHS=${LADDER_LONG_EPOCHS:-14}
LADDER_LONGER_EPOCHS=${LADDER_LONGER_EPOCHS:-12}
LADDER_LONGEST_EPOCHS=${LADDER_LONGEST_EPOCHS:-20}
LADDER_LEG4_EPOCHS=${LADDER_LEG4_EPOCHS:-30}

# The old look: no photos, no buildings, the old props, fixed light, and of the camera effects only what the old
# sensor had (read noise, defocus, exposure; the shard's JPEG quality as before).
OLD_LOOK=(--set environment.backgrounds_dir=null --set lighting.enabled=false --set environment.buildings=0
  --set "sensor.shot_noise=[0, 0]" --set "sensor.exposure_time_s=[0, 0]" --set "sensor.white_balance=[0, 0]"
  --set "sensor.vignetting=[0, 0]" --set "sensor.gamma=[1, 1]" --set "sensor.tone=[0, 0]"
  --set "sensor.chromatic_aberration_px=[0, 0]" --set sensor.downscale_share=0 --set sensor.recompress_share=0)
# Photos and scenery but the old light and sensor (rung c).
OLD_LIGHT=(--set lighting.enabled=false
  --set "sensor.shot_noise=[0, 0]" --set "sensor.exposure_time_s=[0, 0]" --set "sensor.white_balance=[0, 0]"
  --set "sensor.vignetting=[0, 0]" --set "sensor.gamma=[1, 1]" --set "sensor.tone=[0, 0]"
  --set "sensor.chromatic_aberration_px=[0, 0]" --set sensor.downscale_share=0 --set sensor.recompress_share=0)
OLD_PROPS_CIRCLE="{tree: 3, pole: 3, bin: 2}"

LOOK=()
set_look() {  # LOOK=(the render settings of a rung's look)
  case $1 in
    a) LOOK=(--set humanoid.body_model=lofted "${OLD_LOOK[@]}") ;;
    b) LOOK=(--set humanoid.body_model=anny "${OLD_LOOK[@]}") ;;
    c) LOOK=(--set humanoid.body_model=anny "${OLD_LIGHT[@]}") ;;
    d|d2) LOOK=(--set humanoid.body_model=anny) ;;
  esac
}

ladder_render() {  # ladder_render LOOK SCENARIO SEED SHARDS [ARGS...]
  local look=$1 scenario=$2 seed=$3 shards=$4 name t0
  shift 4
  name="${look}_${scenario}"
  [ -f "$OUT/$name/manifest.json" ] && return 0
  set_look "$look"
  t0=$(date +%s)
  "$BIN/simgen" render --scenario "$scenario" --out "$OUT/$name" --seed "$seed" --set shards="$shards" \
    --workers "$WORKERS" --quiet "${LOOK[@]}" "$@"
  render_s=$((render_s + $(date +%s) - t0))
  "$BIN/simgen" validate "$OUT/$name"
}

render_look() {  # the two training sets of a look; the same seeds in every look, so the same people, poses and views
  local look=$1 circle_props=() rom_props=()
  if [ "$look" = a ] || [ "$look" = b ]; then
    circle_props=(--set "environment.props=$OLD_PROPS_CIRCLE")
    rom_props=(--set "environment.props={}")
  fi
  ladder_render "$look" circle 401 "$LADDER_CIRCLE_SHARDS" "${circle_props[@]}"
  ladder_render "$look" rom 402 "$LADDER_ROM_SHARDS" --set actors.clips="$ROM_CLIPS" "${rom_props[@]}"
}

render_more() {  # d2: d's look and shard counts from new seeds (other people, clips and views), for f_data2x
  ladder_render d2 circle 411 "$LADDER_CIRCLE_SHARDS"
  ladder_render d2 rom 412 "$LADDER_ROM_SHARDS" --set actors.clips="$ROM_CLIPS"
}

render_val() {  # the street set, in the realistic look, other seeds, bodies, appearances and clips than training
  [ -f "$OUT/c01_val/manifest.json" ] && return 0
  "$BIN/simgen" render --scenario c01 --out "$OUT/c01_val" --seed 200 --set shards="$LADDER_VAL_SHARDS" \
    --set actors.clips="$C01_CLIPS" --set actors.clip_share=0.3 --workers "$WORKERS" --quiet
  "$BIN/simgen" validate "$OUT/c01_val"
}

train_sets() {  # the data.train list of a rung, as YAML flow
  local look=$1 extra=$2
  echo "[{kind: pedrec, name: sim_circle, path: ../$OUT/${look}_circle, weight: 0.6}," \
       " {kind: pedrec, name: sim_rom, path: ../$OUT/${look}_rom, weight: 0.4}$extra]"
}

COCO_MINI="$SHARED/coco_train_mini/person_keypoints_train_mini.json"
# The 116 real COCO persons of rungs f and up, as a data.train entry.
COCO_SET="{kind: coco, name: coco_train_mini, path: ../$COCO_MINI, images: ../$SHARED/coco_train_mini/images, weight: 0.15}"
RECIPE=()
set_recipe() {  # RECIPE=(the training settings of a rung)
  case $1 in
    a|b|c|d) RECIPE=(--set "data.train=$(train_sets "$1" "")") ;;
    e) RECIPE=(--set "data.train=$(train_sets d "")" --set augment.photometric.prob=0.8) ;;
    f_data2x) RECIPE=(--set "data.train=[{kind: pedrec, name: sim_circle, path: ../$OUT/d_circle, weight: 0.3},
         {kind: pedrec, name: sim_circle2, path: ../$OUT/d2_circle, weight: 0.3},
         {kind: pedrec, name: sim_rom, path: ../$OUT/d_rom, weight: 0.2},
         {kind: pedrec, name: sim_rom2, path: ../$OUT/d2_rom, weight: 0.2},
         $COCO_SET]"
         --set augment.photometric.prob=0.8) ;;
    f|f_long|f_longer|f_longest|f_leg4) RECIPE=(--set "data.train=$(train_sets d ", $COCO_SET")"
         --set augment.photometric.prob=0.8) ;;
  esac
}

score() {  # score RUN: the real persons and the street set
  local run=$1
  [ -f "$run/sim2real/sim2real.json" ] || "$BIN/pedrec" sim2real --checkpoint "$run/last.pt" --data "$SHARED" \
    --out "$run/sim2real" --flip-test
  [ -f "$run/eval_c01/metrics.json" ] || "$BIN/pedrec" eval --checkpoint "$run/last.pt" --data "$OUT/c01_val" \
    --out "$run/eval_c01" --flip-test --no-progress
}

RUNS=${RUNS:-runs/ladder}
RUNGS=("$@")
[ ${#RUNGS[@]} -eq 0 ] && RUNGS=(a b c d e f f_long f_longer f_longest f_leg4)
render_val
for rung in "${RUNGS[@]}"; do
  look=$rung
  epochs=$LADDER_EPOCHS
  rung_args=()
  case $rung in e|f|f_long|f_longer|f_longest|f_leg4|f_data2x) look=d ;; esac
  [ "$rung" = f_long ] && epochs=$LADDER_LONG_EPOCHS
  [ "$rung" = f_longer ] && epochs=$LADDER_LONGER_EPOCHS && rung_args=(--set "init_checkpoint=../$RUNS/f_long/last.pt")
  [ "$rung" = f_longest ] && epochs=$LADDER_LONGEST_EPOCHS && rung_args=(--set "init_checkpoint=../$RUNS/f_longer/last.pt")
  case $rung in  # f_data2x is f_leg4's leg on more data
    f_leg4|f_data2x) epochs=$LADDER_LEG4_EPOCHS && rung_args=(--set "init_checkpoint=../$RUNS/f_longest/last.pt") ;;
  esac
  render_look "$look"
  [ "$rung" = f_data2x ] && render_more
  run=$RUNS/$rung
  set_recipe "$rung"
  train "$run" --config configs/sim2real_ladder_cpu.yaml --set "out=$run" "${RECIPE[@]}" \
    --set "stages.0.unfrozen_epochs=$epochs" --set "data.epoch_size=$LADDER_EPOCH_SIZE" \
    --set "data.val=[{kind: pedrec, name: sim_c01_val, path: ../$OUT/c01_val, max_samples: 256}]" "${rung_args[@]}"
  score "$run"
done
"$BIN/python" experiments/write_ladder.py --runs "$RUNS" --data "$OUT" --out "${DOCS:-docs/random_init}" \
  --script experiments/sim2real_ladder.sh --render-seconds "$render_s"
# The best rung's predictions on all 104 real persons (the command is on docs/random_init/results.md).
best=$("$BIN/python" -c "import json, sys; print(json.load(open(sys.argv[1]))['best_rung'])" "${DOCS:-docs/random_init}/results.json")
rm -rf "$OUT/real_persons_predict"
"$BIN/pedrec" predict "$SHARED/real_persons/images" --checkpoint "$RUNS/$best/last.pt" \
  --boxes "$SHARED/real_persons/persons.json" --flip-test --no-draw \
  --by-id "${DOCS:-docs/random_init}/sim2real/real_persons_predictions.json" --out "$OUT/real_persons_predict"
