#!/usr/bin/env bash
# Speed side by side (issues 4 and 6): focustune on the Vulkan device and a PyTorch CPU
# implementation of the same pipeline (tools/reference/pipeline_speed.py: the same XFeat weights,
# the same 512-wide head, batch 5120, FocusTune sampling at radius 5, 480 rows), in one
# invocation on the same machine, and the ratios ours / PyTorch for one buffer-fill visit, one
# training step and one query.
#
#   tools/bench_speed.sh [FRAMES] [THREADS]     FRAMES mapping frames (default 20), THREADS for
#                                               both sides (default: every core)
#
# focustune's figures come from its own stats: `map --json` (the median of its FRAMES visits and
# of its FRAMES/5 training iterations: PyTorch's side times both after warm-up runs, and our
# first visit and iteration also create the pipelines) and `eval --json` (per-stage query
# medians).
set -euo pipefail
cd "$(dirname "$0")/.."
FRAMES=${1:-20}
THREADS=${2:-$(nproc)}
BUILD_DIR=${FOCUSTUNE_BUILD_DIR:-build}
SHARED=${FOCUSTUNE_SHARED:-../shared}
SCENE="$SHARED/data/7scenes_redkitchen"
WEIGHTS="$SHARED/weights/xfeat/xfeat.onnx"
[[ -d "$SCENE/train" && -f "$WEIGHTS" ]] || { echo "bench_speed.sh: $SCENE or $WEIGHTS not found (set FOCUSTUNE_SHARED)" >&2; exit 3; }
[[ -x "$BUILD_DIR/focustune" ]] || ./tools/build.sh
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

# The first FRAMES mapping frames as their own split, so the fill visits each once.
for part in rgb poses calibration; do mkdir -p "$OUT/train/$part"; done
mapfile -t images < <(find "$SCENE/train/rgb" -maxdepth 1 -type f -printf '%f\n' | sort | head -n "$FRAMES")
for image in "${images[@]}"; do
  key=${image%%.*}
  ln -s "$(realpath "$SCENE/train/rgb/$image")" "$OUT/train/rgb/$image"
  ln -s "$(realpath "$SCENE/train/poses/$key.pose.txt")" "$OUT/train/poses/"
  ln -s "$(realpath "$SCENE/train/calibration/$key.calibration.txt")" "$OUT/train/calibration/"
done

export LP_NUM_THREADS=$THREADS  # lavapipe's rasterizer/compute threads
FT="$BUILD_DIR/focustune --shared $SHARED -q"
$FT map "$OUT/train" "$OUT/speed.map" --sfm "$SCENE/sfm" --buffer $((FRAMES * 1024)) --epochs 1 --batch 5120 \
  --head-width 512 --height 480 --radius 5 --json "$OUT/map.json"
$FT eval "$OUT/speed.map" "$SCENE/test" --limit 10 --json "$OUT/eval.json" > /dev/null
/usr/bin/python3 tools/reference/pipeline_speed.py "$WEIGHTS" "$OUT/train" "$SCENE/sfm" "$FRAMES" "$THREADS" > "$OUT/torch.txt"

device=$("$BUILD_DIR/focustune" devices 2>/dev/null | sed -n 's/.*focustune uses \[[0-9]*\] *\(.*\) (best.*/\1/p' | head -1)
/usr/bin/python3 - "$OUT" "$device" "$THREADS" "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" <<'PY'
import json, sys
out, device, threads, commit = sys.argv[1:5]
m = json.load(open(out + "/map.json"))
e = json.load(open(out + "/eval.json"))
t = dict((l.split()[0], float(l.split()[1])) for l in open(out + "/torch.txt"))
ours = {
    "fill, one visit (decode, augment, backbone, mask, sample)": 1000.0 * m["median_visit_seconds"],
    "training step, batch 5120, width 512": 1000.0 * m["median_step_seconds"],
    "query: decode + backbone + head (480 rows, 512-wide head)": e["ms_load"] + e["ms_backbone"] + e["ms_head"],
}
ref = {
    "fill, one visit (decode, augment, backbone, mask, sample)": t["fill_ms_per_image"],
    "training step, batch 5120, width 512": t["step_ms"],
    "query: decode + backbone + head (480 rows, 512-wide head)": t["query_load_ms"] + t["query_backbone_ms"] + t["query_head_ms"],
}
print("device: %s; PyTorch %s threads on the same CPU; commit %s" % (device, threads, commit))
print("| stage | focustune ms | PyTorch ms | ratio ours / PyTorch |")
print("|---|---|---|---|")
for k in ours:
    print("| %s | %.1f | %.1f | %.2f |" % (k, ours[k], ref[k], ours[k] / ref[k]))
print("| RANSAC (ours only: PyTorch has none) | %.1f | - | - |" % e["ms_ransac"])
print("query split, ours: backbone %.1f ms, head %.1f ms; PyTorch: backbone %.1f ms, head %.1f ms"
      % (e["ms_backbone"], e["ms_head"], t["query_backbone_ms"], t["query_head_ms"]))
PY
