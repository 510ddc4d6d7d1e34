#!/usr/bin/env bash
# Issue 6's levers, measured one at a time from a budget of tools/redkitchen_budgets.sh (`ci`, or
# `quick` and `fast` for the candidates of issue 24's 10-minute budget): each run maps with
# FocusTune sampling (unless the run says otherwise) on every validation fold
# of ../shared/data/7scenes_redkitchen/train (`focustune prepare folds`: per 100-frame segment,
# the middle 80 frames held out of mapping, their middle 60 queried), and the table at the end
# puts the mean over the folds, and the worst fold, next to the mapping time (fill + training),
# the figure the 10-minute goal is about. Levers are chosen here, never on test/ (issue 24);
# FOCUSTUNE_SPLIT=test maps train/ and evaluates test/ instead, for the record.
#
#   tools/bench_levers.sh [RUN...]      default: every run below, in this order
#   FOCUSTUNE_SEEDS=N tools/bench_levers.sh RUN...   each run with seeds 2089 .. 2089+N-1
#
# A seed moves a fold's 5cm/5deg share by up to 30 points, so choose on several: with N seeds each
# run also maps as RUN-seedS (S > 2089; seed 2089 keeps the plain name), and the table adds a row
# "RUN, N seeds" with the mean over seeds and folds and the spread of the seeds' means.
#
# Run the machine otherwise idle: the mapping times are the point. Outputs stay in
# $BUILD_DIR/bench_levers-SPLIT (maps, stats, poses, metrics); a run whose metrics exist is not
# redone (delete the folder to start over).
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=tools/redkitchen_common.sh
source tools/redkitchen_common.sh
SPLIT=${FOCUSTUNE_SPLIT:-validation}
OUT="$BUILD_DIR/bench_levers-$SPLIT"

# shellcheck source=tools/redkitchen_budgets.sh
source tools/redkitchen_budgets.sh
# name | the budget it starts from | what the run changes in it (quick-epochs60-spi340 is the
# fast budget: the run it was chosen by; fast-epochs30 and fast-width64 with FOCUSTUNE_SEEDS=2
# make the two members of a seed ensemble at the fast budget's training time, half the steps or
# half the width each, which tools/ensemble_poses.py then scores; fast-augwide, fast-noaug and
# fast-aughalf move the augmentation's scale and in-plane rotation ranges, ACE's 2/3-3/2 and 15
# degrees, both ways;
# fast-warmup0.1 and fast-warmup0.5 peak the one-cycle schedule at 10% and 50% of the steps
# instead of ACE's 30%; fast-tune trains XFeat's last two layers with the head at a tenth of its
# learning rate, issue 24's backbone fine-tuning, fast-tune-lr1 and fast-tune-lr0.01 at the
# head's own and a hundredth of it)
RUNS=$(cat <<'LIST'
ci|ci|
uniform|ci|--sampling uniform
epochs3|ci|--epochs 3
epochs10|ci|--epochs 10
epochs20|ci|--epochs 20
radius1.25|ci|--radius 1.25
radius5|ci|--radius 5
width256|ci|--head-width 256
rows480|ci|--height 480 --radius 5
spi400|ci|--samples-per-image 400
lr0.01|ci|--max-lr 0.01
lr0.0025|ci|--max-lr 0.0025
multiscale|ci|--backbone xfeat-multiscale
rows480-epochs20|ci|--height 480 --radius 5 --epochs 20
rows480-buffer400k-epochs10|ci|--height 480 --radius 5 --buffer 400000 --epochs 10
rows480-epochs20-lr0.0025|ci|--height 480 --radius 5 --epochs 20 --max-lr 0.0025
rows480-epochs30-lr0.0025|ci|--height 480 --radius 5 --epochs 30 --max-lr 0.0025
rows480-epochs30|ci|--height 480 --radius 5 --epochs 30
rows480-batch5120-epochs20|ci|--height 480 --radius 5 --batch 5120 --epochs 20
quick|quick|
quick-epochs60-spi340|quick|--epochs 60 --samples-per-image 340
quick-buffer600k|quick|--buffer 600000
fast-lr0.005|fast|--max-lr 0.005
fast-batch512|fast|--batch 512
fast|fast|
fast-buffer400k|fast|--buffer 400000 --epochs 30
fast-buffer600k-epochs18|fast|--buffer 600000 --epochs 18
fast-epochs30|fast|--epochs 30
fast-width64|fast|--head-width 64
fast-augwide|fast|--scale-min 0.5 --scale-max 2 --angle-max 30
fast-noaug|fast|--scale-min 1 --scale-max 1 --angle-max 0
fast-aughalf|fast|--scale-min 0.8 --scale-max 1.25 --angle-max 7.5
fast-warmup0.1|fast|--warmup 0.1
fast-warmup0.5|fast|--warmup 0.5
fast-tune|fast|--tune-backbone
fast-tune-lr1|fast|--tune-backbone --tune-lr-scale 1
fast-tune-lr0.01|fast|--tune-backbone --tune-lr-scale 0.01
LIST
)

