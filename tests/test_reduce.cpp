#include <cmath>

#include "common/error.h"
#include "cpu_reference/normalize_reduce.h"
#include "gpu_test.h"
#include "nn/ops/reduce.h"

namespace focustune::test {

using nn::DType;

class ReduceTest : public GpuTest {
 protected:
  gpu::Buffer scratch_for(uint32_t rows, uint32_t cols) {
    return ctx().create_buffer(nn::reduce_sum_scratch_bytes(ctx(), rows, cols), "sum scratch");
  }
  std::vector<float> row_sums(const std::vector<float>& x, uint32_t rows, uint32_t cols, DType t, float scale = 1) {
    gpu::Buffer gx = x.empty() ? ctx().create_buffer(4, "x") : upload(x, t);
    gpu::Buffer out = ctx().create_buffer(rows * 4, "sums"), scratch = scratch_for(rows, cols);
    gpu::Stream s(ctx());
    nn::reduce_sum_rows(s, {&gx}, {&out}, {&scratch}, rows, cols, t, scale);
    s.submit();
    return download(out, rows);
  }
  // The largest |got - want| per row, relative to the row's sum of |x| (what fp32 rounding scales with).
  static double error(const std::vector<float>& got, const std::vector<double>& want, const std::vector<double>& abs) {
    double worst = 0;
    for (size_t r = 0; r < want.size(); ++r) {
      const double e = std::fabs(got[r] - want[r]) / std::max(abs[r], 1e-30);
      worst = std::isnan(e) ? INFINITY : std::max(worst, e);
    }
    return want.size() == got.size() ? worst : INFINITY;
  }
};

class SumSizes : public ReduceTest, public ::testing::WithParamInterface<uint32_t> {};

TEST_P(SumSizes, MatchesReferenceFp32) {
  const uint32_t n = GetParam();
  const auto x = random_vector(n, 51, -1.0f, 3.0f);
  // A tree of fp32 additions, O(log n) deep: bounded by ~1e-6 of the sum of |x| up to 8M values.
  EXPECT_LE(error(row_sums(x, 1, n, DType::F32), cpu_reference::row_sums(x, 1, n), cpu_reference::row_abs_sums(x, 1, n)), 1e-6)
      << "n=" << n;
}

TEST_P(SumSizes, MatchesReferenceFp16Input) {
  skip_without_fp16();
  const uint32_t n = GetParam();
  const auto x = round_to_half(random_vector(n, 52, -1.0f, 3.0f));
  // fp16 values are exact in fp32 and the sum is fp32, so the fp32 bound holds.
  EXPECT_LE(error(row_sums(x, 1, n, DType::F16), cpu_reference::row_sums(x, 1, n), cpu_reference::row_abs_sums(x, 1, n)), 1e-6)
      << "n=" << n;
}

// 2048 and 2049: one work group's segment and one more (a second pass) on 128-wide groups;
// 8M + 3: three passes.
INSTANTIATE_TEST_SUITE_P(OddSizes, SumSizes,
                         ::testing::Values(1u, 13u, 127u, 2048u, 2049u, 100003u, (1u << 20) + 7u, (8u << 20) + 3u));

TEST_F(ReduceTest, RowSums) {
  for (const auto& [rows, cols] : {std::pair<uint32_t, uint32_t>{13, 5120}, {127, 1}, {3, 100003}, {1000, 17}}) {
    const auto x = random_vector(size_t(rows) * cols, 53);
    const float scale = 1.0f / float(cols);  // the mean, as a loss average uses it
    const auto want = cpu_reference::row_sums(x, rows, cols, scale);
    auto abs = cpu_reference::row_abs_sums(x, rows, cols);
    for (auto& a : abs) a *= scale;
    EXPECT_LE(error(row_sums(x, rows, cols, DType::F32, scale), want, abs), 1e-6) << rows << "x" << cols;
  }
}

TEST_F(ReduceTest, EmptyRowsSumToZero) { EXPECT_EQ(row_sums({}, 5, 0, DType::F32), std::vector<float>(5, 0.0f)); }

TEST_F(ReduceTest, ScratchReusedOnOneStream) {
  // Two sums recorded back to back through one scratch buffer: the stream must order them.
  const uint32_t n = 300001;
  const auto a = random_vector(n, 54), b = random_vector(n, 55, 0.0f, 1.0f);
  gpu::Buffer ga = upload(a), gb = upload(b), out = ctx().create_buffer(8, "sums"), scratch = scratch_for(1, n);
  gpu::Stream s(ctx());
  nn::reduce_sum(s, {&ga}, {&out, 0, 4}, {&scratch}, n, DType::F32);
  nn::reduce_sum(s, {&gb}, {&out, 4, 4}, {&scratch}, n, DType::F32);
  s.submit();
  const auto got = download(out, 2);
  EXPECT_LE(error({got[0]}, cpu_reference::row_sums(a, 1, n), cpu_reference::row_abs_sums(a, 1, n)), 1e-6);
  EXPECT_LE(error({got[1]}, cpu_reference::row_sums(b, 1, n), cpu_reference::row_abs_sums(b, 1, n)), 1e-6);
}

TEST_F(ReduceTest, SubRangeAtUnalignedOffset) {
  // The sum of x[7 .. 7 + n): a slice of a larger buffer, below any binding alignment.
  const uint32_t n = 40001;
  const auto x = random_vector(n + 20, 56);
  gpu::Buffer gx = upload(x), out = ctx().create_buffer(4, "sum"), scratch = scratch_for(1, n);
  gpu::Stream s(ctx());
  nn::reduce_sum(s, {&gx, 28, n * 4}, {&out}, {&scratch}, n, DType::F32);
  s.submit();
  const std::vector<float> slice(x.begin() + 7, x.begin() + 7 + n);
  EXPECT_LE(error(download(out, 1), cpu_reference::row_sums(slice, 1, n), cpu_reference::row_abs_sums(slice, 1, n)), 1e-6);
}

TEST_F(ReduceTest, OnePassAnyWorkGroupSize) {
  // The op picks the work-group size from the device; the kernel's tree must hold for any size
  // (1, odd, not a power of two) a device might get. One pass straight through the pipeline.
  struct Push {
    uint32_t rows, cols, chunks, per_group;
    float scale;
    uint32_t in_base, out_base;
  };
  const uint32_t rows = 3, cols = 1001;
  const auto x = random_vector(rows * cols, 57);
  const auto want = cpu_reference::row_sums(x, rows, cols), abs = cpu_reference::row_abs_sums(x, rows, cols);
  gpu::Buffer gx = upload(x);
  for (uint32_t local : {1u, 7u, 96u, 128u}) {
    const uint32_t per_group = local * 16, chunks = uint32_t((cols + per_group - 1) / per_group);
    gpu::Buffer gy = ctx().create_buffer(rows * chunks * 4, "partials");
    const gpu::Pipeline& p = ctx().pipeline({"reduce_sum_f32", {local, 1, 1}, {}, local * 4, 2, sizeof(Push)});
    gpu::Stream s(ctx());
    s.dispatch(p, {gpu::in(gx), gpu::out(gy)}, Push{rows, cols, chunks, per_group, 1.0f, 0, 0}, {rows * chunks, 1, 1});
    s.submit();
    const auto partials = download(gy, rows * chunks);
    std::vector<float> got(rows, 0.0f);
    for (uint32_t r = 0; r < rows; ++r)
      for (uint32_t c = 0; c < chunks; ++c) got[r] += partials[r * chunks + c];
    EXPECT_LE(error(got, want, abs), 1e-6) << "local size " << local;
  }
}

TEST_F(ReduceTest, RejectsBadShapes) {
  gpu::Buffer x = ctx().create_buffer(5000 * 4, "x"), out = ctx().create_buffer(8, "out");
  gpu::Buffer scratch = scratch_for(1, 5000);
  gpu::Stream s(ctx());
  EXPECT_THROW(nn::reduce_sum(s, {&x}, {&out}, {&scratch}, 5001, DType::F32), Error);         // input too small
  EXPECT_THROW(nn::reduce_sum_rows(s, {&x}, {&out}, {&scratch}, 3, 100, DType::F32), Error);  // 3 sums, room for 2
  EXPECT_THROW(nn::reduce_sum(s, {&x}, {&out}, {&scratch, 0, 4}, 5000, DType::F32), Error);   // scratch too small
  EXPECT_THROW(nn::reduce_sum(s, {&x}, {}, {&scratch}, 5000, DType::F32), Error);             // no output
  EXPECT_GE(nn::reduce_sum_scratch_bytes(ctx(), 1, 1), 4u);                                   // always allocatable
  nn::reduce_sum(s, {&x, 0, 4000 * 4}, {&out}, {&scratch}, 4000, DType::F32);
  s.submit();
}

}  // namespace focustune::test
