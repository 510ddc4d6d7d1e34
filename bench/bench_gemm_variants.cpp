// The gemm kernels side by side at the ACE head's shapes, with OpenBLAS in the same run:
//   focustune_tiled       the SharedTiles kernel at the tiling of products this size
//   focustune_default     whatever gemm() picks for the shape (gemm_default_tiling())
//   focustune_sg<TM>x<TN>s<S>  the Subgroup kernel: TM rows per lane, TN columns, S subgroups
//                         per work group
// Shapes: 5120 sampled rows through layers 512 -> 512 and 128 -> 128, in the forms a training step
// uses (forward NT with bias + ReLU, backward data NN, weight gradient TN).
// $FOCUSTUNE_GEMM_VARIANTS="tm,tn,s[,share];..." replaces the default list of Subgroup tilings
// (share 1: GemmTiling::share_b, named with a trailing "b").
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_gemm_common.h"

namespace focustune::bench {
namespace {

struct Shape {
  const char* name;
  GemmShape shape;
};

const Shape kShapes[] = {
    {"nt_5120x512x512", {nn::GemmForm::NT, 5120, 512, 512, nn::DType::F32, true}},
    {"nn_5120x512x512", {nn::GemmForm::NN, 5120, 512, 512}},
    {"tn_512x512x5120", {nn::GemmForm::TN, 512, 512, 5120}},
    {"nt_5120x128x128", {nn::GemmForm::NT, 5120, 128, 128, nn::DType::F32, true}},
    {"nn_5120x128x128", {nn::GemmForm::NN, 5120, 128, 128}},
    {"tn_128x128x5120", {nn::GemmForm::TN, 128, 128, 5120}},
    // The output layer of the `fast` budget's head (batch 1024, width 128, 4 outputs).
    {"nt_1024x4x128", {nn::GemmForm::NT, 1024, 4, 128, nn::DType::F32, true}},
    {"nn_1024x128x4", {nn::GemmForm::NN, 1024, 128, 4}},
    {"tn_4x128x1024", {nn::GemmForm::TN, 4, 128, 1024}},
};

void run_device(benchmark::State& state, Shape sh, bool subgroup, nn::GemmTiling tiling) {
  gpu::Context& ctx = context();
  const GemmOperands ops(ctx, sh.shape);
  if (!subgroup && tiling.kernel == nn::GemmKernel::Subgroup) {  // the default's marker
    time_gemm(state, ctx, ops.args, nullptr);
    return;
  }
  if (!subgroup) {
    // The SharedTiles default for products of this size (gemm_default_tiling() may pick Subgroup).
    tiling = nn::GemmTiling{32, 64, 16, 8, 16};
  }
  if (subgroup && !nn::gemm_subgroup_applies(ctx, ops.args)) {
    state.SkipWithError("subgroup kernel not available");
    return;
  }
  time_gemm(state, ctx, ops.args, &tiling);
}

void run_openblas(benchmark::State& state, Shape sh) { time_openblas_gemm(state, sh.shape); }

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
    nn::GemmTiling default_marker;
    default_marker.kernel = nn::GemmKernel::Subgroup;
    benchmark::RegisterBenchmark((base + "/focustune_default").c_str(), run_device, sh, false, default_marker)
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
