#!/usr/bin/env bash
# The prior ladder: the sim-to-real ladder re-run from real-image priors (docs/results.md). Every rung trains PedRecNet
# (allocentric orientation) on rendered person-frames plus the 116 COCO persons of coco_train_mini, with photometric
# augmentation (the recipe of the random-init ladder's rung f), for the same number of samples
# (PRIOR_EPOCHS x PRIOR_EPOCH_SIZE), unless the rung is about the budget:
#   bp           BlazePose GHUM full, fine-tuned from its real-photo pose weights (mediapipe wheel), 256x256, on
#                today's renders (480x360, the old camera distances: people 36-83 px tall)
#   lite0        EfficientNet-Lite0 from its ImageNet weights (PyPI wheel), 256x192, on today's renders
#   photo        bp on photo-scale renders (the scenes' new defaults: 960x720, closer cameras)
#   photo_lofted     photo with the lofted bodies instead of Anny                    (realism steps re-measured
#   photo_nophotos   photo without photo backdrops, photo textures and buildings      on top of the best prior)
#   photo_nolight    photo without randomised light and camera effects
#   photo_frozen     photo with the backbone frozen throughout (heads trained only)
#   photo_partly     photo with the first three backbone stages frozen (frozen_stages: 3)
#   photo_192        photo at 256x192 input         photo_128   photo at 128x128 input
#   long         the best recipe, trained PRIOR_LONG_EPOCHS epochs (twice the others)
#   longest      the best recipe, trained PRIOR_LONGEST_EPOCHS epochs (its predictions are committed)
# Plus rows that train nothing: off-the-shelf BlazePose (builtin:blazepose), and every rung scored with and without
# the flip test. Each rung is scored on the real persons (pedrec sim2real) and on the street set (SIM-C01 style).
# Every step resumes: run it again after an interruption.
#   bash experiments/prior_ladder.sh [RUNG ...]     (default: all rungs above, in order; "render" renders only)
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=experiments/common.sh
source experiments/common.sh
OUT=${PRIOR_OUT:-out/prior}
RUNS=${RUNS:-runs/prior}
mkdir -p "$OUT"
CIRCLE_N=${PRIOR_CIRCLE_SHARDS:-32}
ROM_N=${PRIOR_ROM_SHARDS:-48}
VAL_N=${PRIOR_VAL_SHARDS:-10}
WORKERS=${WORKERS:-2}
PRIOR_EPOCHS=${PRIOR_EPOCHS:-4}
PRIOR_EPOCH_SIZE=${PRIOR_EPOCH_SIZE:-2048}
PRIOR_LONG_EPOCHS=${PRIOR_LONG_EPOCHS:-8}
PRIOR_LONGEST_EPOCHS=${PRIOR_LONGEST_EPOCHS:-20}

# Today's scale: the scenes' old resolution and camera distances.
OLD_SCALE_CIRCLE=(--set render.width=480 --set render.height=360 --set "camera.distance_m=[2.0, 26.0]")
OLD_SCALE_ROM=(--set render.width=480 --set render.height=360 --set "camera.distance_m=[2.0, 14.0]")
# No photos: no photo backdrops or textures, no buildings, the old props (the random-init ladder's rung b look).
NO_PHOTOS=(--set environment.backgrounds_dir=null --set environment.buildings=0)
NO_PHOTOS_CIRCLE_PROPS="{tree: 3, pole: 3, bin: 2}"
# No randomised light and camera effects: fixed light, and of the sensor only read noise, defocus and exposure.
NO_LIGHT=(--set lighting.enabled=false
  --set "sensor.shot_noise=[0, 0]" --set "sensor.exposure_time_s=[0, 0]" --set "sensor.white_balance=[0, 0]"
  --set "sensor.vignetting=[0, 0]" --set "sensor.gamma=[1, 1]" --set "sensor.tone=[0, 0]"
  --set "sensor.chromatic_aberration_px=[0, 0]" --set sensor.downscale_share=0 --set sensor.recompress_share=0)

prior_render() {  # prior_render NAME SCENARIO SEED SHARDS [ARGS...]
  local name=$1 scenario=$2 seed=$3 shards=$4 t0
  shift 4
  [ -f "$OUT/$name/manifest.json" ] && return 0
  t0=$(date +%s)
  "$BIN/simgen" render --scenario "$scenario" --out "$OUT/$name" --seed "$seed" --set shards="$shards" \
    --workers "$WORKERS" --quiet "$@"
  render_s=$((render_s + $(date +%s) - t0))
  "$BIN/simgen" validate "$OUT/$name"
}

render_set() {  # render_set LOOK: the circle and rom training sets of a look (the same seeds in every look)
  local look=$1 c=() r=()
  case $look in
    today) c=("${OLD_SCALE_CIRCLE[@]}"); r=("${OLD_SCALE_ROM[@]}") ;;
    photo) ;;
    lofted) c=(--set humanoid.body_model=lofted); r=("${c[@]}") ;;
    nophotos) c=("${NO_PHOTOS[@]}" --set "environment.props=$NO_PHOTOS_CIRCLE_PROPS")
              r=("${NO_PHOTOS[@]}" --set "environment.props={}") ;;
    nolight) c=("${NO_LIGHT[@]}"); r=("${NO_LIGHT[@]}") ;;
  esac
  prior_render "${look}_circle" circle 401 "$CIRCLE_N" "${c[@]}"
  prior_render "${look}_rom" rom 402 "$ROM_N" --set actors.clips="$ROM_CLIPS" "${r[@]}"
}

