#include <cmath>
#include <ostream>
#include <string>

#include "common/error.h"
#include "cpu_reference/conv2d.h"
#include "gpu_test.h"
#include "nn/ops/conv2d.h"
#include "selfcheck/checks.h"

// Tolerances, as max |got - want| / max(|want|, 1) (numeric.h's max_relative_error, floor 1):
// - fp32: 1e-5. Weights follow PyTorch's init U(+-1/sqrt(fan_in)) and inputs U(-1, 1), so outputs
//   are O(1) and fp32 accumulation over K <= 2304 terms stays near 1e-6.
// - fp16 storage: the reference runs on the fp16-rounded inputs, so the only differences are the
//   final rounding of the output to fp16 (half an ulp, 2^-11 relative) and fp32 accumulation:
//   2e-3.
namespace focustune::test {

using nn::DType;

namespace {

constexpr double kTolF32 = 1e-5;
constexpr double kTolF16 = 2e-3;

struct Case {
  uint32_t batch, cin, h, w, cout, kh, kw, sh, sw, ph, pw;
  bool relu;
  DType dtype;
};

std::ostream& operator<<(std::ostream& os, const Case& c) {
  return os << "N" << c.batch << " Cin" << c.cin << " " << c.h << "x" << c.w << " Cout" << c.cout << " k" << c.kh
            << "x" << c.kw << " s" << c.sh << "," << c.sw << " p" << c.ph << "," << c.pw << (c.relu ? " relu" : "")
            << " " << nn::dtype_suffix(c.dtype);
}

cpu_reference::Conv2dShape ref_shape(const Case& c) {
  return {c.batch, c.cin, c.h, c.w, c.cout, c.kh, c.kw, c.sh, c.sw, c.ph, c.pw};
}

class Conv2dFixture : public GpuTest {
 protected:
  // Runs one case on the GPU (with `tiling`, or the default when null) and returns the error
  // against the reference.
  double run(const Case& c, const nn::Conv2dTiling* tiling = nullptr, bool with_bias = true, uint32_t seed = 1) {
    const cpu_reference::Conv2dShape shape = ref_shape(c);
    const float bound = 1.0f / std::sqrt(float(c.cin * c.kh * c.kw));
    auto x = random_vector(size_t(c.batch) * c.cin * c.h * c.w, seed);
    if (c.dtype == DType::F16) x = round_to_half(x);
    const auto w = random_vector(size_t(c.cout) * c.cin * c.kh * c.kw, seed + 1, -bound, bound);
    const auto b = with_bias ? random_vector(c.cout, seed + 2, -bound, bound) : std::vector<float>{};
    auto want = cpu_reference::conv2d(shape, x, w, b, c.relu);
    if (c.dtype == DType::F16) want = round_to_half(want);

    gpu::Buffer gx = upload(x, c.dtype), gw = upload(w);
    gpu::Buffer gb = with_bias ? upload(b) : gpu::Buffer{};
    gpu::Buffer gy = ctx().create_buffer(want.size() * nn::dtype_bytes(c.dtype), "y");
    nn::Conv2dArgs a = args(c);
    a.input = {&gx};
    a.weights = {&gw};
    if (with_bias) a.bias = {&gb};
    a.output = {&gy};
    gpu::Stream s(ctx());
    nn::conv2d(s, a, tiling);
    s.submit();
    return max_relative_error(download(gy, want.size(), c.dtype), want, 1.0);
  }

  static nn::Conv2dArgs args(const Case& c) {
    nn::Conv2dArgs a;
    a.batch = c.batch;
    a.in_channels = c.cin;
    a.height = c.h;
    a.width = c.w;
    a.out_channels = c.cout;
    a.kernel_h = c.kh;
    a.kernel_w = c.kw;
    a.stride_h = c.sh;
    a.stride_w = c.sw;
    a.pad_h = c.ph;
    a.pad_w = c.pw;
    a.relu = c.relu;
    a.dtype = c.dtype;
    return a;
  }

