#pragma once
// What bench_gemm.cpp and bench_gemm_variants.cpp share: the operands of one product on the
// device, the timed dispatch loop, and OpenBLAS on the same inputs.
#include <cblas.h>

#include <vector>

#include "bench_common.h"
#include "common/numeric.h"
#include "gpu/stream.h"
#include "nn/ops/gemm.h"
#include "nn/tensor_io.h"

namespace focustune::bench {

// Dispatches per submit: the device time of one iteration then outweighs the submit-and-wait
// overhead, as in a training step recorded into one command buffer.
constexpr int kGemmDispatches = 10;

struct GemmShape {
  nn::GemmForm form;
  uint32_t m, n, k;
  nn::DType a_dtype = nn::DType::F32;
  bool bias_relu = false;  // the forward layer's epilogue (ours only; OpenBLAS has none)
};

// Elements of A and B as stored: [M,K] or [K,M] hold the same count, likewise B.
inline size_t gemm_a_elems(const GemmShape& s) { return size_t(s.m) * s.k; }
inline size_t gemm_b_elems(const GemmShape& s) { return size_t(s.k) * s.n; }

// A in U(-1, 1), B (weights) in U(-0.05, 0.05), on the device; `args` views them. Neither
// copyable nor movable, because `args` points at the buffers.
struct GemmOperands {
  gpu::Buffer a, b, bias, c;
  nn::GemmArgs args;

  GemmOperands(gpu::Context& ctx, const GemmShape& sh)
      : a(nn::upload_floats(ctx, random_vector(gemm_a_elems(sh), 1), sh.a_dtype, "a")),
        b(nn::upload_floats(ctx, random_vector(gemm_b_elems(sh), 2, -0.05f, 0.05f), nn::DType::F32, "b")),
        bias(nn::upload_floats(ctx, random_vector(sh.n, 3), nn::DType::F32, "bias")),
        c(ctx.create_buffer(size_t(sh.m) * sh.n * 4, "c")) {
    args.form = sh.form;
    args.m = sh.m;
    args.n = sh.n;
    args.k = sh.k;
    args.a_dtype = sh.a_dtype;
    args.a = {&a};
    args.b = {&b};
    args.c = {&c};
    if (sh.bias_relu) args.bias = {&bias};
    args.relu = sh.bias_relu;
  }
  GemmOperands(const GemmOperands&) = delete;
  GemmOperands& operator=(const GemmOperands&) = delete;
};

// kGemmDispatches products per submit, the pipeline created before the timed loop.
inline void time_gemm(benchmark::State& state, gpu::Context& ctx, const nn::GemmArgs& g,
                      const nn::GemmTiling* tiling) {
  gpu::Stream s(ctx);
  nn::gemm(s, g, tiling);
  s.submit();
  for (auto _ : state) {
    for (int i = 0; i < kGemmDispatches; ++i) nn::gemm(s, g, tiling);
    s.submit();
  }
  state.counters["GFLOPS"] = flops_counter(double(g.flops()) * kGemmDispatches);
  state.counters["calls"] = kGemmDispatches;  // per iteration: tools/gpu_check.sh reports ms per call
}

// cblas_sgemm with the same transposes and inputs, all cores.
inline void time_openblas_gemm(benchmark::State& state, const GemmShape& sh) {
  const auto a = random_vector(gemm_a_elems(sh), 1);
  const auto b = random_vector(gemm_b_elems(sh), 2, -0.05f, 0.05f);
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

}  // namespace focustune::bench
