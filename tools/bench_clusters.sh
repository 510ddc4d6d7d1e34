#!/usr/bin/env bash
# Issue 25 item 4: what a query costs and finds as a scene is cut into more clusters, with every
# head run and with the cluster selection (`--top-clusters K`, localize/cluster_selection.h). Each
# N maps redkitchen with FocusTune sampling at the budget below, the same for every head (25,000
# instances, 20 epochs: 490 iterations of batch 1024), so mapping time grows with N; then
# evaluates with every head and with each K. (With one budget split N ways instead, the 16 heads
# of 245 iterations each localized nothing on two of three folds: nothing to choose between.)
#
#   tools/bench_clusters.sh [N...]       default: 1 4 8 16
#
# FOCUSTUNE_SPLIT=validation (default) maps and queries the validation folds of train/ named by
# BENCH_FOLDS (default "1 3 5"; `focustune prepare folds`), K in TOPS (default "1 2 3 4"): where the
# default K is chosen. FOCUSTUNE_SPLIT=test maps train/ and queries test/, K in TOPS (default: the
# default K), for the record. The last table times the N = 1 map against the largest N with the
# selection on the same frames, alternated three times (the ratio is the figure; run the machine
# otherwise idle). Outputs stay in $BUILD_DIR/bench_clusters-SPLIT; finished steps are not redone.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=tools/redkitchen_common.sh
source tools/redkitchen_common.sh
SPLIT=${FOCUSTUNE_SPLIT:-validation}
OUT="$BUILD_DIR/bench_clusters-$SPLIT"
mkdir -p "$OUT"
CLUSTERS=("$@")
[[ ${#CLUSTERS[@]} -gt 0 ]] || CLUSTERS=(1 4 8 16)
BUDGET=(--height 240 --radius 2.5 --buffer 25000 --samples-per-image 340 --batch 1024 --epochs 20 --head-width 128
  --max-lr 0.0025)
DEFAULT_K=$($FT eval --help | sed -n 's/.*--top-clusters.*(default \([0-9]*\)).*/\1/p')

case "$SPLIT" in
  validation)
    ensure_folds
    SCENES=()
    for f in ${BENCH_FOLDS:-1 3 5}; do SCENES+=("$FOLDS/fold-$f"); done
    TOPS=${TOPS:-1 2 3 4}
    ;;
  test) SCENES=("$SCENE"); TOPS=${TOPS:-$DEFAULT_K} ;;
  *) echo "bench_clusters.sh: FOCUSTUNE_SPLIT must be validation or test" >&2; exit 2 ;;
esac

for scene in "${SCENES[@]}"; do
  where=$(basename "$scene")
  for n in "${CLUSTERS[@]}"; do
    tag="$where.n$n"
    if [[ ! -f "$OUT/$tag.map.json" ]]; then
      echo "== $tag: ${BUDGET[*]} --clusters $n" >&2
      $FT map "$scene/train" "$OUT/$tag.map" --sfm "$scene/sfm" "${BUDGET[@]}" --clusters "$n" -q \
        --json "$OUT/$tag.map.json" --checkpoint "$OUT/$tag.checkpoint"
    fi
    for k in 0 $TOPS; do
      ((k == 0 || k < n)) || continue
      [[ -f "$OUT/$tag.k$k.eval.json" ]] && continue
      $FT eval "$OUT/$tag.map" "$scene/test" -q --top-clusters "$k" --json "$OUT/$tag.k$k.eval.json"
    done
  done
done

# Timing: the smallest and the largest N (the selection's default K) on the same frames, alternated.
small=${CLUSTERS[0]} large=${CLUSTERS[${#CLUSTERS[@]} - 1]}
scene=${SCENES[0]}
where=$(basename "$scene")
for r in 1 2 3; do
  [[ $small != "$large" ]] || break
  $FT eval "$OUT/$where.n$small.map" "$scene/test" -q --limit 60 --json "$OUT/timing.n$small.r$r.json"
  $FT eval "$OUT/$where.n$large.map" "$scene/test" -q --limit 60 --json "$OUT/timing.n$large.r$r.json"
done

/usr/bin/env python3 - "$OUT" "$SPLIT" "$small" "$large" "${CLUSTERS[@]}" <<'PY'
import glob, json, os, statistics, sys
out, split, small, large = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
clusters = sys.argv[5:]
scenes = sorted({os.path.basename(p).split('.n')[0] for p in glob.glob(f'{out}/*.map.json')})
def load(p):
    with open(p) as f: return json.load(f)
print(f'\n{split}: {", ".join(scenes)} (mean over them); K 0 = every head')
print('| N | K | heads run | 10cm/5deg | 5cm/5deg | worst segment 10cm/5cm | ms per query (median) |')
print('|---|---|---|---|---|---|---|')
for n in clusters:
    ks = sorted({int(os.path.basename(p).split('.k')[1].split('.')[0]) for p in glob.glob(f'{out}/*.n{n}.k*.eval.json')})
    for k in ks:
        runs = [load(p) for p in sorted(glob.glob(f'{out}/*.n{n}.k{k}.eval.json'))]
        m = lambda key: statistics.mean(r[key] for r in runs)
        worst10 = min(r.get('worst_segment_pct_10cm_5deg', r['pct_10cm_5deg']) for r in runs)
        worst5 = min(r.get('worst_segment_pct_5cm_5deg', r['pct_5cm_5deg']) for r in runs)
        print(f"| {n} | {k} | {m('heads_run_mean'):.2f} | {m('pct_10cm_5deg'):.1f} | {m('pct_5cm_5deg'):.1f} | "
              f"{worst10:.1f} / {worst5:.1f} | {m('ms_query'):.0f} |")
t = {n: [load(p)['ms_query'] for p in sorted(glob.glob(f'{out}/timing.n{n}.r*.json'))] for n in (small, large)}
if all(t.values()):
    a, b = statistics.median(t[small]), statistics.median(t[large])
    print(f'\ntiming, alternated x{len(t[small])} on 60 frames: N = {small} {a:.1f} ms, N = {large} with the '
          f'selection {b:.1f} ms per query (median): ratio {b / a:.2f}')
PY
