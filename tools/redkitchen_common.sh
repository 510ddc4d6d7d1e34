# Sourced by tools/bench_redkitchen.sh and tools/bench_levers.sh (from the repository root):
# where the build and the shared scene are, and one map-then-evaluate step.
BUILD_DIR=${FOCUSTUNE_BUILD_DIR:-build}
SHARED=${FOCUSTUNE_SHARED:-../shared}
FT="$BUILD_DIR/focustune --shared $SHARED"
SCENE="$SHARED/data/7scenes_redkitchen"
if [[ ! -d "$SCENE/train" ]]; then
  echo "$(basename "$0"): $SCENE not found (set FOCUSTUNE_SHARED)" >&2
  exit 3
fi
[[ -x "$BUILD_DIR/focustune" ]] || ./tools/build.sh

# map_and_eval OUT TAG MAP_ARGS...: maps train/ into OUT/TAG.map (stats OUT/TAG.map.json) and
# evaluates it on test/ (OUT/TAG.poses.txt, OUT/TAG.eval.json). An interrupted benchmark picks up
# where it stopped: a run whose OUT/TAG.eval.json exists is skipped, a map whose stats exist is
# only evaluated, and a map in training goes on from OUT/TAG.checkpoint (map --checkpoint; Ctrl-C
# or SIGTERM keeps it). Delete OUT to start over.
map_and_eval() {
  local out=$1 tag=$2
  shift 2
  [[ -f "$out/$tag.eval.json" ]] && return 0
  if [[ ! -f "$out/$tag.map.json" ]]; then
    echo "== $tag: $*" >&2
    local rc=0
    $FT map "$SCENE/train" "$out/$tag.map" --sfm "$SCENE/sfm" "$@" -q --json "$out/$tag.map.json" \
      --checkpoint "$out/$tag.checkpoint" || rc=$?
    ((rc == 0 || rc == 1)) || return "$rc"  # 1: training diverged; the map is written, and evaluated
  fi
  $FT eval "$out/$tag.map" "$SCENE/test" -q --out "$out/$tag.poses.txt" --json "$out/$tag.eval.json"
}
