// conv2d on the device against im2col + OpenBLAS sgemm on the CPU, for the ACE encoder's
// 256 -> 256 3x3 layer at 1/8 of 480x640 and XFeat's second stem layer at full resolution.
#include <cblas.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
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

// $FOCUSTUNE_CONV_TILING="bm,bn,bk,tm,tn" overrides the default tiling (for tuning).
bool env_tiling(nn::Conv2dTiling& t) {
  const char* e = std::getenv("FOCUSTUNE_CONV_TILING");
  return e && std::sscanf(e, "%u,%u,%u,%u,%u", &t.block_m, &t.block_n, &t.block_k, &t.tile_m, &t.tile_n) == 5;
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

const nn::Conv2dArgs kAce = shape(256, 256, 60, 80, 1);
const nn::Conv2dArgs kXfeatStem = shape(4, 8, 480, 640, 2);

nn::Conv2dArgs fp16(nn::Conv2dArgs a) {
  a.dtype = nn::DType::F16;
  return a;
}

BENCHMARK_CAPTURE(conv_device, focustune, kAce)->Name("conv3x3_256x256_60x80/focustune")->UseRealTime()->MinTime(1.0);
BENCHMARK_CAPTURE(conv_device, focustune_f16, fp16(kAce))
    ->Name("conv3x3_256x256_60x80_f16/focustune")
    ->UseRealTime()
    ->MinTime(1.0);
BENCHMARK_CAPTURE(conv_openblas_im2col, openblas_im2col, kAce)
    ->Name("conv3x3_256x256_60x80/openblas_im2col")
    ->UseRealTime()
    ->MinTime(1.0);
BENCHMARK_CAPTURE(conv_device, focustune, kXfeatStem)
    ->Name("conv3x3_4x8_s2_480x640/focustune")
    ->UseRealTime()
    ->MinTime(0.5);
BENCHMARK_CAPTURE(conv_openblas_im2col, openblas_im2col, kXfeatStem)
    ->Name("conv3x3_4x8_s2_480x640/openblas_im2col")
    ->UseRealTime()
    ->MinTime(0.5);

}  // namespace
}  // namespace focustune::bench