render_val() {  # the street set at the new c01 default (1280x960), other seeds, bodies, appearances and clips
  prior_render c01_val c01 200 "$VAL_N" --set actors.clips="$C01_CLIPS" --set actors.clip_share=0.3
}

COCO_MINI="$SHARED/coco_train_mini/person_keypoints_train_mini.json"
COCO_SET="{kind: coco, name: coco_train_mini, path: ../$COCO_MINI, images: ../$SHARED/coco_train_mini/images, weight: 0.15}"
train_sets() {  # the data.train list of a look, as YAML flow
  echo "[{kind: pedrec, name: sim_circle, path: ../$OUT/$1_circle, weight: 0.6}," \
       " {kind: pedrec, name: sim_rom, path: ../$OUT/$1_rom, weight: 0.4}, $COCO_SET]"
}

look_of() {  # the render look a rung trains on
  case $1 in
    bp|lite0) echo today ;;
    photo_lofted) echo lofted ;;
    photo_nophotos) echo nophotos ;;
    photo_nolight) echo nolight ;;
    *) echo photo ;;
  esac
}

RECIPE=()
set_recipe() {  # RECIPE=(the model and schedule settings of a rung, on top of configs/sim2real_prior_cpu.yaml)
  RECIPE=()
  case $1 in
    lite0) RECIPE=(--set model.backbone=efficientnet_lite0 --set model.pretrained=imagenet --set model.input_width=192
                   --set model.deconv_channels=128 --set stages.0.backbone_lr=0.0002) ;;  # a BatchNorm ImageNet net
    photo_frozen) RECIPE=(--set stages.0.frozen_epochs="$PRIOR_EPOCHS" --set stages.0.unfrozen_epochs=0) ;;
    photo_partly) RECIPE=(--set model.frozen_stages=3) ;;
    photo_192) RECIPE=(--set model.input_width=192) ;;
    photo_128) RECIPE=(--set model.input_height=128 --set model.input_width=128) ;;
  esac
}

score() {  # score RUN: the real persons and the street set, with the flip test and without
  local run=$1
  [ -f "$run/sim2real/sim2real.json" ] || "$BIN/pedrec" sim2real --checkpoint "$run/last.pt" --data "$SHARED" \
    --out "$run/sim2real" --flip-test
  [ -f "$run/sim2real_noflip/sim2real.json" ] || "$BIN/pedrec" sim2real --checkpoint "$run/last.pt" \
    --data "$SHARED" --out "$run/sim2real_noflip"
  [ -f "$run/eval_c01/metrics.json" ] || "$BIN/pedrec" eval --checkpoint "$run/last.pt" --data "$OUT/c01_val" \
    --out "$run/eval_c01" --flip-test --no-progress
}

score_readout() {  # the off-the-shelf BlazePose row
  local run=$RUNS/blazepose_readout
  mkdir -p "$run"
  [ -f "$run/sim2real/sim2real.json" ] || "$BIN/pedrec" sim2real --checkpoint builtin:blazepose --data "$SHARED" \
    --out "$run/sim2real" --flip-test
  [ -f "$run/sim2real_noflip/sim2real.json" ] || "$BIN/pedrec" sim2real --checkpoint builtin:blazepose \
    --data "$SHARED" --out "$run/sim2real_noflip"
  [ -f "$run/eval_c01/metrics.json" ] || "$BIN/pedrec" eval --checkpoint builtin:blazepose --data "$OUT/c01_val" \
    --out "$run/eval_c01" --flip-test --no-progress
}

RUNGS=("$@")
[ ${#RUNGS[@]} -eq 0 ] && RUNGS=(bp lite0 photo photo_lofted photo_nophotos photo_nolight photo_frozen photo_partly
  photo_192 photo_128 long longest)
render_val
if [ "${RUNGS[*]}" = render ]; then  # every set, nothing trained (to render ahead of training)
  for look in photo today lofted nophotos nolight; do render_set "$look"; done
  exit 0
fi
for rung in "${RUNGS[@]}"; do
  look=$(look_of "$rung")
  render_set "$look"
  epochs=$PRIOR_EPOCHS
  [ "$rung" = long ] && epochs=$PRIOR_LONG_EPOCHS
  [ "$rung" = longest ] && epochs=$PRIOR_LONGEST_EPOCHS
  run=$RUNS/$rung
  set_recipe "$rung"
  train "$run" --config configs/sim2real_prior_cpu.yaml --set "out=$run" --set "data.train=$(train_sets "$look")" \
    --set stages.0.frozen_epochs=1 --set "stages.0.unfrozen_epochs=$((epochs - 1))" \
    --set "data.epoch_size=$PRIOR_EPOCH_SIZE" \
    --set "data.val=[{kind: pedrec, name: sim_c01_val, path: ../$OUT/c01_val, max_samples: 256}]" "${RECIPE[@]}"
  score "$run"
done
score_readout
"$BIN/python" experiments/write_prior_ladder.py --runs "$RUNS" --data "$OUT" --out "${DOCS:-docs}" \
  --script experiments/prior_ladder.sh
# The predictions on all 104 real persons come from the longest-trained best recipe (the command is on the page).
pred=$("$BIN/python" -c "import json, sys; print(json.load(open(sys.argv[1]))['predictions_from'])" \
  "${DOCS:-docs}/results.json")
rm -rf "$OUT/real_persons_predict"
"$BIN/pedrec" predict "$SHARED/real_persons/images" --checkpoint "$RUNS/$pred/last.pt" \
  --boxes "$SHARED/real_persons/persons.json" --flip-test --no-draw \
  --by-id "${DOCS:-docs}/sim2real/real_persons_predictions.json" --out "$OUT/real_persons_predict"
