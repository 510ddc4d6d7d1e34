# shellcheck shell=bash
# Sourced by tools/bench_redkitchen.sh and tools/bench_levers.sh (from the repository root):
# where the build and the shared scene are, the validation folds, and one map-then-evaluate step.
BUILD_DIR=${FOCUSTUNE_BUILD_DIR:-build}
SHARED=${FOCUSTUNE_SHARED:-../shared}
FT="$BUILD_DIR/focustune --shared $SHARED"
SCENE="$SHARED/data/7scenes_redkitchen"
if [[ ! -d "$SCENE/train" ]]; then
  echo "$(basename "$0"): $SCENE not found (set FOCUSTUNE_SHARED)" >&2
  exit 3
fi
[[ -x "$BUILD_DIR/focustune" ]] || ./tools/build.sh

# map_and_eval_on SCENE_DIR OUT TAG MAP_ARGS...: maps SCENE_DIR/train (its SfM model
# SCENE_DIR/sfm) into OUT/TAG.map (stats OUT/TAG.map.json) and evaluates it on SCENE_DIR/test
# (OUT/TAG.poses.txt, OUT/TAG.eval.json). An interrupted benchmark picks up where it stopped: a run
# whose OUT/TAG.eval.json exists is skipped, a map whose stats exist is only evaluated, and a map
# in training goes on from OUT/TAG.checkpoint (map --checkpoint; Ctrl-C or SIGTERM keeps it).
# Delete OUT to start over.
map_and_eval_on() {
  local scene=$1 out=$2 tag=$3
  shift 3
  [[ -f "$out/$tag.eval.json" ]] && return 0
  if [[ ! -f "$out/$tag.map.json" ]]; then
    echo "== $tag: $*" >&2
    local rc=0
    $FT map "$scene/train" "$out/$tag.map" --sfm "$scene/sfm" "$@" -q --json "$out/$tag.map.json" \
      --checkpoint "$out/$tag.checkpoint" || rc=$?
    ((rc == 0 || rc == 1)) || return "$rc"  # 1: training diverged; the map is written, and evaluated
  fi
  $FT eval "$out/$tag.map" "$scene/test" -q --out "$out/$tag.poses.txt" --json "$out/$tag.eval.json"
}

# map_and_eval OUT TAG MAP_ARGS...: the same on the shared scene (train/ -> test/).
map_and_eval() { map_and_eval_on "$SCENE" "$@"; }

# Validation folds of train/ alone (issue 24; `focustune prepare folds`, defaults: per 100-frame
# segment, the middle 80 frames held out of mapping and their middle 60 queried), made once.
FOLDS="$BUILD_DIR/validation_folds"
ensure_folds() {
  [[ -f "$FOLDS/folds.json" ]] && return 0
  $FT prepare folds "$SCENE/train" "$FOLDS" --sfm "$SCENE/sfm" --test-split "$SCENE/test" >&2
}

# map_and_eval_split OUT TAG MAP_ARGS...: on the split $SPLIT names: "validation" maps and
# evaluates every fold (OUT/TAG.fold-K.*; tools/redkitchen_results.py averages them), "test" the
# shared scene (OUT/TAG.*).
map_and_eval_split() {
  local out=$1 tag=$2
  shift 2
  case "$SPLIT" in
    test) map_and_eval "$out" "$tag" "$@" ;;
    validation)
      ensure_folds
      local fold
      for fold in "$FOLDS"/fold-*/; do
        fold=${fold%/}
        map_and_eval_on "$fold" "$out" "$tag.${fold##*/}" "$@"
      done
      ;;
    *) echo "$(basename "$0"): FOCUSTUNE_SPLIT must be validation or test, not '$SPLIT'" >&2; return 2 ;;
  esac
}
