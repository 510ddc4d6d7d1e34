// Image loading, augmentation sampling, and the GPU warp (resize, rotation, jitter, mask) against
// its CPU reference and against the camera geometry it claims to implement.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "common/error.h"
#include "cpu_reference/image_warp.h"
#include "gpu_test.h"
#include "image/augment.h"
#include "image/image.h"
#include "io/image_file.h"
#include "nn/ops/image_warp.h"
#include "shared_data.h"

namespace focustune::test {

using image::Augmentation;
using image::GrayConversion;
using image::GrayMode;

static image::RgbaImage random_image(uint32_t w, uint32_t h, uint32_t seed) {
  const auto v = random_vector(size_t(w) * h * 3, seed, 0.0f, 255.0f);
  std::vector<uint8_t> px(v.size());
  for (size_t i = 0; i < v.size(); ++i) px[i] = uint8_t(v[i]);
  return image::image_from_pixels(px.data(), w, h, 3, size_t(w) * 3);
}

class ImageWarpTest : public GpuTest {
 protected:
  cpu_reference::WarpResult run_gpu(const image::RgbaImage& img, const image::WarpPlan& plan, const GrayConversion& conv) {
    gpu::Buffer src = nn::upload_image(ctx(), img);
    const size_t n = size_t(plan.width) * plan.height;
    gpu::Buffer gray = ctx().create_buffer(n * 4, "gray"), mask = ctx().create_buffer(n * 4, "mask");
    gpu::Stream s(ctx());
    nn::warp_to_gray(s, src, plan, conv, img.mean_gray, {&gray}, {&mask});
    s.submit();
    return {download(gray, n), download(mask, n)};
  }
};

TEST_F(ImageWarpTest, MatchesReferenceForResizeRotationAndJitter) {
  const auto img = random_image(37, 23, 1);
  const geometry::Intrinsics k{30, 28, 18.5, 11.5};
  const Augmentation cases[] = {{1.0, 0, 1, 1}, {1.5, 0, 1, 1}, {0.7, 0, 1, 1}, {1.0, 13, 1, 1},
                                {1.2, -15, 1.1, 0.9}, {0.67, 8, 0.9, 1.1}};
  for (GrayMode mode : {GrayMode::MeanRgb, GrayMode::Luma})
    for (const Augmentation& a : cases) {
      const auto plan = image::plan_warp(img.width, img.height, k, 31, a);
      const GrayConversion conv{mode, 0.4f, 4.0f};
      const auto got = run_gpu(img, plan, conv);
      const auto want = cpu_reference::warp_to_gray(img, plan, conv);
      // fp32 filter weights against double: |error| stays below 1e-5 of the normalised range (4.0).
      EXPECT_LE(max_abs_error(got.gray, want.gray), 2e-5) << "scale " << a.scale << " angle " << a.angle_deg;
      EXPECT_EQ(max_abs_error(got.mask, want.mask), 0.0) << "scale " << a.scale << " angle " << a.angle_deg;
    }
}

TEST_F(ImageWarpTest, IdentityWarpCopiesTheGrayImage) {
  const auto img = random_image(29, 17, 2);
  const auto plan = image::plan_warp(img.width, img.height, {20, 20, 14.5, 8.5}, img.height, {});
  EXPECT_EQ(plan.width, img.width);
  EXPECT_DOUBLE_EQ(plan.filter_radius, 1.0);
  const auto got = run_gpu(img, plan, {GrayMode::MeanRgb, 0, 1});
  for (uint32_t i = 0; i < img.width * img.height; ++i) {
    const uint32_t v = img.pixels[i];
    const float want = ((v & 0xff) + ((v >> 8) & 0xff) + ((v >> 16) & 0xff)) / (3.0f * 255.0f);
    ASSERT_NEAR(got.gray[i], want, 1e-6) << "pixel " << i;
    ASSERT_EQ(got.mask[i], 1.0f);
  }
}

TEST_F(ImageWarpTest, RotatedPixelsOutsideTheFrameAreMasked) {
  const auto img = random_image(40, 30, 3);
  const auto plan = image::plan_warp(img.width, img.height, {40, 40, 20, 15}, 30, {1.0, 15, 1, 1});
  const auto got = run_gpu(img, plan, {GrayMode::MeanRgb, 0, 1});
  EXPECT_EQ(got.mask[0], 0.0f) << "a rotated corner maps outside the source";
  EXPECT_EQ(got.mask[(plan.height / 2) * plan.width + plan.width / 2], 1.0f);
  double valid = 0;
  for (float m : got.mask) valid += m;
  EXPECT_GT(valid / got.mask.size(), 0.7);
  EXPECT_LT(valid / got.mask.size(), 0.99);
}

// The geometric contract: a 3D point projected with the augmented pose and intrinsics lands where
// the image warp moved its original projection.
TEST_F(ImageWarpTest, AugmentedPoseAndIntrinsicsAgreeWithTheWarp) {
  const uint32_t w = 160, h = 120;
  const geometry::Intrinsics k{110, 95, 83.0, 57.0};  // fx != fy, off-centre principal point
  geometry::Pose pose = geometry::Pose::Identity();
  pose.block<3, 3>(0, 0) = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  pose.block<3, 1>(0, 3) = Eigen::Vector3d(0.5, -0.2, 1.0);
  // A world point in front of the camera, well inside the frame.
  const Eigen::Vector3d x_cam(0.35, -0.2, 2.0);  // ~30 px from the centre: a wrong rotation sign misses by > 5 px
  const Eigen::Vector3d x_world = pose.block<3, 3>(0, 0) * x_cam + pose.block<3, 1>(0, 3);
  const Eigen::Vector2d uv(k.fx * x_cam.x() / x_cam.z() + k.cx, k.fy * x_cam.y() / x_cam.z() + k.cy);

  // A Gaussian blob centred on the projection (sigma 3 px) on a black background.
  std::vector<uint8_t> px(size_t(w) * h * 3);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const double d2 = std::pow(x + 0.5 - uv.x(), 2) + std::pow(y + 0.5 - uv.y(), 2);
      const uint8_t v = uint8_t(std::lround(255.0 * std::exp(-d2 / (2 * 9.0))));
      for (int c = 0; c < 3; ++c) px[(size_t(y) * w + x) * 3 + c] = v;
    }
  const auto img = image::image_from_pixels(px.data(), w, h, 3, w * 3);

