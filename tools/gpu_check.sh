#!/usr/bin/env bash
# One command for a GPU machine (issue 22): what focustune does on this device, in one table.
#
#   tools/gpu_check.sh          devices, selfcheck, the test suite's GPU cases, the kernel
#                               benchmarks (GEMM and convolution GFLOP/s at the head's and
#                               XFeat's shapes, as a fraction of the device's measured fp32 peak),
#                               XFeat ms per 640x480 frame, one training step at batch 5120 and
#                               width 512, the query latency at 480 rows, and the `fast`-budget
#                               redkitchen map and evaluation (FocusTune sampling, seed 2089).
#                               Sized for 8 minutes on a desktop GPU.
#   tools/gpu_check.sh paper    also the paper budget (8M-instance buffer, 16 epochs) with both
#                               samplings (tools/bench_redkitchen.sh paper).
#   tools/gpu_check.sh quick    everything but the redkitchen maps.
#   tools/gpu_check.sh table    prints the table of the last run again, runs nothing.
#
# Each step has a time limit sized for a desktop GPU (GPU_CHECK_TIMEOUT_SCALE multiplies them:
# 10 or more on lavapipe), so a slow or hung step is marked and the table still prints. Logs and
# the table (table.md) go to $GPU_CHECK_OUT (default $BUILD_DIR/gpu_check). The build must exist
# (tools/build.sh; FOCUSTUNE_BUILD_DIR); the shared data is found as everywhere
# (FOCUSTUNE_SHARED, else ../shared). FOCUSTUNE_DEVICE picks the device.
#
# The peak is measured (shaders/fma_peak.comp: independent multiply-add chains from registers),
# not taken from a data sheet, since a device need not hold its boost clock.
set -uo pipefail
cd "$(dirname "$0")/.." || exit 2
MODE=${1:-default}
case "$MODE" in default | paper | quick | table) ;; *) echo "gpu_check.sh: unknown mode '$MODE' (paper, quick, table)" >&2; exit 2 ;; esac
BUILD_DIR=${FOCUSTUNE_BUILD_DIR:-build}
SHARED=${FOCUSTUNE_SHARED:-../shared}
OUT=${GPU_CHECK_OUT:-$BUILD_DIR/gpu_check}
SCALE=${GPU_CHECK_TIMEOUT_SCALE:-1}
FT="$BUILD_DIR/focustune"
BENCH="$BUILD_DIR/bench/focustune_bench"
for f in "$FT" "$BENCH"; do
  [[ -x "$f" ]] || { echo "gpu_check.sh: $f not found: build first (tools/build.sh)" >&2; exit 3; }
done
mkdir -p "$OUT"
START=$(date +%s)
if [[ "$MODE" == table ]]; then
  [[ -f "$OUT/steps.tsv" ]] || { echo "gpu_check.sh: no earlier run in $OUT" >&2; exit 3; }
  START=$(($(date +%s) - $(awk -F'\t' '{s += $3} END {print s}' "$OUT/steps.tsv")))
  RUN_MODE=$(cat "$OUT/mode" 2>/dev/null || echo default)
else
  : >"$OUT/steps.tsv"
  echo "$MODE" >"$OUT/mode"
  RUN_MODE=$MODE
fi

# step NAME SECONDS COMMAND...: runs it with a time limit, its output in $OUT/NAME.log, and
# records name, status and seconds for the table.
step() {
  local name=$1 limit=$2
  shift 2
  local t0 status
  t0=$(date +%s)
  echo "== $name (limit $((limit * SCALE)) s)"
  timeout --signal=TERM --kill-after=10 $((limit * SCALE)) "$@" >"$OUT/$name.log" 2>&1
  case $? in
    0) status=ok ;;
    124 | 137) status=timeout ;;
    *) status=FAIL ;;
  esac
  printf '%s\t%s\t%s\n' "$name" "$status" $(($(date +%s) - t0)) >>"$OUT/steps.tsv"
  echo "   $status in $(($(date +%s) - t0)) s (log: $OUT/$name.log)"
}

if [[ "$MODE" != table ]]; then
step devices 30 "$FT" -v devices
step selfcheck 120 "$FT" --validation selfcheck

# The suites that run kernels on the device (CPU-only suites, the file readers and the long
# redkitchen cases are left out: the last come from the maps below).
GPU_SUITES='OddShapes|Gemm|OddSizes|GemmVariants|GemmFixture|GemmSubgroupApplies|UpAndDown|SmallHeads|HomogeneousHeads'
GPU_SUITES+='|HeadTrainingDeterminism|HeadReference|Types|Runtime|RuntimeTest|SpirvReflection|HazardTracker'
GPU_SUITES+='|ModifiedXFeat|BackboneTest|Conv2dFixture|NormalizeTest|ReduceTest|ResizeTest|PoolTest|CopyWindowTest'
GPU_SUITES+='|ImageWarpTest|SamplingTest|FocusMaskTest|MapSceneTest|TinyMapTest|MapSyntheticTest|Clusters|Evaluate'
GPU_SUITES+='|CApi|Cli|DeviceProfiles|DeviceSelection|DisabledFeatures|DeviceLost|MemoryLimit|BufferBudget'
step tests 240 ctest --test-dir "$BUILD_DIR" -j"$(nproc)" --output-on-failure -R "^($GPU_SUITES)[./]"

