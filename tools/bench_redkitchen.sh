#!/usr/bin/env bash
# The redkitchen accuracy benchmark (issue 6): maps ../shared/data/7scenes_redkitchen/train with
# FocusTune sampling and with uniform (ACE) sampling at a named budget, evaluates both on test/,
# and prints one table (accuracy, mapping and query times, map size, device), the accuracy per
# segment, and beside it that of ACE's reference head (../shared/reference/ace-xfeat-uniform).
# FOCUSTUNE_SPLIT=validation runs it on the validation folds of train/ instead (issue 24: every
# budget is chosen there; test/ is evaluated once per chosen configuration, for the record).
#
#   tools/bench_redkitchen.sh [BUDGET] [SEEDS] [table]   BUDGET: ci (default), quick, fast, reference or paper
#   (`table`: print the table of the runs already done, run nothing)
#
# Budgets (per map; the head step dominates, so their cost is iterations x head width^2):
#   reference  ACE's settings as the issue's reference run: 480 rows, buffer 800,000, 1024 per
#              image, batch 5120, 16 epochs (2,496 iterations), head width 512.
#   paper      FocusTune's paper budget: buffer 8,000,000, 16 epochs (only sensible on a GPU).
#   fast       the 10-minute budget (issue 24), chosen on the validation folds: 480 rows, a
#              128-wide head, 340 samples per visit (the 200,000-instance buffer then holds ~590
#              visits, about one per mapping frame) and 60 epochs (11,700 iterations of 1024) at a
#              peak learning rate of 2.5e-3. Against `quick` on the folds, one seed: 10cm/5deg
#              82.0% vs 42.7%, 5cm/5deg 46.7% vs 15.3% (README, "Where settings are chosen").
#              Its maps record the query RANSAC chosen on the same folds (1024 hypotheses, 30 px;
#              tools/bench_query_levers.sh), which on test/ lost 3.7 points within 10 cm.
#   quick      the first run's budget (tools/run.sh) and the `fast` budget until 2026-12-21: the
#              same with 1024 samples per visit (~196 visits) and 20 epochs (3,900 iterations);
#              3.5 minutes of mapping. Chosen on test/, before the validation folds existed.
#   ci         small enough for CI on lavapipe: 240 rows, a narrow head, few iterations.
# SEEDS (default 1) maps and evaluates each sampling with seeds 2089, 2090, ... and reports the
# mean and spread. Outputs (maps, stats, poses, metrics) stay in $BUILD_DIR/bench_redkitchen/BUDGET;
# a run whose metrics are there is not redone (delete the folder to start over).
# FOCUSTUNE_BENCH_ONLY="focus-2091 uniform-2091" runs only the maps named (SAMPLING-SEED), e.g. to
# spread the hours of a reference-budget benchmark over machines; the table shows what is done.
set -euo pipefail
cd "$(dirname "$0")/.."
BUDGET=${1:-ci}
SEEDS=${2:-1}
TABLE_ONLY=0
if [[ "${3:-}" == table ]]; then TABLE_ONLY=1; fi
# shellcheck source=tools/redkitchen_common.sh
source tools/redkitchen_common.sh
SPLIT=${FOCUSTUNE_SPLIT:-test}
OUT="$BUILD_DIR/bench_redkitchen/$BUDGET"
[[ "$SPLIT" == test ]] || OUT="$OUT-$SPLIT"

# shellcheck source=tools/redkitchen_budgets.sh
source tools/redkitchen_budgets.sh
MAP=$(budget_map_args "$BUDGET") || { echo "bench_redkitchen.sh: unknown budget '$BUDGET' (ci, fast, reference or paper)" >&2; exit 2; }
mkdir -p "$OUT"

# Seed by seed, both samplings each: a benchmark stopped partway (the reference budget takes
# hours per map on a CPU driver) has maps of both samplings for the seeds it finished, and run
# again it picks up where it stopped (tools/redkitchen_common.sh); the table needs every seed.
for ((k = 0; k < SEEDS && !TABLE_ONLY; k++)); do
  seed=$((2089 + k))
  for sampling in focus uniform; do
    [[ -z "${FOCUSTUNE_BENCH_ONLY:-}" || " $FOCUSTUNE_BENCH_ONLY " == *" $sampling-$seed "* ]] || continue
    # shellcheck disable=SC2086
    map_and_eval_split "$OUT" "$sampling-$seed" --sampling "$sampling" --seed "$seed" $MAP
  done
done
DEVICE=$($FT devices 2>/dev/null | sed -n 's/^\* \[[0-9]*\] //p' | head -1)

