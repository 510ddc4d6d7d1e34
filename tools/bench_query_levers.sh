#!/usr/bin/env bash
# Issue 24's query-time levers (RANSAC hypotheses, inlier threshold, a second tight refinement,
# the query's rows), measured on the validation folds with the maps a tools/bench_levers.sh run
# already made: only `eval` runs, so each setting costs seconds a fold. The table puts each
# setting's mean over the folds beside the worst fold and the RANSAC time; choose here, never on
# test/.
#
#   tools/bench_query_levers.sh [MAP_RUN] [NAME...]   MAP_RUN: a bench_levers.sh run whose fold
#                                                     maps exist (default quick-epochs60-spi340,
#                                                     the fast budget's training)
#
# Settings are evaluated in the list's order (or only those NAMEd); outputs stay in
# $BUILD_DIR/bench_query-validation/MAP_RUN (a setting whose metrics exist is not redone).
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=tools/redkitchen_common.sh
source tools/redkitchen_common.sh
MAP_RUN=${1:-quick-epochs60-spi340}
shift $(($# ? 1 : 0))
MAPS="$BUILD_DIR/bench_levers-validation"
OUT="$BUILD_DIR/bench_query-validation/$MAP_RUN"
# name | eval flags (explicit, so maps that record query settings are measured alike)
SETTINGS=$(cat <<'LIST'
dsac|--hypotheses 64 --threshold 10 --refine-threshold 0
h256|--hypotheses 256 --threshold 10 --refine-threshold 0
h1024|--hypotheses 1024 --threshold 10 --refine-threshold 0
t5|--hypotheses 64 --threshold 5 --refine-threshold 0
t20|--hypotheses 64 --threshold 20 --refine-threshold 0
t30|--hypotheses 64 --threshold 30 --refine-threshold 0
h256-t30|--hypotheses 256 --threshold 30 --refine-threshold 0
h1024-t20|--hypotheses 1024 --threshold 20 --refine-threshold 0
h1024-t25|--hypotheses 1024 --threshold 25 --refine-threshold 0
h1024-t30|--hypotheses 1024 --threshold 30 --refine-threshold 0
h1024-t40|--hypotheses 1024 --threshold 40 --refine-threshold 0
h4096-t20|--hypotheses 4096 --threshold 20 --refine-threshold 0
h1024-t30-r10|--hypotheses 1024 --threshold 30 --refine-threshold 10
h1024-t30-r15|--hypotheses 1024 --threshold 30 --refine-threshold 15
rows360|--hypotheses 64 --threshold 10 --refine-threshold 0 --height 360
rows600|--hypotheses 64 --threshold 10 --refine-threshold 0 --height 600
LIST
)
want=("$@")
mkdir -p "$OUT"
ls "$MAPS/$MAP_RUN".fold-*.map > /dev/null 2>&1 || {
  echo "$(basename "$0"): no fold maps of '$MAP_RUN' in $MAPS (run tools/bench_levers.sh $MAP_RUN first)" >&2
  exit 3
}
while IFS='|' read -r name flags; do
  if ((${#want[@]})) && [[ ! " ${want[*]} " == *" $name "* ]]; then continue; fi
  for map in "$MAPS/$MAP_RUN".fold-*.map; do
    fold=${map%.map}
    fold=${fold##*.}
    [[ -f "$OUT/$name.$fold.eval.json" ]] && continue
    echo "== $name.$fold: $flags" >&2
    # shellcheck disable=SC2086
    $FT eval "$map" "$FOLDS/$fold/test" -q $flags --out "$OUT/$name.$fold.poses.txt" \
      --json "$OUT/$name.$fold.eval.json"
  done
  echo "$flags" > "$OUT/$name.args"
done <<< "$SETTINGS"

# shellcheck disable=SC2046
/usr/bin/env python3 - "$OUT" "$MAP_RUN" "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" \
  $(cut -d'|' -f1 <<< "$SETTINGS") <<'PY'
import glob, json, os, sys
out, run, commit = sys.argv[1:4]
order = sys.argv[4:]
print(f"\nquery-time levers on the validation folds, maps of bench_levers run '{run}', commit {commit}")
print("| setting | eval flags | 5cm/5deg % | 10cm/5deg % | 2cm/2deg % | worst fold 10cm / 5cm % | median | per fold 10cm / 5cm % | ms ransac |")
print("|---|---|---|---|---|---|---|---|---|")
for name in order:
    args = os.path.join(out, name + ".args")
    if not os.path.exists(args):
        continue
    evals = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(out, name + ".fold-*.eval.json")))]
    if not evals:
        continue
    mean = lambda k: sum(e[k] for e in evals) / len(evals)
    worst = min(evals, key=lambda e: (e["pct_10cm_5deg"], e["pct_5cm_5deg"]))
    folds = "" if len(evals) == 5 else f" ({len(evals)} folds)"
    per = ", ".join(f"{e['pct_10cm_5deg']:.0f} / {e['pct_5cm_5deg']:.0f}" for e in evals)
    print(f"| {name}{folds} | `{open(args).read().strip()}` | {mean('pct_5cm_5deg'):.1f} | {mean('pct_10cm_5deg'):.1f} | "
          f"{mean('pct_2cm_2deg'):.1f} | {worst['pct_10cm_5deg']:.1f} / {worst['pct_5cm_5deg']:.1f} | "
          f"{mean('median_rotation_deg'):.2f} deg / {mean('median_translation_cm'):.1f} cm | {per} | {mean('ms_ransac'):.0f} |")
PY
