#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <string>
#include <vector>

#include "common/error.h"
#include "gemm_fixture.h"
#include "gpu_test.h"
#include "nn/ops/gemm.h"

// Tolerance: max |got - want| / max |want| over C (max_relative_error with the floor at max |C|),
// 1e-5 for every storage type. Inputs are U(-1, 1) with K <= 129, so |C| is O(1..10) and fp32
// accumulation error stays near 1e-7 relative to it. fp16 inputs are rounded to half on the host
// before the reference sees them, and C is fp32, so fp16 storage adds no error of its own.
namespace focustune::test {

using nn::DType;
using nn::GemmForm;

namespace {

constexpr double kTol = 1e-5;

using Case = GemmCase;

class GemmTest : public GemmFixture, public ::testing::WithParamInterface<Case> {};

TEST_P(GemmTest, MatchesReference) {
  const Case c = GetParam();
  if (c.a_dtype == DType::F16 || c.b_dtype == DType::F16) skip_without_fp16();
  EXPECT_LE(run(c), kTol) << c;
}

std::vector<Case> all_cases() {
  const DType F32 = DType::F32, F16 = DType::F16;
  struct Shape {
    uint32_t m, n, k;
  };
  // Tails in every dimension against 4-wide quads and 16..128-wide blocks, plus 1-wide edges.
  const Shape shapes[] = {{13, 127, 33}, {129, 65, 127}, {1, 33, 129}, {65, 1, 13}, {127, 129, 1}};
  struct Epilogue {
    bool bias, relu, accumulate;
  };
  const Epilogue epilogues[] = {
      {false, false, false}, {true, false, false}, {true, true, false}, {false, false, true}, {true, true, true}};
  std::vector<Case> cases;
  int i = 0;
  for (GemmForm f : {GemmForm::NN, GemmForm::NT, GemmForm::TN})
    for (auto [ad, bd] : {std::pair{F32, F32}, std::pair{F16, F32}, std::pair{F32, F16}})
      for (const Epilogue& e : epilogues) {
        const Shape& s = shapes[i++ % 5];  // every form sees every shape across the dtypes
        cases.push_back({f, s.m, s.n, s.k, ad, bd, e.bias, e.relu, e.accumulate});
      }
  // Strided views and ranges at offsets (odd element offsets, below the descriptor alignment).
  for (GemmForm f : {GemmForm::NN, GemmForm::NT, GemmForm::TN}) {
    cases.push_back({f, 33, 65, 13, F32, F32, true, false, true, 3, 5});
    cases.push_back({f, 13, 33, 65, F16, F16, true, true, false, 7, 3});
  }
  // Views whose base, stride and row length are multiples of 4 take the vec4 staging path, with
  // tails in M, N, K against the blocks; one operand aligned and the other not in the last two.
  for (GemmForm f : {GemmForm::NN, GemmForm::NT, GemmForm::TN}) {
    cases.push_back({f, 36, 68, 20, F32, F32, true, true, false});
    cases.push_back({f, 36, 68, 20, F16, F32, false, false, true, 4, 8});
    cases.push_back({f, 36, 68, 20, F32, F16, true, false, false, 8, 4});
    cases.push_back({f, 13, 68, 20, F32, F32, false, true, false});
    cases.push_back({f, 36, 13, 20, F32, F32, false, false, true});
  }
  // Row sums of op(A) (the bias gradient of a weight-gradient product) on every form: tails
  // against the blocks, K = 1, both staging paths, with and without accumulate, at offsets, and
  // beside a ReLU (which acts on C only).
  for (GemmForm f : {GemmForm::NN, GemmForm::NT, GemmForm::TN}) {
    cases.push_back({f, 13, 127, 33, F32, F32, false, false, false, 0, 0, true});
    cases.push_back({f, 129, 65, 127, F16, F32, false, true, true, 0, 0, true});
    cases.push_back({f, 127, 129, 1, F32, F16, false, false, true, 0, 0, true});
    cases.push_back({f, 36, 68, 20, F32, F32, false, false, false, 4, 8, true});
    cases.push_back({f, 65, 1, 13, F16, F16, false, false, true, 3, 5, true});
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Gemm, GemmTest, ::testing::ValuesIn(all_cases()));

// Every tiling gemm_default_tiling() picks, and one uneven other, on all forms. (Each tiling, form
// and staging path is its own pipeline, so the list is kept to what the library uses.)
TEST_F(GemmFixture, Tilings) {
  const nn::GemmTiling tilings[] = {{16, 16, 16, 4, 4}, {32, 64, 16, 8, 16}, {32, 16, 8, 8, 4}};
  for (const nn::GemmTiling& t : tilings)
    for (GemmForm f : {GemmForm::NN, GemmForm::NT, GemmForm::TN}) {
      // Odd sizes stage with scalar loads, multiples of 4 with vec4 loads. The large tiling, which
      // lavapipe takes ~7 s per pipeline to compile, runs on the vec4 path only: the one the head's
      // shapes take (the scalar path is the same code under the smaller tilings).
      const bool large = t.invocations() == 16 && t.tile_m * t.tile_n >= 128;
      const Case odd{f, 129, 131, 37, DType::F32, DType::F32, true, true, false};
      const Case aligned{f, 132, 68, 36, DType::F32, DType::F32, false, false, true};
      for (const Case& c : large ? std::vector<Case>{aligned} : std::vector<Case>{odd, aligned})
        EXPECT_LE(run(c, &t), kTol) << c << " tiling " << t.block_m << "," << t.block_n << "," << t.block_k << ","
                                    << t.tile_m << "," << t.tile_n;
    }
}

// gemm_default_tiling() picks 4x4 micro-tiles up to 256 x 256 outputs and 8x16 beyond.
TEST_F(GemmFixture, DefaultTilingsFitPortableLimits) {
  for (uint32_t mn : {1u, 129u, 256u, 257u, 5120u}) {
    nn::GemmArgs a;
    a.m = mn;
    a.n = 512;
    a.k = 512;
    const nn::GemmTiling t = nn::gemm_default_tiling(ctx(), a);
    EXPECT_LE(t.invocations(), 128u);
    EXPECT_LE(t.shared_bytes(), 16384u);
  }
}

// Under 2^22 multiply-adds the 4x4 micro-tile, whatever the output's size: the head's output
// layer (K = 3) gains nothing from 8x16 tiles, which took lavapipe 5 s to compile against 0.5 s.
// K is odd here, so no device takes the subgroup kernel.
TEST_F(GemmFixture, SmallProductsTakeTheSmallTile) {
  nn::GemmArgs a;
  a.form = nn::GemmForm::NN;
  a.m = 1024;
  a.n = 128;
  a.k = 3;
  nn::GemmTiling t = nn::gemm_default_tiling(ctx(), a);
  EXPECT_EQ(t.kernel, nn::GemmKernel::SharedTiles);
  EXPECT_EQ(t.tile_m, 4u);
  EXPECT_EQ(t.tile_n, 4u);
  a.k = 33;  // 4.3 M multiply-adds
  t = nn::gemm_default_tiling(ctx(), a);
  EXPECT_EQ(t.kernel, nn::GemmKernel::SharedTiles);
  EXPECT_EQ(t.tile_m, 8u);
  EXPECT_EQ(t.tile_n, 16u);
}

TEST_F(GemmFixture, RejectsBadArguments) {
  const uint32_t m = 8, n = 12, k = 16;
  gpu::Buffer ga = ctx().create_buffer(m * k * 4, "a"), gb = ctx().create_buffer(k * n * 4, "b");
  gpu::Buffer gc = ctx().create_buffer(m * n * 4, "c"), gbias = ctx().create_buffer(n * 4, "bias");
  gpu::Buffer big = ctx().create_buffer(4096, "big");
  const auto good = [&] {
    nn::GemmArgs a;
    a.m = m;
    a.n = n;
    a.k = k;
    a.a = {&ga};
    a.b = {&gb};
    a.c = {&gc};
    a.bias = {&gbias};
    return a;
  };
  const auto expect_error = [&](nn::GemmArgs a, const char* what, ErrorCode code = ErrorCode::InvalidArgument,
                                const nn::GemmTiling* t = nullptr) {
    gpu::Stream s(ctx());
    try {
      nn::gemm(s, a, t);
      ADD_FAILURE() << what << ": accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), code) << what << ": " << e.what();
    }
  };
  {
    gpu::Stream s(ctx());
    EXPECT_NO_THROW(nn::gemm(s, good()));
    s.submit();
  }
  nn::GemmArgs a = good();
  a.m = 0;
  expect_error(a, "empty M");
  a = good();
  a.k = 17;
  expect_error(a, "K larger than A");
  a = good();
  a.form = GemmForm::NT;  // B must now be [N, K]: 12 x 16, the same size, fine; make N larger
  a.n = 13;
  expect_error(a, "N larger than B and C");
  a = good();
  a.lda = k - 1;
  expect_error(a, "lda below the row length");
  a = good();
  a.ldc = n + 1;
  expect_error(a, "ldc past the buffer");
  a = good();
  a.c = {&gc, 2};
  expect_error(a, "C offset not a multiple of 4");
  a = good();
  a.c = {&ga};  // C = A
  a.m = 4;
  expect_error(a, "C overlaps A");
  a = good();
  a.a = {&big, 0, m * k * 4};
  a.c = {&big, m * k * 4 - 4, m * n * 4};
  expect_error(a, "C overlaps the end of A");
  a = good();
  a.bias = {&gbias, 8};
  expect_error(a, "bias too short");
  a = good();
  a.a = {};
  expect_error(a, "no A buffer");
  a = good();
  a.row_sums = {&gbias, 0, m * 4};  // m = 8 floats fit the 12 of the bias buffer
  expect_error(a, "row sums outside C's buffer");
  a.row_sums = {&gc, 0, m * 4};
  expect_error(a, "row sums overlap C");
  a.c = {&big, 0, m * n * 4};
  a.row_sums = {&big, m * n * 4, m * 4 - 4};
  expect_error(a, "row sums shorter than M");
  a.row_sums = {&big, m * n * 4 + 2, m * 4};
  expect_error(a, "row sums offset not a multiple of 4");
  a.c = {&big, 0, m * n * 4 - 4};  // C's own range is still checked against its view
  a.row_sums = {&big, m * n * 4, m * 4};
  expect_error(a, "C shorter than its view, with row sums");
  a = good();
  const nn::GemmTiling odd{64, 64, 16, 6, 8};
  expect_error(a, "micro-tile not a multiple of 4", ErrorCode::InvalidArgument, &odd);
  const nn::GemmTiling huge{256, 256, 64, 4, 4};
  expect_error(a, "tiling beyond the device limits", ErrorCode::Unsupported, &huge);
  {
    // Adjacent but not overlapping ranges of one buffer are fine.
    a = good();
    a.a = {&big, 0, m * k * 4};
    a.c = {&big, m * k * 4, m * n * 4};
    gpu::Stream s(ctx());
    EXPECT_NO_THROW(nn::gemm(s, a));
    s.submit();
  }
}

}  // namespace
}  // namespace focustune::test