  for (uint64_t seed = 1; seed <= 6; ++seed) {
    Augmentation a = image::sample_augmentation({}, seed, 0, 0);
    a.brightness = a.contrast = 1.0;  // photometric jitter would bias the centroid's weights
    const auto plan = image::plan_warp(w, h, k, 100, a);
    const auto got = run_gpu(img, plan, {GrayMode::MeanRgb, 0, 1});
    double sx = 0, sy = 0, sw = 0;
    for (uint32_t y = 0; y < plan.height; ++y)
      for (uint32_t x = 0; x < plan.width; ++x) {
        const double g = got.gray[size_t(y) * plan.width + x];
        sx += g * (x + 0.5);
        sy += g * (y + 0.5);
        sw += g;
      }
    const Eigen::Vector2d centroid(sx / sw, sy / sw);
    const geometry::Pose p2 = plan.warp_pose(pose);
    const Eigen::Vector3d c2 = p2.block<3, 3>(0, 0).transpose() * (x_world - p2.block<3, 1>(0, 3));
    const auto& k2 = plan.intrinsics;
    const Eigen::Vector2d projected(k2.fx * c2.x() / c2.z() + k2.cx, k2.fy * c2.y() / c2.z() + k2.cy);
    EXPECT_LT((projected - centroid).norm(), 0.5)
        << "seed " << seed << " scale " << a.scale << " angle " << a.angle_deg << ": projected " << projected.transpose()
        << " warped " << centroid.transpose();
  }
}

TEST(Augmentation, DeterministicPerSeedImageAndVisitAndWithinRanges) {
  const image::AugmentationRanges r;
  const auto a = image::sample_augmentation(r, 7, 3, 1), b = image::sample_augmentation(r, 7, 3, 1);
  EXPECT_EQ(a.scale, b.scale);
  EXPECT_EQ(a.angle_deg, b.angle_deg);
  const auto c = image::sample_augmentation(r, 7, 3, 2), d = image::sample_augmentation(r, 8, 3, 1);
  EXPECT_NE(a.scale, c.scale);
  EXPECT_NE(a.angle_deg, d.angle_deg);
  double min_s = 9, max_s = 0, max_a = 0;
  for (uint64_t i = 0; i < 2000; ++i) {
    const auto x = image::sample_augmentation(r, 1, i, 0);
    min_s = std::min(min_s, x.scale);
    max_s = std::max(max_s, x.scale);
    max_a = std::max(max_a, std::abs(x.angle_deg));
    ASSERT_GE(x.brightness, 0.9);
    ASSERT_LE(x.brightness, 1.1);
    ASSERT_GE(x.contrast, 0.9);
    ASSERT_LE(x.contrast, 1.1);
  }
  EXPECT_GE(min_s, 2.0 / 3.0);
  EXPECT_LT(min_s, 0.68);
  EXPECT_LE(max_s, 1.5);
  EXPECT_GT(max_s, 1.49);
  EXPECT_LE(max_a, 15.0);
  EXPECT_GT(max_a, 14.9);
}

TEST(ImageLoader, MissingAndCorruptFilesAreNamedErrors) {
  try {
    io::load_image("/nonexistent/frame.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/frame.png"), std::string::npos);
  }
  const std::string corrupt = ::testing::TempDir() + "corrupt.png";
  std::ofstream(corrupt) << "\x89PNG\r\n\x1a\n garbage";
  try {
    io::load_image(corrupt);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Format);
    EXPECT_NE(std::string(e.what()).find("corrupt.png"), std::string::npos);
  }
}

TEST(ImageLoader, RealRedkitchenFrame) {
  const std::string path = shared_path("data/7scenes_redkitchen/train/rgb/frame-000000.color.jpg");
  if (path.empty()) GTEST_SKIP() << "SHARED DATA MISSING: set FOCUSTUNE_SHARED; skipping the real-image test";
  const auto img = io::load_image(path);
  EXPECT_EQ(img.width, 640u);
  EXPECT_EQ(img.height, 480u);
  EXPECT_GT(img.mean_gray, 0.05);
  EXPECT_LT(img.mean_gray, 0.95);
}

}  // namespace focustune::test
