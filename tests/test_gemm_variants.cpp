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
#include "gemm_fixture.h"
#include "gpu_test.h"
#include "nn/ops/gemm.h"

namespace focustune::test {

using nn::DType;
using nn::GemmForm;

namespace {

constexpr double kTol = 1e-5;

// A GEMM case and the Subgroup tiling forced on it.
struct Case {
  GemmCase gemm;
  uint32_t tile_m = 4, tile_n = 0, subgroups = 2;  // tile_n 0: 4 * subgroup size
};

std::ostream& operator<<(std::ostream& os, const Case& c) {
  return os << c.gemm << " tile " << c.tile_m << "x" << c.tile_n << " subgroups " << c.subgroups;
}

class GemmSubgroupTest : public GemmFixture, public ::testing::WithParamInterface<Case> {
 protected:
  void SetUp() override {
    GemmFixture::SetUp();
    nn::GemmArgs probe;
    probe.m = probe.n = probe.k = 4;
    if (!nn::gemm_subgroup_applies(ctx(), probe))
      GTEST_SKIP() << ctx().info().name << " lacks the subgroup operations of the Subgroup gemm kernel";
  }

  double run_subgroup(const Case& c) {
    nn::GemmTiling t;
    t.kernel = nn::GemmKernel::Subgroup;
    t.tile_m = c.tile_m;
    t.tile_n = c.tile_n ? c.tile_n : 4 * ctx().info().subgroup_size;
    t.subgroups = c.subgroups;
    return run(c.gemm, &t, 11, [&](const nn::GemmArgs& g) { EXPECT_TRUE(nn::gemm_subgroup_applies(ctx(), g)) << c; });
  }
};

TEST_P(GemmSubgroupTest, MatchesReference) {
  const Case c = GetParam();
  if (c.gemm.a_dtype == DType::F16 || c.gemm.b_dtype == DType::F16) skip_without_fp16();
  EXPECT_LE(run_subgroup(c), kTol) << c;
}

std::vector<Case> cases() {
  const DType F32 = DType::F32, F16 = DType::F16;
  std::vector<Case> out;
  // The kernel's quads run along K for NN/NT A, K for NT B, N for NN/TN B and M for TN A, so those
  // stay multiples of 4; the other dimensions get tails against the 32-row and 32-column tiles
  // and a tile count that is not a multiple of the subgroups per group.
  out.push_back({{GemmForm::NT, 37, 29, 36, F32, F32, true, true, false}});  // N % 4 != 0: scalar C
  out.push_back({{GemmForm::NT, 1, 33, 4, F32, F32, true, false, true}});
  out.push_back({{GemmForm::NT, 70, 68, 132, F16, F32, false, false, true}});
  out.push_back({{GemmForm::NT, 33, 40, 20, F32, F16, true, true, true, 4, 8}});  // strided, offset
  out.push_back({{GemmForm::NN, 37, 36, 28, F32, F32, true, true, false}});
  out.push_back({{GemmForm::NN, 65, 4, 132, F16, F16, false, false, true}});
  out.push_back({{GemmForm::NN, 9, 100, 8, F32, F32, true, false, true, 8, 4}});
  out.push_back({{GemmForm::TN, 36, 44, 37, F32, F32, true, true, false}});  // K tail
  out.push_back({{GemmForm::TN, 4, 36, 1, F32, F32, false, false, true}});
  out.push_back({{GemmForm::TN, 68, 72, 130, F16, F32, true, false, true, 4, 4}});
  out.push_back({{GemmForm::NT, 40, 33, 12, F32, F16, false, true, false, 0, 4}});  // scalar C
  // fp16 quads at 24 bytes: the texel views start 8 bytes before A and B (16-byte alignment).
  out.push_back({{GemmForm::NN, 20, 36, 24, F16, F16, true, false, true, 0, 12}});
  // Row sums of op(A) (a weight gradient's bias gradient): several column tiles, of which only the
  // first sums; TN's K tail; fp16 A; accumulate at offsets; 8 rows a lane.
  out.push_back({{GemmForm::NT, 37, 72, 36, F32, F32, false, true, false, 0, 0, true}});
  out.push_back({{GemmForm::NN, 20, 36, 24, F16, F16, false, false, true, 0, 12, true}});
  out.push_back({{GemmForm::TN, 36, 44, 37, F32, F32, false, false, false, 0, 0, true}});
  out.push_back({{GemmForm::TN, 68, 72, 130, F16, F32, false, false, true, 4, 4, true}});
  out.push_back({{GemmForm::TN, 4, 132, 257, F32, F32, false, false, false, 0, 0, true}, 8, 0, 1});
  // The tilings the bench compares (bench/bench_gemm_variants.cpp), on head-like shapes.
  for (GemmForm f : {GemmForm::NN, GemmForm::NT, GemmForm::TN}) {
    out.push_back({{f, 96, 72, 64, F32, F32, true, true, false, 0, 0}, 8, 0, 4});
    out.push_back({{f, 72, 136, 40, F32, F32, false, false, true, 0, 0}, 4, 64, 1});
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
