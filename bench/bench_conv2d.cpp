// conv2d on the device against im2col + OpenBLAS sgemm on the CPU, for every distinct layer shape
// of the XFeat and ACE backbones at a 640x480 frame. The counter "count" is how many times the
// layer occurs in its network, so a forward pass's conv time is sum(count * time) over a
// backbone's rows. The CPU column is the whole process's CPU time (lavapipe's and OpenBLAS's
// worker threads included): on a shared machine it varies far less than wall-clock time, so
// compare kernels by it.
#include <cblas.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.h"
#include "common/numeric.h"
#include "gpu/stream.h"
#include "nn/ops/conv2d.h"
#include "nn/tensor_io.h"

namespace focustune::bench {
namespace {

nn::Conv2dArgs shape(uint32_t cin, uint32_t cout, uint32_t h, uint32_t w, uint32_t stride) {
  nn::Conv2dArgs a;
  a.in_channels = cin;
  a.out_channels = cout;
  a.height = h;
  a.width = w;
  a.stride_h = a.stride_w = stride;
  a.relu = true;
  return a;
}

// $FOCUSTUNE_CONV_TILING overrides the default tiling (for tuning): "bm,bn,bk,tm,tn" for the
// implicit GEMM, "direct,channels,pixels,invocations" for the direct kernel.
bool env_tiling(nn::Conv2dTiling& t) {
  const char* e = std::getenv("FOCUSTUNE_CONV_TILING");
  if (!e) return false;
  if (std::sscanf(e, "direct,%u,%u,%u", &t.direct_channels, &t.direct_pixels, &t.direct_invocations) == 3) {
    t.kernel = nn::Conv2dKernel::Direct;
    return true;
  }
  return std::sscanf(e, "%u,%u,%u,%u,%u", &t.block_m, &t.block_n, &t.block_k, &t.tile_m, &t.tile_n) == 5;
}

void conv_device(benchmark::State& state, nn::Conv2dArgs a) {
  gpu::Context& ctx = context();
  nn::Conv2dTiling tiling;
  const nn::Conv2dTiling* t = env_tiling(tiling) ? &tiling : nullptr;
  const size_t in_n = size_t(a.in_channels) * a.height * a.width;
  const size_t w_n = size_t(a.out_channels) * a.in_channels * a.kernel_h * a.kernel_w;
  const size_t out_n = size_t(a.out_channels) * a.out_height() * a.out_width();
  gpu::Buffer x = nn::upload_floats(ctx, random_vector(in_n, 1), a.dtype, "x");
  gpu::Buffer w = nn::upload_floats(ctx, random_vector(w_n, 2, -0.02f, 0.02f), nn::DType::F32, "w");
  gpu::Buffer b = nn::upload_floats(ctx, random_vector(a.out_channels, 3), nn::DType::F32, "b");
  gpu::Buffer y = ctx.create_buffer(out_n * nn::dtype_bytes(a.dtype), "y");
  a.input = {&x};
  a.weights = {&w};
  a.bias = {&b};
  a.output = {&y};
  gpu::Stream s(ctx);
  nn::conv2d(s, a, t);  // pipeline creation outside the timed loop
  s.submit();
  for (auto _ : state) {
    nn::conv2d(s, a, t);
    s.submit();
  }
  state.counters["GFLOPS"] = flops_counter(double(a.flops()));
}

// The classic CPU formulation: materialise im2col [Cin*k*k][Ho*Wo], one sgemm, then bias + ReLU.
void conv_openblas_im2col(benchmark::State& state, nn::Conv2dArgs a) {
  const int cin = a.in_channels, cout = a.out_channels, h = a.height, w = a.width;
  const int kh = a.kernel_h, kw = a.kernel_w, ho = a.out_height(), wo = a.out_width();
  const int K = cin * kh * kw, P = ho * wo;
  const auto x = random_vector(size_t(cin) * h * w, 1);
  const auto wt = random_vector(size_t(cout) * K, 2, -0.02f, 0.02f);
  const auto bias = random_vector(cout, 3);
  std::vector<float> col(size_t(K) * P), y(size_t(cout) * P);
  for (auto _ : state) {
    for (int ci = 0; ci < cin; ++ci)
      for (int ky = 0; ky < kh; ++ky)
        for (int kx = 0; kx < kw; ++kx) {
          float* row = &col[size_t((ci * kh + ky) * kw + kx) * P];
          for (int oy = 0; oy < ho; ++oy) {
            const int iy = oy * int(a.stride_h) + ky - int(a.pad_h);
            for (int ox = 0; ox < wo; ++ox) {
              const int ix = ox * int(a.stride_w) + kx - int(a.pad_w);
              row[oy * wo + ox] = (iy >= 0 && iy < h && ix >= 0 && ix < w) ? x[(size_t(ci) * h + iy) * w + ix] : 0.0f;
            }
          }
        }
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, cout, P, K, 1.0f, wt.data(), K, col.data(), P, 0.0f,
                y.data(), P);
    for (int co = 0; co < cout; ++co)
      for (int i = 0; i < P; ++i) y[size_t(co) * P + i] = std::max(y[size_t(co) * P + i] + bias[co], 0.0f);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["GFLOPS"] = flops_counter(double(a.flops()));
}

nn::Conv2dArgs pointwise(nn::Conv2dArgs a) {
  a.kernel_h = a.kernel_w = 1;
  a.pad_h = a.pad_w = 0;
  return a;
}

nn::Conv2dArgs fp16(nn::Conv2dArgs a) {
  a.dtype = nn::DType::F16;
  return a;
}

// One case per distinct layer shape of the backbones (docs/backbones.md) at a 640x480 frame;
// `count` is how often the network runs it, for summing a whole forward pass from the table.
struct Layer {
  const char* name;
  nn::Conv2dArgs args;
  int count;
};

const Layer kLayers[] = {
    // XFeat
    {"xfeat_3x3_1x4_480x640", shape(1, 4, 480, 640, 1), 1},
    {"xfeat_3x3_4x8_s2_480x640", shape(4, 8, 480, 640, 2), 1},
    {"xfeat_3x3_8x8_240x320", shape(8, 8, 240, 320, 1), 1},
    {"xfeat_3x3_8x24_s2_240x320", shape(8, 24, 240, 320, 2), 1},
    {"xfeat_1x1_1x24_120x160", pointwise(shape(1, 24, 120, 160, 1)), 1},
    {"xfeat_3x3_24x24_120x160", shape(24, 24, 120, 160, 1), 2},
    {"xfeat_3x3_24x64_s2_120x160", shape(24, 64, 120, 160, 2), 1},
    {"xfeat_3x3_64x64_60x80", shape(64, 64, 60, 80, 1), 3},
    {"xfeat_1x1_64x64_60x80", pointwise(shape(64, 64, 60, 80, 1)), 2},
    {"xfeat_3x3_64x64_s2_60x80", shape(64, 64, 60, 80, 2), 1},
    {"xfeat_3x3_64x64_30x40", shape(64, 64, 30, 40, 1), 2},
    {"xfeat_3x3_64x128_s2_30x40", shape(64, 128, 30, 40, 2), 1},
    {"xfeat_3x3_128x128_15x20", shape(128, 128, 15, 20, 1), 2},
    {"xfeat_1x1_128x64_15x20", pointwise(shape(128, 64, 15, 20, 1)), 1},
    // ACE encoder
    {"ace_3x3_1x32_480x640", shape(1, 32, 480, 640, 1), 1},
    {"ace_3x3_32x64_s2_480x640", shape(32, 64, 480, 640, 2), 1},
    {"ace_3x3_64x128_s2_240x320", shape(64, 128, 240, 320, 2), 1},
    {"ace_3x3_128x256_s2_120x160", shape(128, 256, 120, 160, 2), 1},
    {"ace_3x3_256x256_60x80", shape(256, 256, 60, 80, 1), 2},
    {"ace_1x1_256x256_60x80", pointwise(shape(256, 256, 60, 80, 1)), 1},
    {"ace_3x3_256x512_60x80", shape(256, 512, 60, 80, 1), 1},
    {"ace_1x1_512x512_60x80", pointwise(shape(512, 512, 60, 80, 1)), 1},
    {"ace_3x3_512x512_60x80", shape(512, 512, 60, 80, 1), 1},
    {"ace_1x1_256x512_60x80", pointwise(shape(256, 512, 60, 80, 1)), 1},
};

// Registered at start-up so the case list above is the single place that names the shapes.
const bool kRegistered = [] {
  for (const Layer& l : kLayers) {
    const std::string name = l.name;
    // Big layers take a large fraction of a second per run; one or two runs are enough there.
    const double min_time = l.args.flops() > 4e9 ? 0.5 : 0.3;
    const nn::Conv2dArgs a = l.args;
    const int count = l.count;
    benchmark::RegisterBenchmark((name + "/focustune").c_str(),
                                 [a, count](benchmark::State& st) {
                                   conv_device(st, a);
                                   st.counters["count"] = count;
                                 })
        ->UseRealTime()
      ->MeasureProcessCPUTime()
        ->MinTime(min_time)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((name + "/openblas_im2col").c_str(),
                                 [a, count](benchmark::State& st) {
                                   conv_openblas_im2col(st, a);
                                   st.counters["count"] = count;
                                 })
        ->UseRealTime()
      ->MeasureProcessCPUTime()
        ->MinTime(min_time)
        ->Unit(benchmark::kMillisecond);
  }
  // fp16 storage on the layer issue 2 names.
  benchmark::RegisterBenchmark("ace_3x3_256x256_60x80_f16/focustune", conv_device, fp16(shape(256, 256, 60, 80, 1)))
      ->UseRealTime()
      ->MeasureProcessCPUTime()
      ->MinTime(0.5)
      ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
}  // namespace focustune::bench