# The binary's own revision (its build's `git describe`), which may not be this checkout's.
REVISION=$($FT --version | sed -n 's/.*(\(.*\))$/\1/p')
ACE_POSES="$SHARED/reference/ace-xfeat-uniform/poses_test.txt"
PYTHONPATH=tools /usr/bin/env python3 - "$OUT" "$BUDGET" "$SEEDS" "$DEVICE" "${REVISION:-unknown}" "$SPLIT" "$ACE_POSES" <<'PY'
import json, statistics, sys, os
from redkitchen_results import load_run, pose_errors, segments_of, share
out, budget, seeds, device, commit, split, ace_poses = sys.argv[1:8]
seeds = int(seeds)
cols = [("5cm/5deg %", "pct_5cm_5deg", "e"), ("10cm/5deg %", "pct_10cm_5deg", "e"), ("2cm/2deg %", "pct_2cm_2deg", "e"),
        ("median deg", "median_rotation_deg", "e"), ("median cm", "median_translation_cm", "e"),
        ("fill s", "fill_seconds", "m"), ("train s", "train_seconds", "m"), ("iterations", "iterations", "m"),
        ("ms backbone", "ms_backbone", "e"), ("ms head", "ms_head", "e"), ("ms ransac", "ms_ransac", "e"),
        ("map bytes", "map_bytes", "m"), ("worst segment 10cm/5deg %", "worst_segment_pct_10cm_5deg", "e"),
        ("worst segment 5cm/5deg %", "worst_segment_pct_5cm_5deg", "e")]
def fmt(vals):
    if len(vals) == 1: return f"{vals[0]:.4g}"
    return f"{statistics.mean(vals):.4g} ± {statistics.pstdev(vals):.2g}"
# Each map's stats name the build that made it (older stats do not); a run may span builds
# whose training is the same, e.g. a benchmark resumed with a faster binary.
builds = {}
for sampling in ("focus", "uniform"):
    for k in range(seeds):
        tag = f"{sampling}-{2089 + k}"
        run = load_run(out, tag)
        if run:
            v = run[0].get("focustune", "(build not recorded)")
            builds.setdefault(v.split("(")[-1].rstrip(")") if "(" in v else v, []).append(tag)
made = "; ".join(f"{b}: {', '.join(t)}" for b, t in builds.items()) if len(builds) > 1 else None
where = "test/" if split == "test" else "the validation folds of train/ (mean over folds)"
print(f"\nredkitchen benchmark, budget '{budget}', {seeds} seed(s), on {where}, device: {device}, focustune {commit}")
if made: print(f"maps made by: {made}")
print("| sampling | seeds | " + " | ".join(c[0] for c in cols) + " |")
print("|---" * (len(cols) + 2) + "|")
for sampling in ("focus", "uniform"):
    rows, done = [], []
    for k in range(seeds):
        run = load_run(out, f"{sampling}-{2089 + k}")
        if not run: continue  # not run yet (table)
        rows.append(run)
        done.append(str(2089 + k))
    if not rows:
        print(f"| {sampling} | none done |" + " |" * len(cols))
        continue
    cells = [",".join(done)]
    for _, key, src in cols:
        if any(key not in (m if src == "m" else e) for m, e in rows):
            cells.append("-")  # evaluated by a build before the key existed
            continue
        vals = [float((m if src == "m" else e)[key] or 0) for m, e in rows]
        cells.append(fmt(vals))
    print(f"| {sampling} | " + " | ".join(cells) + " |")
    per_seed = [e.get("segments") for _, e in rows]
    if all(per_seed) and len({len(x) for x in per_seed}) == 1:
        parts = []
        for i, seg in enumerate(per_seed[0]):
            ten = fmt([float(x[i]["pct_10cm_5deg"]) for x in per_seed])
            five = fmt([float(x[i]["pct_5cm_5deg"]) for x in per_seed])
            parts.append(f"{seg['first'].split('.')[0]}..{seg['last'].split('.')[0]}: {ten} / {five}")
        print(f"|   {sampling} per segment (10cm/5deg / 5cm/5deg %) | " + "; ".join(parts) + " |")
# ACE's own run on test/, per segment as above, for the comparison issue 24 asks for.
if split == "test" and os.path.exists(ace_poses):
    errors = pose_errors(ace_poses)
    parts = [f"{seg[0].split('.')[0]}..{seg[-1].split('.')[0]}: {share(errors, seg, 10, 5):.4g} / {share(errors, seg, 5, 5):.4g}"
             for seg in segments_of(sorted(errors))]
    print(f"|   ACE's reference head per segment (10cm/5deg / 5cm/5deg %) | " + "; ".join(parts) + " |")
PY