  double tolerance(const Case& c) const { return c.dtype == DType::F16 ? kTolF16 : kTolF32; }
};

class Conv2dTest : public Conv2dFixture, public ::testing::WithParamInterface<Case> {};

TEST_P(Conv2dTest, MatchesReference) {
  const Case c = GetParam();
  if (c.dtype == DType::F16) skip_without_fp16();
  EXPECT_LE(run(c), tolerance(c)) << c;
}

// Every case again through each kernel, whatever the default picks for its shape.
nn::Conv2dTiling direct(uint32_t channels, uint32_t pixels, uint32_t invocations) {
  nn::Conv2dTiling t;
  t.kernel = nn::Conv2dKernel::Direct;
  t.direct_channels = channels;
  t.direct_pixels = pixels;
  t.direct_invocations = invocations;
  return t;
}

TEST_P(Conv2dTest, DirectKernelMatchesReference) {
  const Case c = GetParam();
  if (c.dtype == DType::F16) skip_without_fp16();
  // Channel blocks that do and do not divide Cout, pixel counts that leave tails.
  const nn::Conv2dTiling t = direct(5, 3, 16);
  EXPECT_LE(run(c, &t), tolerance(c)) << c;
}

TEST_P(Conv2dTest, GemmKernelMatchesReference) {
  const Case c = GetParam();
  if (c.dtype == DType::F16) skip_without_fp16();
  const nn::Conv2dTiling t{32, 64, 16, 8, 8};
  EXPECT_LE(run(c, &t), tolerance(c)) << c;
}

const DType F32 = DType::F32, F16 = DType::F16;

// Odd channel counts and sizes so every tile has tails in Cout, Cin*k*k and pixels.
INSTANTIATE_TEST_SUITE_P(
    OddShapes, Conv2dTest,
    ::testing::Values(
        // 3x3, stride 1 and 2, pad 1 and 0, fp32
        Case{1, 3, 7, 9, 5, 3, 3, 1, 1, 1, 1, true, F32}, Case{1, 13, 13, 17, 24, 3, 3, 2, 2, 1, 1, false, F32},
        Case{1, 13, 31, 33, 65, 3, 3, 1, 1, 0, 0, false, F32}, Case{1, 64, 31, 33, 5, 3, 3, 2, 2, 0, 0, true, F32},
        Case{1, 64, 13, 17, 65, 3, 3, 1, 1, 1, 1, true, F32},
        // 1x1, stride 1 and 2
        Case{1, 64, 13, 17, 65, 1, 1, 1, 1, 0, 0, true, F32}, Case{1, 13, 31, 33, 24, 1, 1, 2, 2, 0, 0, false, F32},
        Case{1, 3, 7, 9, 5, 1, 1, 1, 1, 0, 0, false, F32},
        // the few-channel XFeat stem: 1 -> 4, 4 -> 8 s2, 8 -> 24 s2
        Case{1, 1, 33, 31, 4, 3, 3, 1, 1, 1, 1, true, F32}, Case{1, 4, 33, 31, 8, 3, 3, 2, 2, 1, 1, true, F32},
        Case{1, 8, 17, 16, 24, 3, 3, 2, 2, 1, 1, true, F32},
        // general kernel, stride and padding per axis
        Case{1, 5, 11, 14, 7, 2, 3, 1, 2, 0, 1, false, F32}, Case{1, 6, 9, 10, 9, 3, 3, 1, 1, 2, 2, true, F32},
        // fp16 storage
        Case{1, 13, 31, 33, 65, 3, 3, 1, 1, 1, 1, true, F16}, Case{1, 3, 13, 17, 24, 3, 3, 2, 2, 1, 1, false, F16},
        Case{1, 64, 7, 9, 5, 1, 1, 1, 1, 0, 0, true, F16}, Case{1, 1, 33, 31, 4, 3, 3, 2, 2, 0, 0, false, F16},
        // batch 2
        Case{2, 13, 13, 17, 24, 3, 3, 1, 1, 1, 1, true, F32}, Case{2, 13, 13, 17, 65, 3, 3, 2, 2, 1, 1, false, F16}));

TEST_F(Conv2dFixture, EveryTilingMatchesReference) {
  // Tilings the default selection does not necessarily use, including ones with a single row of
  // invocations (TY = 1), a non-power-of-two K step and more invocations than pixels per step.
  const nn::Conv2dTiling tilings[] = {{64, 64, 16, 4, 4}, {64, 64, 16, 8, 4}, {32, 64, 16, 4, 4}, {8, 128, 8, 8, 4},
                                      {16, 32, 9, 4, 4},  {4, 64, 4, 4, 8},   {8, 8, 32, 4, 4},  {64, 64, 16, 16, 16},
                                      {32, 64, 16, 8, 8},  {128, 128, 8, 16, 16}};
  const Case c{1, 13, 13, 17, 65, 3, 3, 1, 1, 1, 1, true, F32};
  for (const auto& t : tilings) {
    if (t.invocations() > ctx().info().max_workgroup_invocations || t.shared_bytes() > ctx().info().max_shared_memory)
      continue;
    EXPECT_LE(run(c, &t), kTolF32) << "tiling " << t.block_m << "x" << t.block_n << "x" << t.block_k << " / "
                                   << t.tile_m << "x" << t.tile_n;
  }
}

TEST_F(Conv2dFixture, EveryDirectTilingMatchesReference) {
  // The default selection's shapes (32 x 16 x 64, 24 x 16 x 8) and small odd ones, including a
  // single invocation per group and more invocations than pixels.
  const nn::Conv2dTiling tilings[] = {direct(32, 16, 64), direct(24, 16, 8), direct(1, 1, 1), direct(7, 5, 32),
                                      direct(8, 16, 128), direct(32, 8, 4)};
  // Cin 13 reads the weights one per texel (K = 117); Cin 16 (K = 144) a quad of k per texel,
  // whose quads straddle input channels and kernel rows.
  for (DType t : {F32, F16}) {
    if (t == F16 && !ctx().info().storage_16bit) continue;
    for (uint32_t cin : {13u, 16u}) {
      const Case c{1, cin, 13, 17, 65, 3, 3, 2, 1, 1, 1, true, t};
      for (const auto& tiling : tilings) {
        if (tiling.invocations() > ctx().info().max_workgroup_invocations) continue;
        EXPECT_LE(run(c, &tiling), tolerance(c)) << c << " direct " << tiling.direct_channels << "x"
                                                 << tiling.direct_pixels << "x" << tiling.direct_invocations;
      }
    }
  }
}

TEST_F(Conv2dFixture, DefaultPicksDirectForFewChannels) {
  nn::Conv2dArgs a = args({1, 8, 240, 320, 24, 3, 3, 2, 2, 1, 1, true, F32});
  nn::Conv2dTiling t = nn::conv2d_default_tiling(ctx(), a);
  EXPECT_EQ(t.kernel, nn::Conv2dKernel::Direct);
  EXPECT_EQ(t.direct_channels, 24u);
  EXPECT_EQ(nn::conv2d_kernel_name(ctx(), a), "conv2d_direct_f32");
  // A wide layer: the direct kernel on CPU drivers (32 channels x 8 pixels per invocation), the
  // GEMM's shared tiles elsewhere.
  a = args({1, 256, 60, 80, 256, 3, 3, 1, 1, 1, 1, true, F16});
  t = nn::conv2d_default_tiling(ctx(), a);
  if (ctx().info().type == VK_PHYSICAL_DEVICE_TYPE_CPU) {
    EXPECT_EQ(t.kernel, nn::Conv2dKernel::Direct);
    EXPECT_EQ(t.direct_channels, 32u);
    EXPECT_EQ(t.direct_pixels, 8u);
    EXPECT_EQ(nn::conv2d_kernel_name(ctx(), a), "conv2d_direct_f16");
  } else {
    EXPECT_EQ(t.kernel, nn::Conv2dKernel::Gemm);
    EXPECT_EQ(nn::conv2d_kernel_name(ctx(), a), "conv2d_gemm_f16");
  }
}

// Kernel size, stride and padding are push constants of the direct kernel: every layer shape
// with the same register tile runs one pipeline (lavapipe compiles each pipeline at its first
// dispatch, about 2 s for a wide tile), and each still matches the reference, non-square kernels,
// unequal strides and a K (Cin * KH * KW) whose quads straddle rows of taps included.
TEST_F(Conv2dFixture, KernelShapesShareOneDirectPipeline) {
  // A tile no default picks, so that this test's pipeline is its own.
  nn::Conv2dTiling tiling;
  tiling.kernel = nn::Conv2dKernel::Direct;
  tiling.direct_channels = 12;
  tiling.direct_pixels = 3;
  tiling.direct_invocations = 16;
  const auto direct_pipelines = [&] {
    size_t n = 0;
    for (const gpu::Pipeline* p : ctx().pipelines().created()) n += p->name == "conv2d_direct_f32";
    return n;
  };
  const size_t before = direct_pipelines();
  const Case cases[] = {
      {1, 8, 13, 17, 24, 3, 3, 1, 1, 1, 1, true, DType::F32},   // K = 72: quads within the taps
      {1, 8, 13, 17, 24, 3, 3, 2, 2, 1, 1, false, DType::F32},  // stride 2
      {1, 8, 13, 17, 24, 1, 1, 1, 1, 0, 0, true, DType::F32},   // 1x1
      {2, 4, 11, 9, 24, 5, 3, 2, 1, 2, 1, true, DType::F32},    // 5x3, strides 2 and 1, K = 60
      {1, 12, 7, 10, 24, 1, 3, 1, 2, 0, 1, false, DType::F32},  // 1x3, K = 36
  };
  for (const Case& c : cases) EXPECT_LE(run(c, &tiling), kTolF32) << c;
  EXPECT_EQ(direct_pipelines() - before, 1u) << "one variant for every kernel shape and stride";
}

TEST_F(Conv2dFixture, SelfCheckPasses) {
  selfcheck::Results results;
  selfcheck::check_conv2d(ctx(), results);
  ASSERT_GE(results.size(), 7u);
  bool direct = false, gemm = false;
  for (const auto& r : results) {
    EXPECT_TRUE(r.passed) << r.kernel << " " << r.shape << ": error " << r.error << " > " << r.tolerance;
    direct |= r.kernel.rfind("conv2d_direct_", 0) == 0;
    gemm |= r.kernel.rfind("conv2d_gemm_", 0) == 0;
  }
  // On a CPU driver every layer takes the direct kernel (conv2d_default_tiling).
  const bool cpu = ctx().info().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
  EXPECT_TRUE(direct && (gemm || cpu)) << "the self-check reaches the kernels conv2d() picks";
}

TEST_F(Conv2dFixture, WithoutBias) {
  EXPECT_LE(run({1, 13, 13, 17, 24, 3, 3, 1, 1, 1, 1, false, F32}, nullptr, false), kTolF32);
  const nn::Conv2dTiling gemm{32, 64, 16, 8, 8};
  EXPECT_LE(run({1, 13, 13, 17, 24, 3, 3, 1, 1, 1, 1, false, F32}, &gemm, false), kTolF32);
}

TEST_F(Conv2dFixture, MediumRealisticShape) {
  // XFeat block 3/4 size at 480x640 input: 64 -> 64, 3x3, at 1/8 resolution.
  EXPECT_LE(run({1, 64, 60, 80, 64, 3, 3, 1, 1, 1, 1, true, F32}), kTolF32);
}

TEST_F(Conv2dFixture, RangesAtOffsets) {
  // Tensors living inside larger buffers, as a network's activation arena holds them.
  const Case c{1, 5, 9, 11, 7, 3, 3, 1, 1, 1, 1, false, F32};
  const auto shape = ref_shape(c);
  const auto x = random_vector(5 * 9 * 11, 7), w = random_vector(7 * 5 * 9, 8, -0.15f, 0.15f),
             b = random_vector(7, 9);
  const auto want = cpu_reference::conv2d(shape, x, w, b, false);
  const VkDeviceSize off = 1024;  // a multiple of every minStorageBufferOffsetAlignment
  std::vector<float> arena(off / 4, 0.0f);
  arena.insert(arena.end(), x.begin(), x.end());
  arena.resize(arena.size() + 100, 0.0f);
  gpu::Buffer gx = upload(arena), gw = upload(w), gb = upload(b);
  gpu::Buffer gy = ctx().create_buffer(off + want.size() * 4 + 64, "y arena");
  nn::Conv2dArgs a = args(c);
  a.input = {&gx, off, x.size() * 4};
  a.weights = {&gw};
  a.bias = {&gb};
  a.output = {&gy, off};
  gpu::Stream s(ctx());
  nn::conv2d(s, a);
  s.submit();
  std::vector<float> got_all = download(gy, off / 4 + want.size());
  std::vector<float> got(got_all.begin() + off / 4, got_all.end());
  EXPECT_LE(max_relative_error(got, want, 1.0), kTolF32);
}

TEST_F(Conv2dFixture, RejectsBadShapes) {
  const Case c{1, 4, 8, 8, 6, 3, 3, 1, 1, 1, 1, false, F32};
  gpu::Buffer gx = ctx().create_buffer(4 * 8 * 8 * 4, "x"), gw = ctx().create_buffer(6 * 4 * 9 * 4, "w");
  gpu::Buffer gb = ctx().create_buffer(6 * 4, "b"), gy = ctx().create_buffer(6 * 8 * 8 * 4, "y");
  const auto good = [&] {
    nn::Conv2dArgs a = args(c);
    a.input = {&gx};
    a.weights = {&gw};
    a.bias = {&gb};
    a.output = {&gy};
    return a;
  };
  const auto expect_invalid = [&](nn::Conv2dArgs a, const char* what) {
    gpu::Stream s(ctx());
    try {
      nn::conv2d(s, a);
      ADD_FAILURE() << what << ": accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::InvalidArgument) << what << ": " << e.what();
    }
  };
  {
    gpu::Stream s(ctx());
    EXPECT_NO_THROW(nn::conv2d(s, good()));
    s.submit();
  }
  nn::Conv2dArgs a = good();
  a.in_channels = 5;  // input and weights now too small
  expect_invalid(a, "Cin larger than the buffers");
  a = good();
  a.out_channels = 7;
  expect_invalid(a, "Cout larger than weights, bias and output");
  a = good();
  a.stride_h = a.stride_w = 1;
  a.pad_h = a.pad_w = 2;  // 10x10 output does not fit y
  expect_invalid(a, "output larger than its buffer");
  a = good();
  a.in_channels = 0;
  expect_invalid(a, "empty input");
  a = good();
  a.kernel_h = a.kernel_w = 11;
  a.pad_h = a.pad_w = 1;
  expect_invalid(a, "kernel larger than the padded input");
  a = good();
  a.stride_w = 0;
  expect_invalid(a, "zero stride");
  a = good();
  a.output = {&gx};
  a.out_channels = 4;
  a.weights = {&gw, 0, 4 * 4 * 9 * 4};
  expect_invalid(a, "output aliasing the input");
  a = good();
  a.weights = {};
  expect_invalid(a, "missing weights");
  a = good();
  a.bias = {&gb, 0, 5 * 4};
  expect_invalid(a, "short bias range");
}

}  // namespace
}  // namespace focustune::test
