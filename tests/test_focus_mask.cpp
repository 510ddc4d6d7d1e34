// FocusTune's focus mask on the GPU against a CPU brute force (every cell against every seed),
// on real redkitchen frames with the shared COLMAP model, and on a small synthetic camera that
// exercises the edge cases (behind the camera, outside the frame, cells whose centre lies
// outside the image).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "common/error.h"
#include "cpu_reference/focus_mask.h"
#include "gpu_test.h"
#include "image/augment.h"
#include "image/image.h"
#include "io/ace_dataset.h"
#include "io/colmap_model.h"
#include "io/image_file.h"
#include "io/sfm_match.h"
#include "mapping/focus_mask.h"
#include "nn/ops/image_warp.h"
#include "shared_data.h"

namespace focustune::test {

namespace fs = std::filesystem;
using mapping::CameraView;
using mapping::SamplingMode;
using mapping::SeedMode;

namespace {

struct Redkitchen {
  scene::Dataset train;
  scene::SfmModel model;
  io::SfmMatch match;
};

// Read once per process: the model has 47k points and 570k observations.
const Redkitchen* redkitchen() {
  static std::unique_ptr<Redkitchen> data;
  static bool tried = false;
  if (!tried) {
    tried = true;
    const std::string probe = shared_path("data/7scenes_redkitchen/sfm/images.bin");
    const std::string poses = shared_path("data/7scenes_redkitchen/train/poses/frame-000000.pose.txt");
    if (probe.empty() || poses.empty()) return nullptr;
    data = std::make_unique<Redkitchen>();
    data->model = io::read_colmap_model(fs::path(probe).parent_path().string());
    data->train = io::read_ace_split(fs::path(poses).parent_path().parent_path().string());
    data->match = io::match_frames_to_sfm(data->train, data->model, data->train.frames.size());
  }
  return data.get();
}

#define FT_REQUIRE_REDKITCHEN(var)         \
  const Redkitchen* var = redkitchen();    \
  if (!var) GTEST_SKIP() << "SHARED DATA MISSING: data/7scenes_redkitchen/{sfm,train} not found under " << shared_root()

}  // namespace

class FocusMaskTest : public GpuTest {
 protected:
  struct Warped {
    CameraView view;
    gpu::Buffer validity;
    std::vector<float> validity_host;
  };

  // The frame warped as the buffer fill warps it; only the validity mask and the view matter here.
  Warped warp_frame(const scene::Frame& f, uint32_t target_height, const image::Augmentation& aug) {
    const image::RgbaImage img = io::load_image(f.image_path);
    const image::WarpPlan plan =
        image::plan_warp(img.width, img.height, f.intrinsics(img.width, img.height), target_height, aug);
    Warped w;
    w.view = mapping::warped_view(plan, f.camera_to_world);
    const size_t n = size_t(plan.width) * plan.height;
    gpu::Buffer src = nn::upload_image(ctx(), img);
    gpu::Buffer gray = ctx().create_buffer(n * 4, "gray");
    w.validity = ctx().create_buffer(n * 4, "validity");
    gpu::Stream s(ctx());
    nn::warp_to_gray(s, src, plan, {}, img.mean_gray, {&gray}, {&w.validity});
    s.submit();
    w.validity_host = download(w.validity, n);
    return w;
  }

  std::vector<uint32_t> run_gpu(const mapping::FocusMaskArgs& base, const CameraView& view, const gpu::Buffer& validity) {
    // The mask sits at an odd element offset of a larger buffer: the binding alignment and the
    // fill must touch exactly its cells.
    const uint32_t cells = view.cells(), pad = 3;
    gpu::Buffer mask = ctx().create_buffer((cells + 2 * pad) * 4, "mask");
    std::vector<uint32_t> sentinel(cells + 2 * pad, 0xdeadbeefu);
    ctx().upload(mask, sentinel.data(), sentinel.size() * 4);
    mapping::FocusMaskArgs a = base;
    a.view = view;
    a.validity = {&validity};
    a.mask = {&mask, pad * 4, cells * 4};
    gpu::Stream s(ctx());
    mapping::focus_mask(s, a);
    s.submit();
    std::vector<uint32_t> all(cells + 2 * pad);
    ctx().download(mask, all.data(), all.size() * 4);
    for (uint32_t i = 0; i < pad; ++i) {
      EXPECT_EQ(all[i], 0xdeadbeefu) << "written before the mask";
      EXPECT_EQ(all[pad + cells + i], 0xdeadbeefu) << "written after the mask";
    }
    return {all.begin() + pad, all.begin() + pad + cells};
  }