# The budget's "--flag value" pairs with the run's replacing those of the same flag (the command
# takes each option once).
merge_args() {
  local -A value
  local -a order words
  read -r -a words <<< "$1 $2"
  local f v
  for ((i = 0; i < ${#words[@]}; )); do
    # A switch (--tune-backbone) stands alone: no value follows it.
    f=${words[i]} v=
    if ((i + 1 < ${#words[@]})) && [[ ${words[i + 1]} != --* ]]; then v=${words[i + 1]}; ((i += 2)); else ((i += 1)); fi
    [[ -v "value[$f]" ]] || order+=("$f")
    value[$f]=$v
  done
  for f in "${order[@]}"; do printf '%s %s ' "$f" "${value[$f]}"; done
}

want=("$@")
mkdir -p "$OUT"
while IFS='|' read -r name base extra; do
  if ((${#want[@]})) && [[ ! " ${want[*]} " == *" $name "* ]]; then continue; fi
  for ((s = 0; s < ${FOCUSTUNE_SEEDS:-1}; ++s)); do
    seed=$((2089 + s))
    tag=$name seeded=$extra
    ((s == 0)) || tag=$name-seed$seed seeded="$extra --seed $seed"
    # shellcheck disable=SC2046
    map_and_eval_split "$OUT" "$tag" $(merge_args "$(budget_map_args "$base")" "$seeded")
    echo "$base${seeded:+ + $seeded}" > "$OUT/$tag.args"
  done
done <<< "$RUNS"

PYTHONPATH=tools /usr/bin/env python3 - "$OUT" "$SPLIT" "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" <<'PY'
import os, re, sys
from redkitchen_results import load_run, mean_spread
out, split, commit = sys.argv[1:4]
names = sorted({re.sub(r"\.fold-\d+$", "", f[:-len(".eval.json")]) for f in os.listdir(out) if f.endswith(".eval.json")})
where = "test/" if split == "test" else "the validation folds (mean over folds; worst = the worst fold)"
print(f"\nredkitchen levers on {where}, commit {commit}")
print("| run | changed | 5cm/5deg % | 10cm/5deg % | 2cm/2deg % | worst 10cm/5deg % | median | mapping s (fill + train) | iterations | query ms |")
print("|---|---|---|---|---|---|---|---|---|---|")

def row(label, runs, args):
    ms = [m for m, _ in runs]
    es = [e for _, e in runs]
    f = lambda key, src=es, d=1: mean_spread([x[key] for x in src], d)
    folds = {e.get("folds", 5) for e in es}
    note = f" ({'/'.join(str(n) for n in sorted(folds))} of 5 folds)" if folds != {5} else ""
    worst = min(e.get("worst_segment_pct_10cm_5deg", float("nan")) for e in es)
    fill = sum(m["fill_seconds"] for m in ms) / len(ms)
    train = sum(m["train_seconds"] for m in ms) / len(ms)
    q = sum(e["ms_backbone"] + e["ms_head"] + e["ms_ransac"] for e in es) / len(es)
    print(f"| {label}{note} | {args or '-'} | {f('pct_5cm_5deg')} | {f('pct_10cm_5deg')} | {f('pct_2cm_2deg')} | "
          f"{worst:.1f} | {f('median_rotation_deg', d=2)} deg / {f('median_translation_cm')} cm | "
          f"{fill + train:.0f} ({fill:.0f} + {train:.0f}) | {sum(m['iterations'] for m in ms) / len(ms):.0f} | {q:.0f} |")

def args_of(n):
    path = os.path.join(out, n + ".args")
    return open(path).read().strip() if os.path.exists(path) else "?"

runs = {n: r for n in names if (r := load_run(out, n))}
for n, r in runs.items():
    row(n, [r], args_of(n))
# Each run with other seeds' maps (RUN-seedS) once more: the means over its seeds, each seed's
# figure the mean over its folds, and the spread of the seeds' figures; worst = over every seed.
for n in runs:
    seeded = [n] + [x for x in runs if re.fullmatch(re.escape(n) + r"-seed\d+", x)]
    if len(seeded) > 1:
        row(f"{n}, {len(seeded)} seeds", [runs[x] for x in seeded], args_of(n))
PY
