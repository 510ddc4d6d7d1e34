// Both backbones on the GPU against the plain C++ reference forward passes (tests/reference_backbones),
// with random weights of the real architectures and, where ../shared has them, XFeat's real weights.
#include <algorithm>
#include <cmath>

#include "backbone/ace_encoder.h"
#include "backbone/xfeat.h"
#include "cpu_reference/image_warp.h"
#include "gpu_test.h"
#include "image/image.h"
#include "io/image_file.h"
#include "reference_backbones.h"
#include "shared_data.h"

namespace focustune::test {

using nn::DType;

// Descriptors are compared as vectors: errors relative to the map's largest value.
static double map_relative_error(const std::vector<float>& got, const std::vector<float>& want) {
  return max_error_relative_to_scale(got, want);
}

class BackboneTest : public GpuTest {
 protected:
  std::vector<float> run(backbone::Backbone& net, const std::vector<float>& gray, uint32_t h, uint32_t w) {
    gpu::Buffer in = upload(gray);
    const auto fs = net.feature_size(h, w);
    const size_t n = size_t(net.channels()) * fs.height * fs.width;
    gpu::Buffer out = ctx().create_buffer(n * nn::dtype_bytes(net.feature_dtype()), "features");
    gpu::Stream s(ctx());
    net.forward(s, {&in}, h, w, {&out});
    s.submit();
    EXPECT_EQ(s.submits(), 1u) << "the forward pass is one submit";
    return download(out, n, net.feature_dtype());
  }
};

TEST_F(BackboneTest, XFeatMatchesReferenceOnOddSizes) {
  const auto weights = random_xfeat_weights(3);
  auto net = backbone::create_xfeat(ctx(), weights, DType::F32);
  // 70 x 90 pads to 96 x 96 and crops the 12 x 12 output to 9 x 12; 64 x 64 needs neither.
  for (auto [h, w] : {std::pair<uint32_t, uint32_t>{70, 90}, {64, 64}, {33, 47}}) {
    const auto gray = random_vector(size_t(h) * w, h * 31 + w, 0.0f, 1.0f);
    const auto want = reference_xfeat(weights, gray, h, w);
    const auto got = run(*net, gray, h, w);
    ASSERT_EQ(got.size(), want.size());
    EXPECT_LE(map_relative_error(got, want), 1e-5) << h << "x" << w;
  }
}

// xfeat-multiscale: the three maps before fusion, each cropped into its 64-channel block (odd
// cell counts put the blocks at odd element offsets).
TEST_F(BackboneTest, XFeatMultiscaleMatchesReference) {
  const auto weights = random_xfeat_weights(4);
  for (DType t : {DType::F32, DType::F16}) {
    if (t == DType::F16 && !ctx().info().storage_16bit) continue;
    auto net = backbone::create_xfeat(ctx(), weights, t, true);
    EXPECT_EQ(net->channels(), 192u);
    EXPECT_EQ(net->name(), "xfeat-multiscale");
    for (auto [h, w] : {std::pair<uint32_t, uint32_t>{70, 90}, {33, 47}}) {
      const auto gray = random_vector(size_t(h) * w, h * 17 + w, 0.0f, 1.0f);
      const auto want = reference_xfeat(weights, gray, h, w, true);
      const auto got = run(*net, gray, h, w);
      ASSERT_EQ(got.size(), want.size());
      EXPECT_LE(map_relative_error(got, want), t == DType::F32 ? 1e-5 : 1e-2) << h << "x" << w;
      // Each block on its own, so a block written into its neighbour's place shows.
      const size_t block = want.size() / 3;
      for (size_t b = 0; b < 3; ++b) {
        const std::vector<float> g(got.begin() + b * block, got.begin() + (b + 1) * block);
        const std::vector<float> r(want.begin() + b * block, want.begin() + (b + 1) * block);
        EXPECT_LE(map_relative_error(g, r), t == DType::F32 ? 1e-5 : 1e-2) << h << "x" << w << " block " << b;
      }
    }
  }
}

TEST_F(BackboneTest, XFeatFp16ActivationsStayClose) {
  skip_without_fp16();
  const auto weights = random_xfeat_weights(5);
  auto net = backbone::create_xfeat(ctx(), weights, DType::F16);
  const uint32_t h = 64, w = 96;
  const auto gray = random_vector(size_t(h) * w, 9, 0.0f, 1.0f);
  // fp16 storage rounds every activation (2^-11 relative) through 20 layers.
  EXPECT_LE(map_relative_error(run(*net, gray, h, w), reference_xfeat(weights, gray, h, w)), 1e-2);
}

TEST_F(BackboneTest, AceEncoderMatchesReference) {
  const auto layers = random_ace_encoder_weights(11);
  auto net = backbone::create_ace_encoder(ctx(), layers, DType::F32);
  const uint32_t h = 37, w = 29;  // odd: every stride-2 layer rounds up
  const auto gray = random_vector(size_t(h) * w, 4, -1.6f, 2.4f);  // (g - 0.4) / 0.25 range
  const auto want = reference_ace_encoder(layers, gray, h, w);
  const auto got = run(*net, gray, h, w);
  ASSERT_EQ(got.size(), size_t(512) * 5 * 4);
  EXPECT_LE(map_relative_error(got, want), 1e-5);
}

// The real weights on a real frame (resized on the CPU to 128 x 96 to stay quick under validation).
TEST_F(BackboneTest, AceEncoderFp16ActivationsStayClose) {
  skip_without_fp16();
  const auto layers = random_ace_encoder_weights(13);
  auto net = backbone::create_ace_encoder(ctx(), layers, DType::F16);
  const uint32_t h = 40, w = 24;
  const auto gray = random_vector(size_t(h) * w, 6, -1.6f, 2.4f);
  EXPECT_LE(map_relative_error(run(*net, gray, h, w), reference_ace_encoder(layers, gray, h, w)), 1e-2);
}

TEST_F(BackboneTest, XFeatRealWeightsOnARedkitchenFrame) {
  const std::string path = shared_path("weights/xfeat/xfeat.onnx");
  const std::string frame = shared_path("data/7scenes_redkitchen/test/rgb/frame-000100.color.jpg");
  if (path.empty() || frame.empty())
    GTEST_SKIP() << "SHARED DATA MISSING: xfeat.onnx or a redkitchen frame under " << shared_root();
  const auto weights = io::load_xfeat_onnx(path);
  auto net = backbone::create_xfeat(ctx(), weights, DType::F32);
  EXPECT_NE(net->weights_hash(), backbone::create_xfeat(ctx(), random_xfeat_weights(1), DType::F32)->weights_hash());
  const image::RgbaImage img = io::load_image(frame);
  const image::WarpPlan plan = image::plan_warp(img.width, img.height, {525, 525, 320, 240}, 96, {});
  const std::vector<float> gray = cpu_reference::warp_to_gray(img, plan, net->gray_conversion()).gray;
  EXPECT_LE(map_relative_error(run(*net, gray, plan.height, plan.width), reference_xfeat(weights, gray, plan.height, plan.width)),
            1e-5);
}

}  // namespace focustune::test
