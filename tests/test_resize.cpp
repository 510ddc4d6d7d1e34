#include <ostream>

#include "common/error.h"
#include "cpu_reference/pool_resize.h"
#include "gpu_test.h"
#include "nn/ops/resize.h"

namespace focustune::test {

using nn::DType;

namespace {
struct ResizeCase {
  uint32_t n, c, h, w, oh, ow;
};
std::ostream& operator<<(std::ostream& o, const ResizeCase& r) {
  return o << r.n << "x" << r.c << "x" << r.h << "x" << r.w << "_to_" << r.oh << "x" << r.ow;
}
}  // namespace

class ResizeTest : public GpuTest {
 protected:
  std::vector<float> resize(const std::vector<float>& x, const ResizeCase& r, DType in_t, DType out_t) {
    const size_t n_out = size_t(r.n) * r.c * r.oh * r.ow;
    gpu::Buffer gx = upload(x, in_t), gy = ctx().create_buffer(n_out * nn::dtype_bytes(out_t), "y");
    gpu::Stream s(ctx());
    nn::resize_bilinear(s, {&gx}, {&gy}, r.n, r.c, r.h, r.w, r.oh, r.ow, in_t, out_t);
    s.submit();
    return download(gy, n_out, out_t);
  }
};

TEST_F(ResizeTest, UpsampleMatchesTorchValues) {
  // F.interpolate(torch.tensor([[[[1., 2.], [3., 4.]]]]), size=(4, 4), mode='bilinear',
  // align_corners=False): rows 1 1.25 1.75 2 / 1.5 1.75 2.25 2.5 / 2.5 ... / 3 ... 4.
  const std::vector<float> want = {1.0f, 1.25f, 1.75f, 2.0f, 1.5f, 1.75f, 2.25f, 2.5f,
                                   2.5f, 2.75f, 3.25f, 3.5f, 3.0f, 3.25f, 3.75f, 4.0f};
  EXPECT_LE(max_abs_error(resize({1, 2, 3, 4}, {1, 1, 2, 2, 4, 4}, DType::F32, DType::F32), want), 1e-6);
}

TEST_F(ResizeTest, DownsampleMatchesHandValues) {
  // 4 -> 2: positions 0.5 and 2.5, the means of neighbours. 4 -> 3: scale 4/3, positions 1/6,
  // 1.5 and 17/6 along a ramp 0 1 2 3 give the positions themselves.
  EXPECT_LE(max_abs_error(resize({1, 2, 3, 4}, {1, 1, 1, 4, 1, 2}, DType::F32, DType::F32), {1.5f, 3.5f}), 1e-6);
  EXPECT_LE(max_abs_error(resize({0, 1, 2, 3}, {1, 1, 1, 4, 1, 3}, DType::F32, DType::F32),
                          {1.0f / 6.0f, 1.5f, 17.0f / 6.0f}),
            1e-6);
  // The same size is the identity.
  const auto x = random_vector(35, 31);
  EXPECT_EQ(resize(x, {1, 1, 5, 7, 5, 7}, DType::F32, DType::F32), x);
}

class ResizeShapes : public ResizeTest, public ::testing::WithParamInterface<ResizeCase> {};

TEST_P(ResizeShapes, MatchesReferenceFp32) {
  const ResizeCase r = GetParam();
  const auto x = random_vector(size_t(r.n) * r.c * r.h * r.w, 32, -2.0f, 3.0f);
  // Same fp32 positions on both sides; the fp32 blend of 4 values against double: a few ulps.
  EXPECT_LE(max_relative_error(resize(x, r, DType::F32, DType::F32),
                               cpu_reference::resize_bilinear(x, r.n * r.c, r.h, r.w, r.oh, r.ow)),
            1e-6)
      << r;
}

TEST_P(ResizeShapes, MatchesReferenceFp16) {
  skip_without_fp16();
  const ResizeCase r = GetParam();
  const auto x = round_to_half(random_vector(size_t(r.n) * r.c * r.h * r.w, 33, -2.0f, 3.0f));
  // fp16 output rounding: half an fp16 ulp, 2^-11 relative.
  EXPECT_LE(max_relative_error(resize(x, r, DType::F16, DType::F16),
                               cpu_reference::resize_bilinear(x, r.n * r.c, r.h, r.w, r.oh, r.ow)),
            1e-3)
      << r;
}

INSTANTIATE_TEST_SUITE_P(UpAndDown, ResizeShapes,
                         ::testing::Values(ResizeCase{1, 1, 1, 1, 7, 9}, ResizeCase{1, 1, 7, 9, 1, 1},
                                           ResizeCase{2, 3, 13, 17, 127, 129}, ResizeCase{1, 2, 127, 129, 13, 17},
                                           ResizeCase{1, 64, 8, 10, 60, 80},        // XFeat 1/32 -> 1/8 (uneven ratio)
                                           ResizeCase{1, 1, 480, 640, 320, 427},    // image resizing down
                                           ResizeCase{1, 1, 375, 500, 480, 640}));  // image resizing up

TEST_F(ResizeTest, MixedStorageVariants) {
  skip_without_fp16();
  const ResizeCase r{2, 3, 15, 20, 60, 80};
  const auto x = round_to_half(random_vector(size_t(r.n) * r.c * r.h * r.w, 34, -2.0f, 3.0f));
  const auto want = cpu_reference::resize_bilinear(x, r.n * r.c, r.h, r.w, r.oh, r.ow);
  EXPECT_LE(max_relative_error(resize(x, r, DType::F32, DType::F16), want), 1e-3);
  EXPECT_LE(max_relative_error(resize(x, r, DType::F16, DType::F32), want), 1e-6);
}

TEST_F(ResizeTest, TensorsAtUnalignedOffsets) {
  // Input 3 floats into its buffer, output 5 halves into its own: below any binding alignment.
  const ResizeCase r{1, 2, 9, 11, 20, 23};
  const size_t n_in = 2 * 9 * 11, n_out = 2 * 20 * 23;
  auto x = random_vector(n_in + 3, 35);
  gpu::Buffer gx = upload(x), gy = ctx().create_buffer((n_out + 5) * 2, "y");
  gpu::Stream s(ctx());
  nn::resize_bilinear(s, {&gx, 12}, {&gy, 10}, r.n, r.c, r.h, r.w, r.oh, r.ow, DType::F32, DType::F16);
  s.submit();
  const auto all = download(gy, n_out + 5, DType::F16);
  const std::vector<float> tensor(x.begin() + 3, x.end());
  EXPECT_LE(max_relative_error(std::vector<float>(all.begin() + 5, all.end()),
                               cpu_reference::resize_bilinear(tensor, 2, r.h, r.w, r.oh, r.ow)),
            1e-3);
}

TEST_F(ResizeTest, RejectsBadShapes) {
  gpu::Buffer x = ctx().create_buffer(64 * 4, "x"), y = ctx().create_buffer(64 * 4, "y");
  gpu::Stream s(ctx());
  const auto resize = [&](uint32_t c, uint32_t h, uint32_t w, uint32_t oh, uint32_t ow) {
    nn::resize_bilinear(s, {&x}, {&y}, 1, c, h, w, oh, ow, DType::F32, DType::F32);
  };
  EXPECT_THROW(resize(1, 0, 8, 8, 8), Error);  // empty input
  EXPECT_THROW(resize(1, 8, 8, 8, 0), Error);  // empty output
  EXPECT_THROW(resize(2, 8, 8, 4, 4), Error);  // input needs 128 floats
  EXPECT_THROW(resize(1, 4, 4, 9, 8), Error);  // output needs 72 floats
  EXPECT_THROW(nn::resize_bilinear(s, {&x}, {&y, 0, 16}, 1, 1, 4, 4, 4, 4, DType::F32, DType::F32), Error);
  resize(1, 8, 8, 8, 8);
  s.submit();
}

}  // namespace focustune::test