  // Equal on every cell the reference calls unambiguous; returns the allowed share.
  double expect_matches(const std::vector<uint32_t>& got, const cpu_reference::MaskResult& want, const std::string& what) {
    EXPECT_EQ(got.size(), want.mask.size()) << what;
    size_t wrong = 0, allowed = 0;
    for (size_t c = 0; c < got.size() && c < want.mask.size(); ++c) {
      allowed += got[c];
      if (want.ambiguous[c]) {
        EXPECT_LE(got[c], 1u) << what << " cell " << c;
        continue;
      }
      if (got[c] != want.mask[c] && wrong++ < 5) ADD_FAILURE() << what << ": cell " << c << " got " << got[c] << " want " << want.mask[c];
    }
    EXPECT_EQ(wrong, 0u) << what;
    // A rounding tie within 1e-3 px is rare: a handful of cells per image at most.
    EXPECT_LE(want.ambiguous_cells, 4u) << what;
    return double(allowed) / double(got.size());
  }
};

TEST_F(FocusMaskTest, MatchesBruteForceOnRedkitchenFramesAndKeepsAboutAFifth) {
  FT_REQUIRE_REDKITCHEN(rk);
  mapping::FocusSeeds seeds(ctx(), rk->model);
  ASSERT_EQ(seeds.points(), rk->model.points.size());
  // Unaugmented 640x480 (80 x 60 cells), where the dataset's README states the share (19%).
  double share_sum = 0;
  int frames = 0;
  for (size_t fi : {size_t(0), size_t(77), size_t(160), size_t(333), size_t(499)}) {
    const scene::Frame& f = rk->train.frames[fi];
    const int64_t im = rk->match.model_image_of_frame[fi];
    ASSERT_GE(im, 0);
    const Warped w = warp_frame(f, 480, {});
    ASSERT_EQ(w.view.cells_x(), 80u);
    ASSERT_EQ(w.view.cells_y(), 60u);
    mapping::FocusMaskArgs a;
    a.points = &seeds;
    a.model_image = im;
    const auto got = run_gpu(a, w.view, w.validity);
    const auto want = cpu_reference::focus_mask(cpu_reference::seed_points(rk->model, SeedMode::Observed, im), w.view,
                                               5.0, w.validity_host, SamplingMode::Focus);
    const double share = expect_matches(got, want, f.name);
    share_sum += share;
    ++frames;
    EXPECT_GT(share, 0.02) << f.name;
    std::printf("[ focus   ] %s: %zu observations, %.1f%% of cells allowed at radius 5, %zu ambiguous\n",
                f.name.c_str(), rk->model.images[size_t(im)].observed_points.size(), 100 * share, want.ambiguous_cells);
  }
  const double mean = share_sum / frames;
  std::printf("[ focus   ] mean allowed share %.1f%% over %d frames\n", 100 * mean, frames);
  EXPECT_GT(mean, 0.12);
  EXPECT_LT(mean, 0.26);
}

// All 500 mapping frames at 640x480 without augmentation (validity all 1, so no image is
// loaded): the share of allowed cells the dataset's README states (19% at radius 5).
TEST_F(FocusMaskTest, AllowedShareOverAllRedkitchenFrames) {
  FT_REQUIRE_REDKITCHEN(rk);
  mapping::FocusSeeds seeds(ctx(), rk->model);
  gpu::Buffer validity = upload(std::vector<float>(640 * 480, 1.0f));
  gpu::Buffer mask = ctx().create_buffer(4800 * 4, "mask");
  double sum = 0, lo = 1, hi = 0;
  std::vector<uint32_t> got(4800);
  for (size_t fi = 0; fi < rk->train.frames.size(); ++fi) {
    const scene::Frame& f = rk->train.frames[fi];
    const auto plan = image::plan_warp(640, 480, f.intrinsics(640, 480), 480, {});
    mapping::FocusMaskArgs a;
    a.points = &seeds;
    a.model_image = rk->match.model_image_of_frame[fi];
    a.view = mapping::warped_view(plan, f.camera_to_world);
    a.validity = {&validity};
    a.mask = {&mask};
    gpu::Stream s(ctx());
    mapping::focus_mask(s, a);
    s.submit();
    ctx().download(mask, got.data(), got.size() * 4);
    size_t n = 0;
    for (uint32_t m : got) n += m;
    const double share = n / 4800.0;
    sum += share;
    lo = std::min(lo, share);
    hi = std::max(hi, share);
  }
  const double mean = sum / rk->train.frames.size();
  std::printf("[ focus   ] %zu frames: allowed share mean %.1f%%, min %.1f%%, max %.1f%%\n", rk->train.frames.size(),
              100 * mean, 100 * lo, 100 * hi);
  EXPECT_GT(mean, 0.12);
  EXPECT_LT(mean, 0.26);
}

TEST_F(FocusMaskTest, AugmentedSmallFrameObservedAllVisibleAndUniform) {
  FT_REQUIRE_REDKITCHEN(rk);
  mapping::FocusSeeds seeds(ctx(), rk->model);
  const size_t fi = 250;
  const scene::Frame& f = rk->train.frames[fi];
  const int64_t im = rk->match.model_image_of_frame[fi];
  ASSERT_GE(im, 0);
  // Height 160 * 1.3 = 208 (26 rows), width 277: not a multiple of 8, so the last column's
  // centre (276) is inside and a rotation leaves invalid corners.
  const image::Augmentation aug{1.3, -12.0, 1.0, 1.0};
  const Warped w = warp_frame(f, 160, aug);
  ASSERT_EQ(w.view.height, 208u);
  {
    // The augmented view is the one the pixels moved with: the model's 2D observations, carried
    // through the warp, land on the 3D points projected with the view (a wrong rotation sign
    // would put them tens of pixels off).
    const image::WarpPlan plan = image::plan_warp(640, 480, f.intrinsics(640, 480), 160, aug);
    const Eigen::Matrix2d fwd = plan.inverse_linear.inverse();
    const scene::SfmImage& mi = rk->model.images[size_t(im)];
    std::vector<double> err;
    for (size_t j = 0; j < mi.observed_points.size(); ++j) {
      const Eigen::Vector2d moved = fwd * (mi.observed_xy[j] - plan.inverse_offset);
      const Eigen::Vector3d c = w.view.camera_from_world * rk->model.points[mi.observed_points[j]].homogeneous();
      const Eigen::Vector2d uv(w.view.K.fx * c.x() / c.z() + w.view.K.cx, w.view.K.fy * c.y() / c.z() + w.view.K.cy);
      err.push_back((uv - moved).norm());
    }
    std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
    std::printf("[ focus   ] median reprojection error of %zu observations in the warped image: %.3f px\n", err.size(),
                err[err.size() / 2]);
    EXPECT_LT(err[err.size() / 2], 1.5) << "median reprojection error of the observations in the warped image";
  }
  for (double radius : {5.0, 11.5}) {
    mapping::FocusMaskArgs a;
    a.points = &seeds;
    a.model_image = im;
    a.sampling.radius = radius;
    const auto want = cpu_reference::focus_mask(cpu_reference::seed_points(rk->model, SeedMode::Observed, im), w.view,
                                               radius, w.validity_host, SamplingMode::Focus);
    expect_matches(run_gpu(a, w.view, w.validity), want, "observed, radius " + std::to_string(radius));
  }
  mapping::FocusMaskArgs all;
  all.points = &seeds;
  all.sampling.seeds = SeedMode::AllVisible;
  const auto got_all = run_gpu(all, w.view, w.validity);
  const auto want_all = cpu_reference::focus_mask(rk->model.points, w.view, 5.0, w.validity_host, SamplingMode::Focus);
  const double share_all = expect_matches(got_all, want_all, "all visible");

  mapping::FocusMaskArgs uni;
  uni.sampling.mode = SamplingMode::Uniform;
  const auto got_uni = run_gpu(uni, w.view, w.validity);
  const auto want_uni = cpu_reference::focus_mask({}, w.view, 5.0, w.validity_host, SamplingMode::Uniform);
  EXPECT_EQ(got_uni, want_uni.mask);
  size_t valid = 0, invalid_corner = 0;
  for (uint32_t m : got_uni) valid += m;
  invalid_corner = got_uni[0] == 0 ? 1 : 0;
  EXPECT_EQ(invalid_corner, 1u) << "a corner rotated by 12 degrees comes from outside the frame";
  EXPECT_LT(valid, got_uni.size());
  EXPECT_GT(valid, got_uni.size() * 8 / 10);
  // Every point that projects into the frame covers at least the observed ones, and a
  // focus-allowed cell is always uniform-allowed.
  for (size_t c = 0; c < got_all.size(); ++c) ASSERT_LE(got_all[c], got_uni[c]);
  EXPECT_GT(share_all, 0.2);
}

TEST_F(FocusMaskTest, SyntheticEdgeCases) {
  // 37 x 29 image: 5 x 4 cells, the last row's centre (y = 28) is inside, the last column's
  // (x = 36) too; with 35 x 27 both would fall outside.
  for (uint32_t wpx : {37u, 35u}) {
    CameraView v;
    const uint32_t hpx = wpx - 8;
    v.width = wpx;
    v.height = hpx;
    v.K = {30.0, 31.0, wpx / 2.0, hpx / 2.0};
    Eigen::Matrix3d r = Eigen::AngleAxisd(0.1, Eigen::Vector3d(0.3, -1, 0.2).normalized()).toRotationMatrix();
    v.camera_from_world.leftCols<3>() = r;
    v.camera_from_world.col(3) = Eigen::Vector3d(0.1, -0.2, 0.3);
    scene::SfmModel model;
    model.images.resize(1);
    // Pixels (u, v) at depth z -> world points; then some behind the camera and outside the frame.
    auto world = [&](double u, double vv, double z) {
      const Eigen::Vector3d c((u - v.K.cx) / v.K.fx * z, (vv - v.K.cy) / v.K.fy * z, z);
      return Eigen::Vector3d(r.transpose() * (c - v.camera_from_world.col(3)));
    };
    const double pts[][3] = {{4.2, 4.1, 2}, {20.3, 13.7, 3}, {36.4, 19.9, 1.5}, {0.4, 20.2, 4},
                             {18, 12, -2},  {-1.5, 10, 2},   {10, 30.5, 2},     {wpx + 0.7, 5, 2}, {28.9, 27.6, 0.5}};
    for (const auto& p : pts) {
      model.images[0].observed_points.push_back(uint32_t(model.points.size()));
      model.points.push_back(world(p[0], p[1], p[2]));
    }
    model.points.push_back(world(12, 12, 2));  // observed by nobody: only all-visible sees it
    std::vector<float> validity(size_t(wpx) * hpx, 1.0f);
    validity[size_t(12) * wpx + 12] = 0.0f;  // cell (1, 1)'s centre
    gpu::Buffer vb = upload(validity);
    mapping::FocusSeeds seeds(ctx(), model);
    for (SeedMode mode : {SeedMode::Observed, SeedMode::AllVisible})
      for (double radius : {3.0, 6.0, 40.0, 1e30}) {
        mapping::FocusMaskArgs a;
        a.points = &seeds;
        a.sampling.seeds = mode;
        a.model_image = 0;
        a.sampling.radius = radius;
        const auto want =
            cpu_reference::focus_mask(cpu_reference::seed_points(model, mode, 0), v, radius, validity, SamplingMode::Focus);
        const std::string what = "w " + std::to_string(wpx) + " radius " + std::to_string(radius) +
                                 (mode == SeedMode::Observed ? " observed" : " all");
        expect_matches(run_gpu(a, v, vb), want, what);
        EXPECT_EQ(want.mask[1 * v.cells_x() + 1], 0u) << "invalid centre";
        if (radius > 100) {
          size_t allowed = 0;
          for (uint32_t m : want.mask) allowed += m;
          // Every cell with its centre inside and valid.
          const size_t inside = size_t((wpx - 4 + 7) / 8) * ((hpx - 4 + 7) / 8);
          EXPECT_EQ(allowed, inside - 1) << what;
        }
      }
  }
}

TEST_F(FocusMaskTest, RejectsBadArguments) {
  scene::SfmModel model;
  model.points.push_back({0, 0, 1});
  model.images.resize(1);
  mapping::FocusSeeds seeds(ctx(), model);
  CameraView v;
  v.width = 16;
  v.height = 16;
  v.K = {10, 10, 8, 8};
  gpu::Buffer validity = upload(std::vector<float>(256, 1.0f));
  gpu::Buffer mask = ctx().create_buffer(4 * 4, "mask");
  gpu::Buffer small = ctx().create_buffer(3 * 4, "small mask");
  gpu::Stream s(ctx());
  mapping::FocusMaskArgs a;
  a.points = &seeds;
  a.model_image = 0;
  a.view = v;
  a.validity = {&validity};
  a.mask = {&mask};
  auto a_bad_image = a;
  a_bad_image.model_image = 1;
  EXPECT_THROW(mapping::focus_mask(s, a_bad_image), Error);
  auto a_radius = a;
  a_radius.sampling.radius = 0;
  EXPECT_THROW(mapping::focus_mask(s, a_radius), Error);
  auto a_small = a;
  a_small.mask = {&small};
  EXPECT_THROW(mapping::focus_mask(s, a_small), Error);
  auto a_nopoints = a;
  a_nopoints.points = nullptr;
  EXPECT_THROW(mapping::focus_mask(s, a_nopoints), Error);
  s.submit();
  scene::SfmModel broken = model;
  broken.images[0].observed_points.push_back(1);  // only point 0 exists
  EXPECT_THROW(mapping::FocusSeeds(ctx(), broken), Error);
}

}  // namespace focustune::test
