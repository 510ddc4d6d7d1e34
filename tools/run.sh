#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job on the shared redkitchen scene: map train/
# with FocusTune sampling at the quick budget (tools/redkitchen_budgets.sh), evaluate the map on
# all 300 test frames, evaluate ACE's own reference head on the first test frames (a check of
# inference and RANSAC that does not depend on our training), then print a short table and where
# the pictures are (--debug-dir: masks, training curve, learnt point cloud, error curves, queries).
#
# FOCUSTUNE_RUN_BUDGET picks another budget of redkitchen_budgets.sh (ci, quick, fast, reference,
# paper; fast is the 10-minute budget, quick the first run's, the fast budget before 2026-12-21);
# FOCUSTUNE_RUN_MAP_ARGS replaces the mapping options altogether, FOCUSTUNE_RUN_EVAL_LIMIT the
# number of test frames (0: all 300). `focustune selfcheck` (every kernel against its CPU
# implementation) is part of ./tools/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/setup.sh
./tools/build.sh
source tools/redkitchen_budgets.sh
BUILD_DIR=${FOCUSTUNE_BUILD_DIR:-build}
SHARED=${FOCUSTUNE_SHARED:-../shared}
FT="$BUILD_DIR/focustune --shared $SHARED"
SCENE="$SHARED/data/7scenes_redkitchen"
BUDGET=${FOCUSTUNE_RUN_BUDGET:-quick}
MAP_ARGS=${FOCUSTUNE_RUN_MAP_ARGS:-$(budget_map_args "$BUDGET")}
LIMIT=${FOCUSTUNE_RUN_EVAL_LIMIT:-0}
OUT="$BUILD_DIR/run"
mkdir -p "$OUT"
started=$(date +%s)

$FT devices
if [[ ! -d "$SCENE/train" ]]; then
  echo "run.sh: $SCENE not found (set FOCUSTUNE_SHARED); stopping after the device list" >&2
  exit 0
fi
# shellcheck disable=SC2086
$FT map "$SCENE/train" "$OUT/redkitchen.map" --sfm "$SCENE/sfm" $MAP_ARGS --debug-dir "$OUT/debug/map" \
  --json "$OUT/map_stats.json"
$FT info "$OUT/redkitchen.map"
$FT eval "$OUT/redkitchen.map" "$SCENE/test" --limit "$LIMIT" --out "$OUT/poses_test.txt" \
  --debug-dir "$OUT/debug/eval" --json "$OUT/eval.json"
$FT eval --ace-head "$SHARED/reference/ace-xfeat-uniform/head.pt" "$SCENE/test" --limit 10 \
  --json "$OUT/eval_ace_head.json" -q

python3 - "$OUT" "$(($(date +%s) - started))" <<'EOF'
import json, os, sys
out, seconds = sys.argv[1], int(sys.argv[2])
m = json.load(open(os.path.join(out, "map_stats.json")))
e = json.load(open(os.path.join(out, "eval.json")))
a = json.load(open(os.path.join(out, "eval_ace_head.json")))
query_ms = e["ms_backbone"] + e["ms_head"] + e["ms_ransac"]
rows = [
    ("test frames", "%d" % e["frames"]),
    ("within 5 cm / 5 deg", "%.1f%%" % e["pct_5cm_5deg"]),
    ("within 10 cm / 5 deg", "%.1f%%" % e["pct_10cm_5deg"]),
    ("worst segment (10 cm / 5 deg)", "%.1f%% (%s)" % (e["worst_segment_pct_10cm_5deg"], e["worst_segment"])),
    ("median error", "%.2f cm, %.2f deg" % (e["median_translation_cm"], e["median_rotation_deg"])),
    ("mapping", "%.0f s (fill %.0f s, training %.0f s)" % (m["fill_seconds"] + m["train_seconds"],
                                                          m["fill_seconds"], m["train_seconds"])),
    ("query (median)", "%.0f ms (backbone %.0f, heads %.0f, RANSAC %.0f)" % (query_ms, e["ms_backbone"],
                                                                            e["ms_head"], e["ms_ransac"])),
    ("map size", "%.2f MB (backbone inside)" % (m["map_bytes"] / 1e6)),
    ("ACE's reference head, 10 frames", "%.0f%% within 5 cm / 5 deg" % a["pct_5cm_5deg"]),
    ("whole run", "%d s" % seconds),
]
print("\nrun.sh: redkitchen, mapped on train/, evaluated on test/")
for k, v in rows:
    print("  %-32s %s" % (k, v))
print("\npictures:")
for p in ["debug/map/masks", "debug/map/training.svg", "debug/map/points.ply", "debug/eval/error_curves.svg",
          "debug/eval/queries"]:
    print("  " + os.path.join(out, p))
EOF
