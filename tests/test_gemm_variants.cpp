// The Subgroup gemm kernel (shaders/gemm_subgroup.comp) against the CPU reference, forced by
// tiling whatever gemm_default_tiling() would pick, so it is covered on every device that can
// run it. Tolerance and inputs as in test_gemm.cpp: max |got - want| / max |want| over the whole
// of C <= 1e-5, inputs U(-1, 1), fp16 inputs rounded on the host first.
#include <algorithm>
#include <cmath>
#include <ostream>
#include <vector>

#include "common/error.h"
#include "common/numeric.h"
#include "gpu_test.h"
#include "nn/ops/gemm.h"
#include "nn/reference/gemm.h"

namespace focustune::test {

using nn::DType;
using nn::GemmForm;

namespace {

constexpr double kTol = 1e-5;

struct Case {
  GemmForm form;
  uint32_t m, n, k;
  DType a_dtype = DType::F32, b_dtype = DType::F32;
  bool bias = false, relu = false, accumulate = false;
  uint32_t pad = 0, offset = 0;  // extra elements per row; leading elements before each matrix
  uint32_t tile_m = 4, tile_n = 0, subgroups = 2;  // tile_n 0: 4 * subgroup size
};

std::ostream& operator<<(std::ostream& os, const Case& c) {
  const char* f = c.form == GemmForm::NN ? "NN" : c.form == GemmForm::NT ? "NT" : "TN";
  return os << f << " M" << c.m << " N" << c.n << " K" << c.k << " A" << nn::dtype_suffix(c.a_dtype) << " B"
            << nn::dtype_suffix(c.b_dtype) << (c.bias ? " bias" : "") << (c.relu ? " relu" : "")
            << (c.accumulate ? " acc" : "") << " pad" << c.pad << " offset" << c.offset << " tile " << c.tile_m << "x"
            << c.tile_n << " subgroups " << c.subgroups;
}

nn::GemmArgs args_for(const Case& c) {
  nn::GemmArgs g;
  g.form = c.form;
  g.m = c.m;
  g.n = c.n;
  g.k = c.k;
  g.a_dtype = c.a_dtype;
  g.b_dtype = c.b_dtype;
  return g;
}

class GemmSubgroupTest : public GpuTest, public ::testing::WithParamInterface<Case> {
 protected:
  void SetUp() override {
    GpuTest::SetUp();
    nn::GemmArgs probe;
    probe.m = probe.n = probe.k = 4;
    if (!nn::gemm_subgroup_applies(ctx(), probe))
      GTEST_SKIP() << ctx().info().name << " lacks the subgroup operations of the Subgroup gemm kernel";
  }

