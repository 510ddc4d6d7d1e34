// The gemm kernels side by side at the ACE head's shapes, with OpenBLAS in the same run:
//   focustune_tiled       the SharedTiles kernel at its default tiling
//   focustune_sg<TM>x<TN>s<S>  the Subgroup kernel: TM rows per lane, TN columns, S subgroups
//                         per work group
// Shapes: 5120 sampled rows through layers 512 -> 512 and 128 -> 128, in the forms a training step
// uses (forward NT with bias + ReLU, backward data NN, weight gradient TN).
// $FOCUSTUNE_GEMM_VARIANTS="tm,tn,s[,share];..." replaces the default list of Subgroup tilings
// (share 1: GemmTiling::share_b, named with a trailing "b").
#include <cblas.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_common.h"
#include "common/numeric.h"
#include "gpu/stream.h"
#include "nn/ops/gemm.h"
#include "nn/tensor_io.h"

namespace focustune::bench {
namespace {

constexpr int kDispatches = 10;  // per submit, as in bench_gemm.cpp

struct Shape {
  const char* name;
  nn::GemmForm form;
  uint32_t m, n, k;
  bool bias_relu;
};

const Shape kShapes[] = {
    {"nt_5120x512x512", nn::GemmForm::NT, 5120, 512, 512, true},
    {"nn_5120x512x512", nn::GemmForm::NN, 5120, 512, 512, false},
    {"tn_512x512x5120", nn::GemmForm::TN, 512, 512, 5120, false},
    {"nt_5120x128x128", nn::GemmForm::NT, 5120, 128, 128, true},
    {"nn_5120x128x128", nn::GemmForm::NN, 5120, 128, 128, false},
    {"tn_128x128x5120", nn::GemmForm::TN, 128, 128, 5120, false},
};

void run_device(benchmark::State& state, Shape sh, bool subgroup, nn::GemmTiling tiling) {
  gpu::Context& ctx = context();
  const size_t a_n = size_t(sh.m) * sh.k, b_n = size_t(sh.k) * sh.n;
  gpu::Buffer a = nn::upload_floats(ctx, random_vector(a_n, 1), nn::DType::F32, "a");
  gpu::Buffer b = nn::upload_floats(ctx, random_vector(b_n, 2, -0.05f, 0.05f), nn::DType::F32, "b");
  gpu::Buffer bias = nn::upload_floats(ctx, random_vector(sh.n, 3), nn::DType::F32, "bias");
  gpu::Buffer c = ctx.create_buffer(size_t(sh.m) * sh.n * 4, "c");
  nn::GemmArgs g;
  g.form = sh.form;
  g.m = sh.m;
  g.n = sh.n;
  g.k = sh.k;
  g.a = {&a};
  g.b = {&b};
  g.c = {&c};
  if (sh.bias_relu) g.bias = {&bias};
  g.relu = sh.bias_relu;
  if (!subgroup) {
    // The SharedTiles default for products of this size (gemm_default_tiling() may pick Subgroup).
    tiling = nn::GemmTiling{32, 64, 16, 8, 16};
  }
  if (subgroup && !nn::gemm_subgroup_applies(ctx, g)) {
    state.SkipWithError("subgroup kernel not available");
    return;
  }
  gpu::Stream s(ctx);
  nn::gemm(s, g, &tiling);  // pipeline creation outside the timed loop
  s.submit();
  for (auto _ : state) {
    for (int i = 0; i < kDispatches; ++i) nn::gemm(s, g, &tiling);
    s.submit();
  }
  state.counters["GFLOPS"] = flops_counter(double(g.flops()) * kDispatches);
}

void run_openblas(benchmark::State& state, Shape sh) {
  const auto a = random_vector(size_t(sh.m) * sh.k, 1);
  const auto b = random_vector(size_t(sh.k) * sh.n, 2, -0.05f, 0.05f);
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

std::vector<nn::GemmTiling> subgroup_tilings() {
  std::vector<nn::GemmTiling> out;
  const char* e = std::getenv("FOCUSTUNE_GEMM_VARIANTS");
  std::string spec = e ? e : "16,32,1;8,32,1,1";
  size_t pos = 0;
  while (pos < spec.size()) {
    const size_t end = std::min(spec.find(';', pos), spec.size());
    nn::GemmTiling t;
    unsigned share = 0;
    if (std::sscanf(spec.substr(pos, end - pos).c_str(), "%u,%u,%u,%u", &t.tile_m, &t.tile_n, &t.subgroups, &share) >=
        3) {
      t.share_b = share != 0;
      t.kernel = nn::GemmKernel::Subgroup;
      out.push_back(t);
    }
    pos = end + 1;
  }
  return out;
}

const bool kRegistered = [] {
  const auto tilings = subgroup_tilings();
  for (const Shape& sh : kShapes) {
    const std::string base = std::string("gemmv_") + sh.name;
    benchmark::RegisterBenchmark((base + "/openblas").c_str(), run_openblas, sh)->UseRealTime()->MinTime(0.5);
    benchmark::RegisterBenchmark((base + "/focustune_tiled").c_str(), run_device, sh, false, nn::GemmTiling{})
        ->UseRealTime()
        ->MinTime(0.5);
    for (const nn::GemmTiling& t : tilings) {
      const std::string v = "/focustune_sg" + std::to_string(t.tile_m) + "x" + std::to_string(t.tile_n) + "s" +
                            std::to_string(t.subgroups) + (t.share_b ? "b" : "");
      benchmark::RegisterBenchmark((base + v).c_str(), run_device, sh, true, t)->UseRealTime()->MinTime(0.5);
    }
  }
  return true;
}();

}  // namespace
}  // namespace focustune::bench
