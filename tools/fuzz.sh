#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang, ASan + UBSan, in build-fuzz) and runs each
# for the given number of seconds, one after the other, from the seeds tests/fuzz/make_seeds
# writes and the regression inputs. A crash stops the script; the crashing input is left in
# $FUZZ_WORK/crashes/<target>/ (move it to tests/fuzz/regressions/<target>/ once fixed).
#
#   tools/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     (default 60 s, all targets; 0: build only)
#
# FUZZ_NO_BUILD=1 runs what is built; FUZZ_SEED=N fixes libFuzzer's seed (CI's smoke run does).
# FUZZ_BUILD_DIR (build-fuzz), FUZZ_WORK (build-fuzz/work: corpora, crashes, logs), FUZZ_JOBS
# (build parallelism, 2), CLANG (clang, else clang-14) and CLANGXX, FOCUSTUNE_SHARED (../shared: seeds from its COLMAP model,
# NVM files, xfeat.onnx) override the defaults.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
SECONDS_EACH=${1:-60}
shift || true
BUILD=${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}
WORK=${FUZZ_WORK:-$BUILD/work}
SHARED=${FOCUSTUNE_SHARED:-$ROOT/../shared}
CLANG=${CLANG:-$(command -v clang || command -v clang-14 || echo clang)}
# clang++ beside the clang found, with its version suffix: clang-14 -> clang++-14.
if [[ -z "${CLANGXX:-}" ]]; then
  CLANGXX=$CLANG
  if [[ "$CLANG" =~ ^(.*clang)(-[0-9]+)?$ ]]; then CLANGXX="${BASH_REMATCH[1]}++${BASH_REMATCH[2]}"; fi
fi
ALL_TARGETS=(fuzz_map fuzz_checkpoint fuzz_colmap_text fuzz_colmap_binary fuzz_nvm fuzz_onnx fuzz_torch fuzz_pose)
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=("${ALL_TARGETS[@]}")

if [ -z "${FUZZ_NO_BUILD:-}" ]; then
SAN="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
# Optimised (RelWithDebInfo) with debug info, so that crashes have line numbers.
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER="$CLANG" -DCMAKE_CXX_COMPILER="$CLANGXX" \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link $SAN -O1 -g" -DCMAKE_C_FLAGS="$SAN -O1 -g" \
  -DCMAKE_EXE_LINKER_FLAGS="$SAN" \
  -DFOCUSTUNE_FUZZ=ON -DFOCUSTUNE_WERROR=OFF \
  -DFOCUSTUNE_BUILD_TESTS=OFF -DFOCUSTUNE_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$BUILD" -j"${FUZZ_JOBS:-2}" --target fuzz_make_seeds "${TARGETS[@]}"
fi

SEEDS=$WORK/seeds
mkdir -p "$SEEDS"
"$BUILD/tests/fuzz/fuzz_make_seeds" "$SEEDS" "$SHARED"

[ "$SECONDS_EACH" -gt 0 ] || { echo "fuzz.sh: built ${TARGETS[*]}; seeds in $SEEDS"; exit 0; }

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
for t in "${TARGETS[@]}"; do
  corpus=$WORK/corpus/$t
  crashes=$WORK/crashes/$t
  mkdir -p "$corpus" "$crashes"
  dirs=("$corpus")
  # Some targets' seeds come from ../shared (its COLMAP model, NVM files, xfeat.onnx) only.
  if [ -d "$SEEDS/$t" ]; then dirs+=("$SEEDS/$t"); else echo "fuzz.sh: SHARED DATA MISSING: no seeds for $t; it starts from the regression inputs"; fi
  [ -d "$ROOT/tests/fuzz/regressions/$t" ] && dirs+=("$ROOT/tests/fuzz/regressions/$t")
  # Inputs stay small so that mutations hit structure; XFeat's .onnx is 2.7 MB of which the
  # weights are most, so that target gets room for the real file.
  max_len=65536
  [ "$t" = fuzz_onnx ] && max_len=3000000
  echo "== $t: ${SECONDS_EACH}s"
  # -rss_limit_mb: a reader must not take gigabytes for a small file; -timeout: nor seconds.
  "$BUILD/tests/fuzz/$t" -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=2048 -seed="${FUZZ_SEED:-0}" \
    -max_len=$max_len -print_final_stats=1 -artifact_prefix="$crashes/" "${dirs[@]}" 2>&1 |
    grep -v '^#[0-9]*.*\(NEW\|REDUCE\|pulse\)' || { echo "fuzz.sh: $t failed; inputs in $crashes" >&2; exit 1; }
done
echo "fuzz.sh: ${#TARGETS[@]} targets ran ${SECONDS_EACH}s each without a crash"
