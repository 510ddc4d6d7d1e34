// gemm on the device against OpenBLAS sgemm on the CPU (same transposes, all cores), at the ACE
// head's shapes: 5120 rows of 512 features through 512-wide layers.
//   forward         Y  = X W^T     NT  M=5120 N=512 K=512 (with bias + ReLU on our side)
//   backward data   dX = dY W      NN  M=5120 N=512 K=512
//   weight gradient dW = dY^T X    TN  M=512  N=512 K=5120
#include <cblas.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "bench_common.h"
#include "common/numeric.h"
#include "gpu/stream.h"
#include "nn/ops/gemm.h"
#include "nn/tensor_io.h"

namespace focustune::bench {
namespace {

// Dispatches per submit: the device time of one iteration then outweighs the submit-and-wait
// overhead, as in a training step recorded into one command buffer.
constexpr int kDispatches = 10;

struct Shape {
  nn::GemmForm form;
  uint32_t m, n, k;
  nn::DType a_dtype = nn::DType::F32;
  bool bias_relu = false;
};

// $FOCUSTUNE_GEMM_TILING="bm,bn,bk,tm,tn" overrides the default tiling (for tuning).
bool env_tiling(nn::GemmTiling& t) {
  const char* e = std::getenv("FOCUSTUNE_GEMM_TILING");
  return e && std::sscanf(e, "%u,%u,%u,%u,%u", &t.block_m, &t.block_n, &t.block_k, &t.tile_m, &t.tile_n) == 5;
}

// Elements of A and B as stored: [M,K] or [K,M] hold the same count, likewise B.
size_t a_elems(const Shape& s) { return size_t(s.m) * s.k; }
size_t b_elems(const Shape& s) { return size_t(s.k) * s.n; }

void gemm_device(benchmark::State& state, Shape sh) {
  gpu::Context& ctx = context();
  if (sh.a_dtype == nn::DType::F16 && !ctx.info().storage_16bit) {
    state.SkipWithError("no fp16 storage");
    return;
  }
  nn::GemmTiling tiling;
  const nn::GemmTiling* t = env_tiling(tiling) ? &tiling : nullptr;
  gpu::Buffer a = nn::upload_floats(ctx, random_vector(a_elems(sh), 1), sh.a_dtype, "a");
  gpu::Buffer b = nn::upload_floats(ctx, random_vector(b_elems(sh), 2, -0.05f, 0.05f), nn::DType::F32, "b");
  gpu::Buffer bias = nn::upload_floats(ctx, random_vector(sh.n, 3), nn::DType::F32, "bias");
  gpu::Buffer c = ctx.create_buffer(size_t(sh.m) * sh.n * 4, "c");
  nn::GemmArgs g;
  g.form = sh.form;
  g.m = sh.m;
  g.n = sh.n;
  g.k = sh.k;
  g.a_dtype = sh.a_dtype;
  g.a = {&a};
  g.b = {&b};
  g.c = {&c};
  if (sh.bias_relu) g.bias = {&bias};
  g.relu = sh.bias_relu;
  gpu::Stream s(ctx);
  nn::gemm(s, g, t);  // pipeline creation outside the timed loop
  s.submit();
  for (auto _ : state) {
    for (int i = 0; i < kDispatches; ++i) nn::gemm(s, g, t);
    s.submit();
  }
  state.counters["GFLOPS"] = flops_counter(double(g.flops()) * kDispatches);
}

void gemm_openblas(benchmark::State& state, Shape sh) {
  const auto a = random_vector(a_elems(sh), 1);
  const auto b = random_vector(b_elems(sh), 2, -0.05f, 0.05f);
  std::vector<float> c(size_t(sh.m) * sh.n);
  const bool ta = sh.form == nn::GemmForm::TN, tb = sh.form == nn::GemmForm::NT;
  const int m = sh.m, n = sh.n, k = sh.k;
  for (auto _ : state) {
    cblas_sgemm(CblasRowMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans, m, n, k, 1.0f, a.data(),
                ta ? m : k, b.data(), tb ? k : n, 0.0f, c.data(), n);
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOPS"] = flops_counter(2.0 * m * n * k);
}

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