# Kernel benchmarks, one JSON for the table.
BENCH_CASES='fma_peak/focustune|gemm_(nt|nn|tn)_5120x512x512/focustune|xfeat_3x3_(64x64_60x80|24x24_120x160)/focustune'
BENCH_CASES+='|ace_3x3_256x256_60x80/focustune|backbone_xfeat_640x480/focustune|head_step_b5120_w512/focustune'
BENCH_CASES+='|localize_640x480_head512/focustune'
step benchmarks 180 "$BENCH" --benchmark_filter="$BENCH_CASES" --benchmark_format=json \
  --benchmark_out="$OUT/benchmarks.json" --benchmark_out_format=json

# The fast budget, FocusTune sampling, seed 2089: its map and evaluation on test/, for the record
# (the budget was chosen elsewhere; see the README).
if [[ "$MODE" != quick ]]; then
  # shellcheck source=tools/redkitchen_budgets.sh
  source tools/redkitchen_budgets.sh
  read -ra FAST <<<"$(budget_map_args fast) --sampling focus --seed 2089"
  SCENE="$SHARED/data/7scenes_redkitchen"
  step fast_map 240 "$FT" --shared "$SHARED" map "$SCENE/train" "$OUT/fast.map" --sfm "$SCENE/sfm" "${FAST[@]}" \
    -q --json "$OUT/fast_map.json"
  step fast_eval 120 "$FT" --shared "$SHARED" eval "$OUT/fast.map" "$SCENE/test" -q --json "$OUT/fast_eval.json"
fi
if [[ "$MODE" == paper ]]; then
  step paper 3600 env FOCUSTUNE_BUILD_DIR="$BUILD_DIR" FOCUSTUNE_SHARED="$SHARED" tools/bench_redkitchen.sh paper 1
fi
fi

python3 - "$OUT" "$RUN_MODE" $(($(date +%s) - START)) <<'PY' | tee "$OUT/table.md"
import json, os, re, sys
out, mode, total = sys.argv[1], sys.argv[2], int(sys.argv[3])

def read(name):
    try:
        with open(os.path.join(out, name)) as f:
            return f.read()
    except OSError:
        return ""

def load(name):
    try:
        return json.loads(read(name))
    except ValueError:
        return {}

steps = [line.split("\t") for line in read("steps.tsv").splitlines() if line]
device = re.search(r"focustune uses \[\d+\] (.*?) \(", read("devices.log"))
print(f"## tools/gpu_check.sh {mode}: {device.group(1) if device else 'device unknown'}\n")
print("| step | status | seconds |\n| --- | --- | --- |")
for name, status, seconds in steps:
    print(f"| {name} | {status} | {seconds} |")
print(f"| total | | {total} |\n")

sc = re.search(r"(\d+) kernels checked: (\d+) passed, (\d+) failed", read("selfcheck.log"))
tests = re.search(r"(\d+)% tests passed, (\d+) tests failed out of (\d+)", read("tests.log"))
print("| check | result |\n| --- | --- |")
print(f"| selfcheck | {sc.group(2)}/{sc.group(1)} kernels pass |" if sc else "| selfcheck | no result |")
print(f"| GPU test cases | {int(tests.group(3)) - int(tests.group(2))}/{tests.group(3)} pass |" if tests
      else "| GPU test cases | no result |")
print()

# Google Benchmark appends its run options to the name ("/min_time:1.000/real_time").
def case(name):
    return re.sub(r"/(min_time|iterations|real_time|process_time|manual_time).*$", "", name)
runs = {case(b["name"]): b for b in load("benchmarks.json").get("benchmarks", []) if b.get("run_type") == "iteration"}
def ms(b):
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
    return b["real_time"] * scale / b.get("calls", 1)  # the GEMM cases time several calls an iteration
peak = runs.get("fma_peak/focustune", {}).get("GFLOPS", 0) / 1e9
print(f"measured fp32 peak: {peak:.1f} GFLOP/s\n" if peak else "measured fp32 peak: no result\n")
print("| kernel or stage | ms per call | GFLOP/s | of peak |\n| --- | --- | --- | --- |")
for name, b in sorted(runs.items()):
    if name.startswith("fma_peak"):
        continue
    g = b.get("GFLOPS", 0) / 1e9
    share = f"{100 * g / peak:.1f}%" if g and peak else "-"
    label = name.replace("/focustune_fp16", " (fp16)").replace("/focustune", "")
    if "ms_backbone" in b:  # a query: its stages
        label += f": backbone {b['ms_backbone']:.1f} + head {b['ms_head']:.1f} + RANSAC {b['ms_ransac']:.1f} ms"
    print(f"| {label} | {ms(b):.3f} | {f'{g:.1f}' if g else '-'} | {share} |")
print()

m, e = load("fast_map.json"), load("fast_eval.json")
if m or e:
    print("| fast budget (focus, seed 2089) | value |\n| --- | --- |")
    for key, label in [("fill_seconds", "fill s"), ("train_seconds", "training s"), ("iterations", "iterations"),
                       ("median_step_seconds", "median step s"), ("peak_device_bytes", "peak device MiB (map)"),
                       ("peak_host_bytes", "peak host MiB (map)")]:
        if key in m:
            v = m[key] / 2**20 if key.endswith("bytes") else m[key]
            print(f"| {label} | {v:.4g} |")
    for key, label in [("pct_5cm_5deg", "5cm/5deg %"), ("pct_10cm_5deg", "10cm/5deg %"),
                       ("median_translation_cm", "median cm"), ("median_rotation_deg", "median deg"),
                       ("ms_backbone", "query backbone ms"), ("ms_head", "query head ms"),
                       ("ms_ransac", "query RANSAC ms"), ("peak_device_bytes", "peak device MiB (eval)")]:
        if key in e:
            v = e[key] / 2**20 if key.endswith("bytes") else e[key]
            print(f"| {label} | {v:.4g} |")
PY
