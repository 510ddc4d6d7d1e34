// gemm on the device against OpenBLAS sgemm on the CPU (same transposes, all cores), at the ACE
// head's shapes: 5120 rows of 512 features through 512-wide layers.
//   forward         Y  = X W^T     NT  M=5120 N=512 K=512 (with bias + ReLU on our side)
//   backward data   dX = dY W      NN  M=5120 N=512 K=512
//   weight gradient dW = dY^T X    TN  M=512  N=512 K=5120
#include <cstdio>
#include <cstdlib>

#include "bench_gemm_common.h"

namespace focustune::bench {
namespace {

using Shape = GemmShape;

// $FOCUSTUNE_GEMM_TILING="bm,bn,bk,tm,tn" overrides the default tiling (for tuning).
bool env_tiling(nn::GemmTiling& t) {
  const char* e = std::getenv("FOCUSTUNE_GEMM_TILING");
  return e && std::sscanf(e, "%u,%u,%u,%u,%u", &t.block_m, &t.block_n, &t.block_k, &t.tile_m, &t.tile_n) == 5;
}

void gemm_device(benchmark::State& state, Shape sh) {
  gpu::Context& ctx = context();
  if (sh.a_dtype == nn::DType::F16 && !ctx.info().storage_16bit) {
    state.SkipWithError("no fp16 storage");
    return;
  }
  nn::GemmTiling tiling;
  const GemmOperands ops(ctx, sh);
  time_gemm(state, ctx, ops.args, env_tiling(tiling) ? &tiling : nullptr);
}

void gemm_openblas(benchmark::State& state, Shape sh) { time_openblas_gemm(state, sh); }

const Shape kForward{nn::GemmForm::NT, 5120, 512, 512, nn::DType::F32, true};
const Shape kForwardF16{nn::GemmForm::NT, 5120, 512, 512, nn::DType::F16, true};
const Shape kBackData{nn::GemmForm::NN, 5120, 512, 512};
const Shape kWeightGrad{nn::GemmForm::TN, 512, 512, 5120};

BENCHMARK_CAPTURE(gemm_device, nt, kForward)->Name("gemm_nt_5120x512x512/focustune")->UseRealTime()->MinTime(1.0);
BENCHMARK_CAPTURE(gemm_openblas, nt, kForward)->Name("gemm_nt_5120x512x512/openblas")->UseRealTime()->MinTime(1.0);
BENCHMARK_CAPTURE(gemm_device, nt_f16, kForwardF16)
    ->Name("gemm_nt_f16a_5120x512x512/focustune")
    ->UseRealTime()
    ->MinTime(1.0);
BENCHMARK_CAPTURE(gemm_openblas, nt_f16, kForward)
    ->Name("gemm_nt_f16a_5120x512x512/openblas")
    ->UseRealTime()
    ->MinTime(1.0);
BENCHMARK_CAPTURE(gemm_device, nn, kBackData)->Name("gemm_nn_5120x512x512/focustune")->UseRealTime()->MinTime(1.0);
BENCHMARK_CAPTURE(gemm_openblas, nn, kBackData)->Name("gemm_nn_5120x512x512/openblas")->UseRealTime()->MinTime(1.0);
BENCHMARK_CAPTURE(gemm_device, tn, kWeightGrad)->Name("gemm_tn_5120x512x512/focustune")->UseRealTime()->MinTime(1.0);
BENCHMARK_CAPTURE(gemm_openblas, tn, kWeightGrad)->Name("gemm_tn_5120x512x512/openblas")->UseRealTime()->MinTime(1.0);

}  // namespace
}  // namespace focustune::bench
