#include <ostream>

#include "common/error.h"
#include "cpu_reference/normalize_reduce.h"
#include "gpu_test.h"
#include "nn/ops/normalize.h"

namespace focustune::test {

using nn::DType;

namespace {
struct NormCase {
  uint32_t n, c, h, w;
  float offset;  // added to U(-1, 1) data: a large mean against the spread
};
std::ostream& operator<<(std::ostream& o, const NormCase& p) {
  return o << p.n << "x" << p.c << "x" << p.h << "x" << p.w << "_offset" << p.offset;
}
std::vector<float> data(const NormCase& p, uint32_t seed) {
  return random_vector(size_t(p.n) * p.c * p.h * p.w, seed, p.offset - 1.0f, p.offset + 1.0f);
}
}  // namespace

class NormalizeTest : public GpuTest {
 protected:
  std::vector<float> norm(const std::vector<float>& x, const NormCase& p, DType in_t, DType out_t) {
    const size_t n = x.size();
    gpu::Buffer gx = upload(x, in_t), gy = ctx().create_buffer(n * nn::dtype_bytes(out_t), "y");
    gpu::Buffer scratch =
        ctx().create_buffer(nn::instance_norm_scratch_bytes(ctx(), p.n * p.c, p.h * p.w), "norm scratch");
    gpu::Stream s(ctx());
    nn::instance_norm(s, {&gx}, {&gy}, {&scratch}, p.n, p.c, p.h, p.w, in_t, out_t);
    s.submit();
    return download(gy, n, out_t);
  }
  std::vector<float> want(const std::vector<float>& x, const NormCase& p) {
    return cpu_reference::instance_norm(x, p.n * p.c, p.h * p.w, 1e-5);
  }
};

class NormalizeShapes : public NormalizeTest, public ::testing::WithParamInterface<NormCase> {};

TEST_P(NormalizeShapes, MatchesReferenceFp32) {
  const NormCase p = GetParam();
  const auto x = data(p, 41);
  // Outputs are O(1) standardised values: 1e-5 relative, absolute below 1 (measured: 1e-7 to
  // 5e-7). The fp32 mean's error is a few ulps of the mean, amplified by 1 / std (~1.7): an
  // offset of 10 stays near 5e-7, one of 100 would reach 1e-5.
  EXPECT_LE(max_relative_error(norm(x, p, DType::F32, DType::F32), want(x, p)), 1e-5) << p;
}

TEST_P(NormalizeShapes, MatchesReferenceFp16) {
  skip_without_fp16();
  const NormCase p = GetParam();
  const auto x = round_to_half(data(p, 42));
  // fp16 output rounding dominates: 2^-11 relative.
  EXPECT_LE(max_relative_error(norm(x, p, DType::F16, DType::F16), want(x, p)), 1e-3) << p;
}

INSTANTIATE_TEST_SUITE_P(OddShapes, NormalizeShapes,
                         ::testing::Values(NormCase{1, 1, 1, 1, 0}, NormCase{1, 1, 7, 9, 0}, NormCase{2, 3, 13, 17, 0},
                                           NormCase{1, 1, 127, 129, 0}, NormCase{1, 1, 480, 640, 0},
                                           NormCase{1, 1, 480, 640, 10}, NormCase{3, 1, 45, 47, 0}));

TEST_F(NormalizeTest, ThreePassPlane) {
  // 2049 x 2100 > (16 * 128)^2 values: the partial moments need two merge passes on a device with
  // 128-invocation groups.
  const NormCase p{1, 1, 2049, 2100, 0};
  const auto x = data(p, 43);
  EXPECT_LE(max_relative_error(norm(x, p, DType::F32, DType::F32), want(x, p)), 1e-5);
}

TEST_F(NormalizeTest, ConstantPlaneGivesZeros) {
  // var = 0: (x - mean) / sqrt(eps) = 0 exactly when the mean is exact.
  const NormCase p{1, 2, 31, 37, 0};
  const std::vector<float> x(2 * 31 * 37, 0.75f);
  EXPECT_EQ(max_abs_error(norm(x, p, DType::F32, DType::F32), std::vector<float>(x.size(), 0.0f)), 0.0);
}

TEST_F(NormalizeTest, MixedStorageVariants) {
  skip_without_fp16();
  const NormCase p{1, 1, 97, 131, 0};
  const auto x = round_to_half(data(p, 44));
  EXPECT_LE(max_relative_error(norm(x, p, DType::F32, DType::F16), want(x, p)), 1e-3);
  EXPECT_LE(max_relative_error(norm(x, p, DType::F16, DType::F32), want(x, p)), 1e-5);
}

TEST_F(NormalizeTest, InPlace) {
  const NormCase p{2, 1, 61, 67, 0};
  const auto x = data(p, 45);
  gpu::Buffer gx = upload(x);
  gpu::Buffer scratch = ctx().create_buffer(nn::instance_norm_scratch_bytes(ctx(), 2, 61 * 67), "norm scratch");
  gpu::Stream s(ctx());
  nn::instance_norm(s, {&gx}, {&gx}, {&scratch}, p.n, p.c, p.h, p.w, DType::F32, DType::F32);
  s.submit();
  EXPECT_LE(max_relative_error(download(gx, x.size()), want(x, p)), 1e-5);
}

TEST_F(NormalizeTest, TensorsAtUnalignedOffsets) {
  // Input 7 floats into its buffer, output 3 floats into its own.
  const NormCase p{1, 2, 53, 59, 0};
  const size_t n = 2 * 53 * 59;
  const auto x = data({1, 1, 1, uint32_t(n + 7), 0}, 46);
  gpu::Buffer gx = upload(x), gy = ctx().create_buffer((n + 3) * 4, "y");
  gpu::Buffer scratch = ctx().create_buffer(nn::instance_norm_scratch_bytes(ctx(), 2, 53 * 59), "norm scratch");
  gpu::Stream s(ctx());
  nn::instance_norm(s, {&gx, 28}, {&gy, 12}, {&scratch}, p.n, p.c, p.h, p.w, DType::F32, DType::F32);
  s.submit();
  const auto all = download(gy, n + 3);
  EXPECT_LE(max_relative_error(std::vector<float>(all.begin() + 3, all.end()),
                               want(std::vector<float>(x.begin() + 7, x.end()), p)),
            1e-5);
}

TEST_F(NormalizeTest, MomentsAnyWorkGroupSize) {
  // The Chan-merge tree must hold for any work-group size a device might get (1, odd, not a
  // power of two): one stats pass with a single segment per plane, straight through the pipeline.
  struct Push {
    uint32_t rows, cols, chunks, per_group, in_base;
  };
  struct Moments {
    uint32_t count;
    float mean, m2, unused;
  };
  const uint32_t rows = 2, cols = 997;
  const auto x = random_vector(rows * cols, 47, 4.0f, 6.0f);
  gpu::Buffer gx = upload(x), gm = ctx().create_buffer(rows * sizeof(Moments), "moments");
  for (uint32_t local : {1u, 7u, 96u, 128u}) {
    const gpu::Pipeline& p =
        ctx().pipeline({"instance_norm_stats_f32", {local, 1, 1}, {}, local * 12, 2, sizeof(Push)});
    gpu::Stream s(ctx());
    s.dispatch(p, {gpu::in(gx), gpu::out(gm)}, Push{rows, cols, 1, cols, 0}, {rows, 1, 1});
    s.submit();
    std::vector<Moments> m(rows);
    ctx().download(gm, m.data(), rows * sizeof(Moments));
    for (uint32_t r = 0; r < rows; ++r) {
      double mean = 0, m2 = 0;
      for (uint32_t i = 0; i < cols; ++i) mean += x[r * cols + i];
      mean /= cols;
      for (uint32_t i = 0; i < cols; ++i) m2 += (x[r * cols + i] - mean) * (x[r * cols + i] - mean);
      EXPECT_EQ(m[r].count, cols) << "local size " << local;
      EXPECT_NEAR(m[r].mean, mean, 1e-6 * 5) << "local size " << local;  // a few ulps of ~5
      EXPECT_NEAR(m[r].m2, m2, 1e-5 * m2) << "local size " << local;
    }
  }
}

TEST_F(NormalizeTest, RejectsBadShapes) {
  gpu::Buffer x = ctx().create_buffer(256 * 4, "x"), y = ctx().create_buffer(256 * 4, "y");
  gpu::Buffer scratch = ctx().create_buffer(nn::instance_norm_scratch_bytes(ctx(), 1, 256), "scratch");
  gpu::Stream s(ctx());
  const auto norm = [&](gpu::BufferRange in, gpu::BufferRange out, gpu::BufferRange tmp, uint32_t c, uint32_t h,
                        uint32_t w, float eps = 1e-5f) {
    nn::instance_norm(s, in, out, tmp, 1, c, h, w, DType::F32, DType::F32, eps);
  };
  EXPECT_THROW(norm({&x}, {&y}, {&scratch}, 1, 0, 16), Error);                    // empty plane
  EXPECT_THROW(norm({&x}, {&y}, {&scratch}, 1, 16, 17), Error);                   // input too small
  EXPECT_THROW(norm({&x}, {&y, 512}, {&scratch}, 1, 16, 16), Error);              // output range too small
  EXPECT_THROW(norm({&x}, {&y}, {&scratch}, 1, 16, 16, -1.0f), Error);            // negative eps
  EXPECT_THROW(norm({&x, 0, 512}, {&x, 256, 512}, {&scratch}, 1, 8, 16), Error);  // partial overlap
  // Two planes need more scratch than one (two sets of moments).
  EXPECT_GT(nn::instance_norm_scratch_bytes(ctx(), 2, 128), nn::instance_norm_scratch_bytes(ctx(), 1, 128));
  EXPECT_THROW(norm({&x}, {&y}, {&scratch, 0, 4}, 1, 16, 16), Error);  // scratch too small
  norm({&x}, {&y}, {&scratch}, 1, 16, 16);
  s.submit();
}

}  // namespace focustune::test
