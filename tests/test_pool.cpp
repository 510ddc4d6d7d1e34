#include <ostream>

#include "common/error.h"
#include "cpu_reference/pool_resize.h"
#include "gpu_test.h"
#include "nn/ops/pool.h"

namespace focustune::test {

using nn::DType;

namespace {
struct PoolCase {
  uint32_t n, c, h, w, k, s;
};
std::ostream& operator<<(std::ostream& o, const PoolCase& p) {
  return o << p.n << "x" << p.c << "x" << p.h << "x" << p.w << "_k" << p.k << "_s" << p.s;
}
}  // namespace

class PoolTest : public GpuTest {
 protected:
  // Runs avg_pool2d on `x` and returns the output as floats.
  std::vector<float> pool(const std::vector<float>& x, const PoolCase& p, DType in_t, DType out_t) {
    const uint32_t oh = nn::pool_output_size(p.h, p.k, p.s), ow = nn::pool_output_size(p.w, p.k, p.s);
    const size_t n_out = size_t(p.n) * p.c * oh * ow;
    gpu::Buffer gx = upload(x, in_t), gy = ctx().create_buffer(n_out * nn::dtype_bytes(out_t), "y");
    gpu::Stream s(ctx());
    nn::avg_pool2d(s, {&gx}, {&gy}, p.n, p.c, p.h, p.w, p.k, p.s, in_t, out_t);
    s.submit();
    return download(gy, n_out, out_t);
  }
};

TEST_F(PoolTest, OutputSizeFollowsTorch) {
  EXPECT_EQ(nn::pool_output_size(480, 4, 4), 120u);
  EXPECT_EQ(nn::pool_output_size(7, 4, 4), 1u);  // floor((7 - 4) / 4) + 1
  EXPECT_EQ(nn::pool_output_size(9, 4, 4), 2u);
  EXPECT_EQ(nn::pool_output_size(9, 3, 2), 4u);
  EXPECT_EQ(nn::pool_output_size(1, 1, 1), 1u);
}

TEST_F(PoolTest, HandComputed) {
  // x[r][c] = 9 r + c on a 5 x 9 plane; 4x4 windows at stride 4 cover rows 0-3 and columns 0-3,
  // 4-7 (the tail row and column are dropped): means 9 * 1.5 + 1.5 = 15 and 13.5 + 5.5 = 19.
  std::vector<float> x(45);
  for (int i = 0; i < 45; ++i) x[i] = float(i);
  EXPECT_EQ(pool(x, {1, 1, 5, 9, 4, 4}, DType::F32, DType::F32), (std::vector<float>{15.0f, 19.0f}));
  // 2x2 stride 2 on 0..23 as 4 x 6: {0,1,6,7} -> 3.5 and so on.
  std::vector<float> y(24);
  for (int i = 0; i < 24; ++i) y[i] = float(i);
  EXPECT_EQ(pool(y, {1, 1, 4, 6, 2, 2}, DType::F32, DType::F32),
            (std::vector<float>{3.5f, 5.5f, 7.5f, 15.5f, 17.5f, 19.5f}));
}

class PoolShapes : public PoolTest, public ::testing::WithParamInterface<PoolCase> {};

TEST_P(PoolShapes, MatchesReferenceFp32) {
  const PoolCase p = GetParam();
  const auto x = random_vector(size_t(p.n) * p.c * p.h * p.w, 21, -2.0f, 3.0f);
  // fp32 sums of k^2 values against double: a few ulps. Relative, absolute below 1.
  EXPECT_LE(
      max_relative_error(pool(x, p, DType::F32, DType::F32), cpu_reference::avg_pool2d(x, p.n * p.c, p.h, p.w, p.k, p.s)),
      1e-6)
      << p;
}

TEST_P(PoolShapes, MatchesReferenceFp16) {
  skip_without_fp16();
  const PoolCase p = GetParam();
  const auto x = round_to_half(random_vector(size_t(p.n) * p.c * p.h * p.w, 22, -2.0f, 3.0f));
  // The only loss is the final rounding to fp16: half an fp16 ulp, 2^-11 relative.
  const auto want = cpu_reference::avg_pool2d(x, p.n * p.c, p.h, p.w, p.k, p.s);
  EXPECT_LE(max_relative_error(pool(x, p, DType::F16, DType::F16), want), 1e-3) << p;
}

INSTANTIATE_TEST_SUITE_P(OddShapes, PoolShapes,
                         ::testing::Values(PoolCase{1, 1, 1, 1, 1, 1}, PoolCase{1, 1, 7, 9, 4, 4},
                                           PoolCase{2, 3, 13, 17, 3, 2}, PoolCase{1, 1, 127, 129, 4, 4},
                                           PoolCase{2, 5, 31, 33, 2, 3}, PoolCase{1, 1, 480, 640, 4, 4}));

TEST_F(PoolTest, MixedStorageVariants) {
  skip_without_fp16();
  const PoolCase p{2, 2, 29, 35, 4, 4};
  const auto x = round_to_half(random_vector(size_t(p.n) * p.c * p.h * p.w, 23, -2.0f, 3.0f));
  const auto want = cpu_reference::avg_pool2d(x, p.n * p.c, p.h, p.w, p.k, p.s);
  EXPECT_LE(max_relative_error(pool(x, p, DType::F32, DType::F16), want), 1e-3);  // rounded on output
  EXPECT_LE(max_relative_error(pool(x, p, DType::F16, DType::F32), want), 1e-6);  // fp16 input is exact
}

TEST_F(PoolTest, TensorsAtUnalignedOffsets) {
  // Input one half into its buffer, output 3 floats into its own.
  const PoolCase p{1, 3, 17, 19, 4, 4};
  const size_t n_in = 3 * 17 * 19, n_out = 3 * 4 * 4;
  const auto x = round_to_half(random_vector(n_in + 1, 24));
  gpu::Buffer gx = upload(x, DType::F16), gy = ctx().create_buffer((n_out + 3) * 4, "y");
  gpu::Stream s(ctx());
  nn::avg_pool2d(s, {&gx, 2}, {&gy, 12}, p.n, p.c, p.h, p.w, p.k, p.s, DType::F16, DType::F32);
  s.submit();
  const auto all = download(gy, n_out + 3);
  EXPECT_LE(max_relative_error(std::vector<float>(all.begin() + 3, all.end()),
                               cpu_reference::avg_pool2d(std::vector<float>(x.begin() + 1, x.end()), 3, p.h, p.w, p.k, p.s)),
            1e-6);
}

TEST_F(PoolTest, RejectsBadShapes) {
  gpu::Buffer x = ctx().create_buffer(64 * 4, "x"), y = ctx().create_buffer(16 * 4, "y");
  gpu::Stream s(ctx());
  const auto pool = [&](gpu::BufferRange in, gpu::BufferRange out, uint32_t h, uint32_t w, uint32_t k, uint32_t st) {
    nn::avg_pool2d(s, in, out, 1, 1, h, w, k, st, DType::F32, DType::F32);
  };
  EXPECT_THROW(pool({&x}, {&y}, 8, 8, 0, 1), Error);          // no window
  EXPECT_THROW(pool({&x}, {&y}, 8, 8, 2, 0), Error);          // no stride
  EXPECT_THROW(pool({&x}, {&y}, 3, 8, 4, 4), Error);          // window taller than the input
  EXPECT_THROW(pool({&x}, {&y}, 9, 8, 2, 2), Error);          // input needs 72 floats, buffer holds 64
  EXPECT_THROW(pool({&x}, {&y}, 8, 8, 1, 1), Error);          // output needs 64 floats, buffer holds 16
  EXPECT_THROW(pool({&x, 0, 128}, {&y}, 8, 8, 2, 2), Error);  // range shorter than the tensor
  EXPECT_THROW(pool({&x, 256}, {&y}, 8, 8, 2, 2), Error);     // offset past the end
  EXPECT_THROW(pool({}, {&y}, 8, 8, 2, 2), Error);            // no buffer
  EXPECT_THROW(pool({&x, 2}, {&y}, 4, 4, 2, 2), Error);       // offset inside an fp32 element
  try {
    pool({&x}, {&y}, 9, 8, 2, 2);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
  }
  pool({&x}, {&y}, 8, 8, 2, 2);  // the same buffers with a fitting shape are fine
  s.submit();
}

}  // namespace focustune::test
