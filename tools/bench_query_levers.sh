#!/usr/bin/env bash
# Issue 24's query-time levers (RANSAC hypotheses, inlier threshold, a second tight refinement,
# the query's rows), measured on the validation folds with the maps a tools/bench_levers.sh run
# already made: only `eval` runs, so each setting costs seconds a fold. The table puts each
# setting's mean over the folds beside the worst fold and the RANSAC time; choose here, never on
# test/.
#
#   tools/bench_query_levers.sh [MAP_RUN[,MAP_RUN...]] [NAME...]
#       MAP_RUN: a bench_levers.sh run whose fold maps exist (default quick-epochs60-spi340, the
#       fast budget's training). Several, comma-separated (the same run's seeds, e.g.
#       fast,fast-seed2090): each setting gets a row per run and one with the mean over the runs
#       and the runs' spread (population sd), the mean over folds and seeds to choose on.
#
# Settings are evaluated in the list's order (or only those NAMEd); outputs stay in
# $BUILD_DIR/bench_query-validation/MAP_RUN (a setting whose metrics exist is not redone).
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=tools/redkitchen_common.sh
source tools/redkitchen_common.sh
IFS=, read -r -a MAP_RUNS <<< "${1:-quick-epochs60-spi340}"
shift $(($# ? 1 : 0))
MAPS="$BUILD_DIR/bench_levers-validation"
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
for run in "${MAP_RUNS[@]}"; do
  ls "$MAPS/$run".fold-*.map > /dev/null 2>&1 || {
    echo "$(basename "$0"): no fold maps of '$run' in $MAPS (run tools/bench_levers.sh $run first)" >&2
    exit 3
  }
done
for run in "${MAP_RUNS[@]}"; do
  OUT="$BUILD_DIR/bench_query-validation/$run"
  mkdir -p "$OUT"
  while IFS='|' read -r name flags; do
    if ((${#want[@]})) && [[ ! " ${want[*]} " == *" $name "* ]]; then continue; fi
    for map in "$MAPS/$run".fold-*.map; do
      fold=${map%.map}
      fold=${fold##*.}
      [[ -f "$OUT/$name.$fold.eval.json" ]] && continue
      echo "== $run $name.$fold: $flags" >&2
      # shellcheck disable=SC2086
      $FT eval "$map" "$FOLDS/$fold/test" -q $flags --out "$OUT/$name.$fold.poses.txt" \
        --json "$OUT/$name.$fold.eval.json"
    done
    echo "$flags" > "$OUT/$name.args"
  done <<< "$SETTINGS"
done

# shellcheck disable=SC2046
PYTHONPATH=tools /usr/bin/env python3 - "$BUILD_DIR/bench_query-validation" "$(IFS=,; echo "${MAP_RUNS[*]}")" \
  "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" $(cut -d'|' -f1 <<< "$SETTINGS") <<'PY'
import glob, json, os, sys
from redkitchen_results import mean_spread
base, runs, commit = sys.argv[1:4]
runs = runs.split(",")
order = sys.argv[4:]
print(f"\nquery-time levers on the validation folds, maps of bench_levers run{'s' if len(runs) > 1 else ''} "
      f"{', '.join(repr(r) for r in runs)}, commit {commit}")
print("| setting | eval flags | 5cm/5deg % | 10cm/5deg % | 2cm/2deg % | worst fold 10cm / 5cm % | median | per fold 10cm / 5cm % | ms ransac |")
print("|---|---|---|---|---|---|---|---|---|")

def row(label, flags, runs_evals):
    """runs_evals: per run, its folds' eval metrics. A share is the mean over the folds, then over
    the runs (± their spread); per fold: the mean over the runs."""
    per_run = lambda k: [sum(e[k] for e in ev) / len(ev) for ev in runs_evals]
    folds = {len(ev) for ev in runs_evals}
    note = "" if folds == {5} else f" ({'/'.join(str(n) for n in sorted(folds))} folds)"
    every = [e for ev in runs_evals for e in ev]
    worst = min(every, key=lambda e: (e["pct_10cm_5deg"], e["pct_5cm_5deg"]))
    width = min(folds)
    per = ", ".join(f"{sum(ev[i]['pct_10cm_5deg'] for ev in runs_evals) / len(runs_evals):.0f} / "
                    f"{sum(ev[i]['pct_5cm_5deg'] for ev in runs_evals) / len(runs_evals):.0f}" for i in range(width))
    print(f"| {label}{note} | `{flags}` | {mean_spread(per_run('pct_5cm_5deg'))} | {mean_spread(per_run('pct_10cm_5deg'))} | "
          f"{mean_spread(per_run('pct_2cm_2deg'))} | {worst['pct_10cm_5deg']:.1f} / {worst['pct_5cm_5deg']:.1f} | "
          f"{mean_spread(per_run('median_rotation_deg'), 2)} deg / {mean_spread(per_run('median_translation_cm'))} cm | {per} | "
          f"{sum(per_run('ms_ransac')) / len(runs_evals):.0f} |")

for name in order:
    found = []
    for run in runs:
        out = os.path.join(base, run)
        args = os.path.join(out, name + ".args")
        evals = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(out, name + ".fold-*.eval.json")))]
        if os.path.exists(args) and evals:
            found.append((run, open(args).read().strip(), evals))
    for run, flags, evals in found:
        row(name if len(runs) == 1 else f"{name} ({run})", flags, [evals])
    if len(found) > 1:
        row(f"{name}, {len(found)} runs", found[0][1], [ev for _, _, ev in found])
PY