  double run(const Case& c) {
    const bool a_km = c.form == GemmForm::TN, b_nk = c.form == GemmForm::NT;
    const uint32_t a_rows = a_km ? c.k : c.m, a_cols = a_km ? c.m : c.k;
    const uint32_t b_rows = b_nk ? c.n : c.k, b_cols = b_nk ? c.k : c.n;
    const uint32_t lda = a_cols + c.pad, ldb = b_cols + c.pad, ldc = c.n + c.pad;
    auto a = random_vector(c.offset + size_t(a_rows) * lda, 11);
    auto b = random_vector(c.offset + size_t(b_rows) * ldb, 12);
    if (c.a_dtype == DType::F16) a = round_to_half(a);
    if (c.b_dtype == DType::F16) b = round_to_half(b);
    const auto bias = c.bias ? random_vector(c.n, 13) : std::vector<float>{};
    const auto c0 = random_vector(c.offset + size_t(c.m) * ldc, 14);

    std::vector<float> want = c0;
    {
      const std::vector<float> av(a.begin() + c.offset, a.end()), bv(b.begin() + c.offset, b.end());
      std::vector<float> cv(want.begin() + c.offset, want.end());
      nn::ref::gemm(c.form, c.m, c.n, c.k, av, lda, bv, ldb, cv, ldc, bias, c.relu, c.accumulate);
      std::copy(cv.begin(), cv.end(), want.begin() + c.offset);
    }

    gpu::Buffer ga = upload(a, c.a_dtype), gb = upload(b, c.b_dtype), gc = upload(c0);
    gpu::Buffer gbias = c.bias ? upload(bias) : gpu::Buffer{};
    nn::GemmArgs g = args_for(c);
    g.lda = c.pad ? lda : 0;
    g.ldb = c.pad ? ldb : 0;
    g.ldc = c.pad ? ldc : 0;
    g.a = {&ga, c.offset * nn::dtype_bytes(c.a_dtype)};
    g.b = {&gb, c.offset * nn::dtype_bytes(c.b_dtype)};
    g.c = {&gc, c.offset * 4ull};
    if (c.bias) g.bias = {&gbias};
    g.relu = c.relu;
    g.accumulate = c.accumulate;
    EXPECT_TRUE(nn::gemm_subgroup_applies(ctx(), g)) << c;
    nn::GemmTiling t;
    t.kernel = nn::GemmKernel::Subgroup;
    t.tile_m = c.tile_m;
    t.tile_n = c.tile_n ? c.tile_n : 4 * ctx().info().subgroup_size;
    t.subgroups = c.subgroups;
    gpu::Stream s(ctx());
    nn::gemm(s, g, &t);
    s.submit();
    double scale = 0;
    for (float v : want) scale = std::max(scale, double(std::fabs(v)));
    return max_relative_error(download(gc, want.size()), want, std::max(scale, 1e-30));
  }
};

TEST_P(GemmSubgroupTest, MatchesReference) {
  const Case c = GetParam();
  if (c.a_dtype == DType::F16 || c.b_dtype == DType::F16) skip_without_fp16();
  EXPECT_LE(run(c), kTol) << c;
}

std::vector<Case> cases() {
  const DType F32 = DType::F32, F16 = DType::F16;
  std::vector<Case> out;
  // The kernel's quads run along K for NN/NT A, K for NT B, N for NN/TN B and M for TN A, so those
  // stay multiples of 4; the other dimensions get tails against the 32-row and 32-column tiles
  // and a tile count that is not a multiple of the subgroups per group.
  out.push_back({GemmForm::NT, 37, 29, 36, F32, F32, true, true, false});  // N % 4 != 0: scalar C
  out.push_back({GemmForm::NT, 1, 33, 4, F32, F32, true, false, true});
  out.push_back({GemmForm::NT, 70, 68, 132, F16, F32, false, false, true});
  out.push_back({GemmForm::NT, 33, 40, 20, F32, F16, true, true, true, 4, 8});  // strided, offset
  out.push_back({GemmForm::NN, 37, 36, 28, F32, F32, true, true, false});
  out.push_back({GemmForm::NN, 65, 4, 132, F16, F16, false, false, true});
  out.push_back({GemmForm::NN, 9, 100, 8, F32, F32, true, false, true, 8, 4});
  out.push_back({GemmForm::TN, 36, 44, 37, F32, F32, true, true, false});  // K tail
  out.push_back({GemmForm::TN, 4, 36, 1, F32, F32, false, false, true});
  out.push_back({GemmForm::TN, 68, 72, 130, F16, F32, true, false, true, 4, 4});
  out.push_back({GemmForm::NT, 40, 33, 12, F32, F16, false, true, false, 0, 4});  // scalar C
  // The tilings the bench compares (bench/bench_gemm_variants.cpp), on head-like shapes.
  for (GemmForm f : {GemmForm::NN, GemmForm::NT, GemmForm::TN}) {
    out.push_back({f, 96, 72, 64, F32, F32, true, true, false, 0, 0, 8, 0, 4});
    out.push_back({f, 72, 136, 40, F32, F32, false, false, true, 0, 0, 4, 64, 1});
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(GemmVariants, GemmSubgroupTest, ::testing::ValuesIn(cases()));

// Views the kernel cannot read as quads are reported, and refused with Unsupported when forced.
class GemmSubgroupApplies : public GpuTest {};

TEST_F(GemmSubgroupApplies, NeedsQuadAlignedOperands) {
  gpu::Context& ctx = shared_context();
  nn::GemmArgs a;
  a.m = 32;
  a.n = 32;
  a.k = 32;
  if (!nn::gemm_subgroup_applies(ctx, a)) GTEST_SKIP() << "no Subgroup kernel on " << ctx.info().name;
  for (GemmForm f : {GemmForm::NN, GemmForm::NT, GemmForm::TN}) {
    a.form = f;
    nn::GemmArgs odd = a;
    odd.k = 30;  // NN/NT: A's quads run along K
    EXPECT_EQ(nn::gemm_subgroup_applies(ctx, odd), f == GemmForm::TN);
    odd = a;
    odd.m = 30;  // TN: A's quads run along M
    EXPECT_EQ(nn::gemm_subgroup_applies(ctx, odd), f != GemmForm::TN);
    odd = a;
    odd.n = 30;  // NN/TN: B's quads run along N
    EXPECT_EQ(nn::gemm_subgroup_applies(ctx, odd), f == GemmForm::NT);
    odd = a;
    odd.lda = 34;
    EXPECT_FALSE(nn::gemm_subgroup_applies(ctx, odd));
  }
  const uint32_t m = 8, n = 12, k = 18;
  gpu::Buffer ga = ctx.create_buffer(m * k * 4, "a"), gb = ctx.create_buffer(k * n * 4, "b");
  gpu::Buffer gc = ctx.create_buffer(m * n * 4, "c");
  nn::GemmArgs bad;
  bad.m = m;
  bad.n = n;
  bad.k = k;
  bad.a = {&ga};
  bad.b = {&gb};
  bad.c = {&gc};
  nn::GemmTiling t;
  t.kernel = nn::GemmKernel::Subgroup;
  t.tile_m = 4;
  t.tile_n = 4 * ctx.info().subgroup_size;
  gpu::Stream s(ctx);
  try {
    nn::gemm(s, bad, &t);
    ADD_FAILURE() << "K = 18 accepted by the Subgroup kernel";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Unsupported) << e.what();
  }
}

}  // namespace
}  // namespace focustune::test
