#!/usr/bin/env bash
# focustune's head training against an independent PyTorch trainer (tools/reference/train_head.py)
# on the very same instances: `focustune map --debug-buffer` fills and trains, the PyTorch
# trainer then trains on that buffer with focustune's initial weights and epoch shuffles
# (--same-draws), both heads are evaluated by `focustune eval` on test/, and one table compares
# loss, divergence, accuracy and training time (ours / PyTorch, same machine, same run).
#
#   tools/bench_trainer.sh [MAP_ARGS...]     default: the ci budget at --max-lr 0.01
#
# FOCUSTUNE_TRAINER_PRECISIONS="fp32 fp16" trains the PyTorch head once per precision on the same
# buffer (fp16: mixed-precision training as on a GPU, emulated; see train_head.py), one row each.
#
# The first iterations agree to ~1e-6 (fp32 rounding); later the two drift apart (a prediction
# crossing the valid/invalid boundary changes the batch loss discontinuously), so compare the
# outcome, not the trajectory line by line. Outputs in $BUILD_DIR/bench_trainer.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=tools/redkitchen_common.sh
source tools/redkitchen_common.sh
OUT="$BUILD_DIR/bench_trainer"
ARGS=("$@")
if ((${#ARGS[@]} == 0)); then
  # shellcheck source=tools/redkitchen_budgets.sh
  source tools/redkitchen_budgets.sh
  read -ra ARGS <<<"$(budget_map_args ci) --max-lr 0.01"
fi
# The PyTorch trainer takes the training settings; the fill settings only matter to focustune.
# XFeat backbones only (the map's gray conversion is XFeat's mean of RGB).
arg() {  # arg FLAG DEFAULT: the value of FLAG in ARGS
  local i
  for ((i = 0; i < ${#ARGS[@]} - 1; i++)); do [[ ${ARGS[i]} == "$1" ]] && { echo "${ARGS[i + 1]}"; return; }; done
  echo "$2"
}
rm -rf "$OUT"
mkdir -p "$OUT"
$FT map "$SCENE/train" "$OUT/ours.map" --sfm "$SCENE/sfm" "${ARGS[@]}" -q --json "$OUT/ours.map.json" \
  --debug-dir "$OUT/debug" --debug-visits 0 --debug-buffer || (($? == 1))
read -ra PRECISIONS <<< "${FOCUSTUNE_TRAINER_PRECISIONS:-fp32}"
for precision in "${PRECISIONS[@]}"; do
  /usr/bin/python3 tools/reference/train_head.py "$SCENE/train" "$SCENE/sfm" "$SHARED/weights/xfeat/xfeat.onnx" \
    "$OUT/pytorch-$precision.pt" --buffer-prefix "$OUT/debug/buffer0" --same-draws --threads "$(nproc)" \
    --batch "$(arg --batch 5120)" --epochs "$(arg --epochs 16)" --head-width "$(arg --head-width 512)" \
    --max-lr "$(arg --max-lr 0.005)" --seed "$(arg --seed 2089)" --precision "$precision" \
    --log "$OUT/pytorch-$precision.tsv" > "$OUT/pytorch-$precision.json"
done
$FT eval "$OUT/ours.map" "$SCENE/test" -q --json "$OUT/ours.eval.json"
for precision in "${PRECISIONS[@]}"; do
  $FT eval --ace-head "$OUT/pytorch-$precision.pt" --gray mean --height "$(arg --height 480)" "$SCENE/test" -q \
    --json "$OUT/pytorch-$precision.eval.json"
done
/usr/bin/python3 - "$OUT" "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" "${ARGS[*]}" "${PRECISIONS[@]}" <<'PY'
import json, os, sys
out, commit, args = sys.argv[1:4]
load = lambda f: json.load(open(os.path.join(out, f)))
rows = [("focustune (lavapipe)", load("ours.map.json"), load("ours.eval.json"))]
rows += [(f"PyTorch (CPU, {p}{' emulated' if p == 'fp16' else ''})", load(f"pytorch-{p}.json"),
          load(f"pytorch-{p}.eval.json")) for p in sys.argv[4:]]
print(f"\nredkitchen, one buffer, two trainers; commit {commit}; {args}")
print("| trainer | first loss | final loss | diverged | 5cm/5deg % | 10cm/5deg % | 2cm/2deg % | train s |")
print("|---|---|---|---|---|---|---|---|")
for name, m, e in rows:
    print(f"| {name} | {m['first_loss']:.3f} | {m['final_loss']:.3f} | {'yes' if m['diverged'] else 'no'} | "
          f"{e['pct_5cm_5deg']:.1f} | {e['pct_10cm_5deg']:.1f} | {e['pct_2cm_2deg']:.1f} | {m['train_seconds']:.0f} |")
for name, m, _ in rows[1:]:
    if m.get("skipped_steps"):
        print(f"{name}: {m['skipped_steps']} steps skipped for a non-finite gradient, final loss scale {m['final_loss_scale']:g}")
print(f"training time ours / PyTorch ({sys.argv[4]}): {rows[0][1]['train_seconds'] / rows[1][1]['train_seconds']:.2f}")
PY
