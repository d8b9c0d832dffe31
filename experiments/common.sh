# What the sim-to-sim experiment scripts (experiments/sim_to_sim*.sh) share: the environment, the datasets (one
# bash function each), and train/evaluate steps that resume. Sourced from the repository root.
# Each set_* function renders (or, when it is already complete, skips) one set and validates it; render_s adds
# up the rendering wall time.
# Training sets: built-in procedural motions (+ the SNU-rig CMU clips for ROM when ../shared is there), bodies
# and appearances from seeds 0..100000. Validation: a street scene, other seeds, bodies/appearances from
# 200000..300000, other clips (the MotionBuilder- and DAZ-rig CMU clips when available).
BIN=${BIN:-.venv/bin}
export MUJOCO_GL=${MUJOCO_GL:-egl}
OUT=out/exp
SHARED=${SHARED:-../shared/data}
mkdir -p "$OUT"
ROM_SHARDS=${ROM_SHARDS:-24}
CIRCLE_SHARDS=${CIRCLE_SHARDS:-24}
C01_SHARDS=${C01_SHARDS:-10}
CIRCLE3_SHARDS=${CIRCLE3_SHARDS:-128}
ROM3_SHARDS=${ROM3_SHARDS:-64}
ROM4_SHARDS=${ROM4_SHARDS:-32}
CIRCLE5_SHARDS=${CIRCLE5_SHARDS:-64}
ROM5_SHARDS=${ROM5_SHARDS:-64}
ROM_CLIPS="[]"
[ -d "$SHARED/cmu_mocap/snu_30fps_19joint" ] && ROM_CLIPS="[$SHARED/cmu_mocap/snu_30fps_19joint]"
C01_CLIPS="[]"
[ -d "$SHARED/cmu_mocap/mb_friendly" ] && C01_CLIPS="[$SHARED/cmu_mocap/mb_friendly, $SHARED/cmu_mocap/daz_friendly]"
# Occluders for the later training sets: parked cars, poles, trees, bins and hydrants on the plazas.
PROPS_CIRCLE="{car: 4, pole: 6, bin: 3, tree: 4, hydrant: 2}"
PROPS_ROM="{car: 2, pole: 3, bin: 2, tree: 2}"
# ROM motions beyond the range-of-motion clips: gestures, turns and falls.
ROM_GESTURES="[rom, look_around, wave, hitchhike, turn_in_place, trip_fall]"
render_s=${render_s:-0}

render() {  # simgen render OUT_NAME ARGS..., adding its wall time to render_s, then validate
  local name=$1 t0; shift
  t0=$(date +%s)
  "$BIN/simgen" render --out "$OUT/$name" "$@" --quiet
  render_s=$((render_s + $(date +%s) - t0))
  "$BIN/simgen" validate "$OUT/$name"
}

set_rom() { render rom --scenario rom --seed 100 --set shards="$ROM_SHARDS" --set actors.clips="$ROM_CLIPS"; }
set_circle() { render circle --scenario circle --seed 101 --set shards="$CIRCLE_SHARDS"; }
set_rom2() { render rom2 --scenario rom --seed 102 --set shards="$ROM_SHARDS" --set actors.clips="$ROM_CLIPS"; }
set_circle2() { render circle2 --scenario circle --seed 103 --set shards="$CIRCLE_SHARDS"; }
set_circle3() {
  render circle3 --scenario circle --seed 105 --set shards="$CIRCLE3_SHARDS" --set "environment.props=$PROPS_CIRCLE"
}
set_rom3() {
  render rom3 --scenario rom --seed 104 --set shards="$ROM3_SHARDS" --set actors.clips="$ROM_CLIPS" \
    --set "environment.props=$PROPS_ROM"
}
set_rom4_falls() {  # trip-and-fall seen from all around (the validation's falls are other seeds and bodies)
  render rom4_falls --scenario rom --seed 106 --set shards="$ROM4_SHARDS" --set "actors.motions=[trip_fall]" \
    --set "environment.props=$PROPS_ROM"
}
set_circle5() {
  render circle5 --scenario circle --seed 107 --set shards="$CIRCLE5_SHARDS" --set "environment.props=$PROPS_CIRCLE"
}
set_rom5() {  # gestures, falls and CMU clips, with occluders
  render rom5 --scenario rom --seed 108 --set shards="$ROM5_SHARDS" --set actors.clips="$ROM_CLIPS" \
    --set "actors.motions=$ROM_GESTURES" \
    --set "environment.props=$PROPS_ROM"
}
set_rom_far() {  # ROM gestures, falls and CMU clips seen from car height at the street set's distances
  render rom_far --scenario rom --seed 109 --set shards=32 --set actors.clips="$ROM_CLIPS" \
    --set "actors.motions=$ROM_GESTURES" \
    --set "environment.props=$PROPS_ROM" --set "camera.distance_m=[10.0, 28.0]" --set "camera.height_m=[0.9, 1.6]"
}
set_rom_street() {  # the same ROM motions on the street layout, with the street set's camera heights and distances
  render rom_street --scenario rom --seed 110 --set shards=32 --set actors.clips="$ROM_CLIPS" \
    --set "actors.motions=$ROM_GESTURES" \
    --set "environment.props=$PROPS_ROM" --set environment.layout=street --set "camera.distance_m=[3.0, 26.0]" \
    --set "camera.height_m=[1.1, 1.6]"
}
set_circle_fresh() {  # a diagnostic, not validation: unseen renders of the training distribution (circle5's settings)
  render circle_fresh --scenario circle --seed 300 --set shards=8 --set "environment.props=$PROPS_CIRCLE"
}
set_c01_val() {
  render c01_val --scenario c01 --seed 200 --set shards="$C01_SHARDS" --set actors.clips="$C01_CLIPS" \
    --set actors.clip_share=0.3
}
set_c01_val_1080() {  # the same validation scenes at the paper's 1080 rows: people three times as tall in pixels
  render c01_val_1080 --scenario c01 --seed 200 --set shards="$C01_SHARDS" --set actors.clips="$C01_CLIPS" \
    --set actors.clip_share=0.3 --set render.width=1440 --set render.height=1080
}

train() {  # train RUN_DIR PEDREC_TRAIN_ARGS...: resumes when RUN_DIR holds a last.pt (a finished run is a no-op)
  local run=$1 resume=()
  shift
  [ -f "$run/last.pt" ] && resume=(--resume)
  "$BIN/pedrec" train "$@" "${resume[@]}"
}

evaluate() {  # evaluate RUN_DIR SET: RUN_DIR/last.pt on OUT/SET -> RUN_DIR/eval_<SET without "_val">, flip test;
  # on c01_val also the sim-to-real check when the real persons are there
  local run=$1 set=$2 extra=()
  [ "$set" = c01_val ] && [ -d "$SHARED/real_persons" ] && extra=(--sim2real "$SHARED")
  "$BIN/pedrec" eval --checkpoint "$run/last.pt" --data "$OUT/$set" --out "$run/eval_${set/_val/}" --flip-test \
    --bf16 "${extra[@]}"
}
