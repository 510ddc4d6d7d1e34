// Backbone forward pass on one 640x480 frame: ours on the Vulkan device against PyTorch on the
// CPU of the same machine (tools/reference/bench_backbone.py, Debian's python3-torch, all cores),
// measured in the same run. Rows "backbone_<name>_640x480/focustune[_fp16]" and ".../pytorch";
// the console column is milliseconds per frame, the GFLOPS counter feeds the ratio table.
#include <cmath>
#include <cstdio>
#include <map>
#include <cstdlib>
#include <memory>
#include <string>

#include "backbone/ace_encoder.h"
#include "backbone/xfeat.h"
#include "bench_common.h"
#include "common/numeric.h"
#include "common/shared_data.h"
#include "gpu/stream.h"
#include "io/onnx_model.h"
#include "nn/tensor_io.h"
#include "weights/architecture.h"

namespace focustune::bench {
namespace {

constexpr uint32_t kH = 480, kW = 640;

double conv_flops(const std::vector<weights::ConvLayer>& layers, bool xfeat) {
  // Output sizes follow the strides from a 480x640 input (XFeat's is already a multiple of 32).
  double f = 0;
  uint32_t h = kH, w = kW;
  std::map<std::string, std::pair<uint32_t, uint32_t>> size_after;
  for (const auto& l : layers) {
    if (xfeat && l.name == "skip1") {
      f += 2.0 * l.out_channels() * l.in_channels() * (kH / 4) * (kW / 4);
      continue;
    }
    if (xfeat && l.name == "fusion.0") h = kH / 8, w = kW / 8;
    if (!xfeat && l.name == "res2_skip") {
      f += 2.0 * l.out_channels() * l.in_channels() * h * w;
      continue;
    }
    h = (h + 2 * l.pad - uint32_t(l.kernel())) / l.stride + 1;
    w = (w + 2 * l.pad - uint32_t(l.kernel())) / l.stride + 1;
    f += 2.0 * l.out_channels() * l.in_channels() * l.kernel() * l.kernel() * h * w;
  }
  return f;
}

std::vector<weights::ConvLayer> random_ace_layers() {
  std::vector<weights::ConvLayer> layers;
  uint32_t seed = 1;
  for (const auto& s : weights::ace_encoder_layer_specs()) {
    weights::ConvLayer l;
    l.name = s.name;
    l.weight.shape = {s.out_channels, s.in_channels, s.kernel, s.kernel};
    const float scale = std::sqrt(6.0f / float(s.in_channels * s.kernel * s.kernel));
    l.weight.data = random_vector(size_t(l.weight.numel()), seed++, -scale, scale);
    l.bias.shape = {s.out_channels};
    l.bias.data.assign(size_t(s.out_channels), 0.0f);
    l.stride = s.stride;
    l.pad = s.kernel / 2;
    l.relu = s.relu;
    layers.push_back(std::move(l));
  }
  return layers;
}

std::string xfeat_weights() {
  try {
    return find_shared_file("weights/xfeat/xfeat.onnx");
  } catch (const Error&) {
    return "";
  }
}

void run_ours(benchmark::State& state, backbone::Backbone& net, double flops) {
  gpu::Context& ctx = context();
  gpu::Buffer gray = nn::upload_floats(ctx, random_vector(size_t(kH) * kW, 5, 0.0f, 1.0f), nn::DType::F32, "gray");
  const auto fs = net.feature_size(kH, kW);
  gpu::Buffer out =
      ctx.create_buffer(size_t(net.channels()) * fs.height * fs.width * nn::dtype_bytes(net.feature_dtype()), "features");
  gpu::Stream s(ctx);
  net.forward(s, {&gray}, kH, kW, {&out});  // pipelines and activation buffers outside the timing
  s.submit();
  for (auto _ : state) {
    net.forward(s, {&gray}, kH, kW, {&out});
    s.submit();
  }
  state.counters["GFLOPS"] = flops_counter(flops);
}

void xfeat_ours(benchmark::State& state, nn::DType dtype) {
  const std::string w = xfeat_weights();
  if (w.empty()) return state.SkipWithError("xfeat.onnx not found (set FOCUSTUNE_SHARED)");
  if (dtype == nn::DType::F16 && !context().info().storage_16bit) return state.SkipWithError("no 16-bit storage");
  const weights::XFeatWeights weights = io::load_xfeat_onnx(w);
  auto net = backbone::create_xfeat(context(), weights, dtype);
  run_ours(state, *net, conv_flops(weights.layers, true));
}

void ace_ours(benchmark::State& state, nn::DType dtype) {
  if (dtype == nn::DType::F16 && !context().info().storage_16bit) return state.SkipWithError("no 16-bit storage");
  const auto layers = random_ace_layers();
  auto net = backbone::create_ace_encoder(context(), layers, dtype);
  run_ours(state, *net, conv_flops(layers, false));
}

// One timed run of the PyTorch script; its mean over `iters` frames becomes the iteration time.
void pytorch(benchmark::State& state, const std::string& backbone, double flops) {
  std::string weights = "random";
  if (backbone == "xfeat") {
    weights = xfeat_weights();
    if (weights.empty()) return state.SkipWithError("xfeat.onnx not found (set FOCUSTUNE_SHARED)");
  }
  const std::string cmd = std::string("/usr/bin/python3 ") + FOCUSTUNE_SOURCE_DIR +
                          "/tools/reference/bench_backbone.py --backbone " + backbone + " --weights '" + weights +
                          "' --iters " + (backbone == "ace" ? "3" : "20") + " 2>&1";
  for (auto _ : state) {
    FILE* p = popen(cmd.c_str(), "r");
    char line[512] = {0};
    const bool got = p && std::fgets(line, sizeof line, p);
    const int rc = p ? pclose(p) : -1;
    char name[64];
    double ms = 0;
    if (!got || rc != 0 || std::sscanf(line, "%63s %lf", name, &ms) != 2)
      return state.SkipWithError(("PyTorch reference failed (needs Debian's python3-torch): " + std::string(line)).c_str());
    state.SetIterationTime(ms / 1000.0);
  }
  state.counters["GFLOPS"] = flops_counter(flops);
}

double xfeat_flops() {
  const std::string w = xfeat_weights();
  return w.empty() ? 0.0 : conv_flops(io::load_xfeat_onnx(w).layers, true);
}

const bool registered = [] {
  using benchmark::kMillisecond;
  benchmark::RegisterBenchmark("backbone_xfeat_640x480/focustune", xfeat_ours, nn::DType::F32)->Unit(kMillisecond)->UseRealTime()->MinTime(2.0);
  benchmark::RegisterBenchmark("backbone_xfeat_640x480/focustune_fp16", xfeat_ours, nn::DType::F16)->Unit(kMillisecond)->UseRealTime()->MinTime(2.0);
  benchmark::RegisterBenchmark("backbone_xfeat_640x480/pytorch", pytorch, std::string("xfeat"), xfeat_flops())
      ->Unit(kMillisecond)->UseManualTime()->Iterations(1);
  const double ace = conv_flops(random_ace_layers(), false);
  benchmark::RegisterBenchmark("backbone_ace_640x480/focustune", ace_ours, nn::DType::F32)->Unit(kMillisecond)->UseRealTime()->MinTime(2.0);
  benchmark::RegisterBenchmark("backbone_ace_640x480/focustune_fp16", ace_ours, nn::DType::F16)->Unit(kMillisecond)->UseRealTime()->MinTime(2.0);
  benchmark::RegisterBenchmark("backbone_ace_640x480/pytorch", pytorch, std::string("ace"), ace)
      ->Unit(kMillisecond)->UseManualTime()->Iterations(1);
  return true;
}();

}  // namespace
}  // namespace focustune::bench
