// Mapping end to end on a scene the test renders itself (tests/synthetic_scene.h), where the
// ground truth is exact: the trained head's scene coordinates must reproject onto their cells in
// held-out views, far better than the untrained head's, and RANSAC must recover those views'
// poses from them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>

#include "backbone/backbone.h"
#include "cli_runner.h"
#include "common/error.h"
#include "common/numeric.h"
#include "common/statistics.h"
#include "common/stopwatch.h"
#include "eval/metrics.h"
#include "gpu_test.h"
#include "head/head_spec.h"
#include "image/image.h"
#include "io/ace_dataset.h"
#include "io/colmap_model.h"
#include "io/image_file.h"
#include "localize/head_inference.h"
#include "localize/localizer.h"
#include "map/map_file.h"
#include "mapping/map_scene.h"
#include "mapping/map_settings.h"
#include "nn/ops/image_warp.h"
#include "pose/ransac.h"
#include "shared_data.h"
#include "synthetic_scene.h"
#include "test_files.h"
#include "tiny_map.h"
#include "jobs/map_job.h"
#include "jobs/head_sources.h"
#include "io/backbone_weights_file.h"

namespace focustune::test {

namespace fs = std::filesystem;

namespace {

using Clock = SteadyClock;

struct HeldOut {
  std::vector<double> reprojection_px;  // every cell of every frame; +inf behind the camera
  std::vector<double> frame_median_px;
  std::vector<double> dx, dy;           // signed residuals of the cells in front of the camera
  std::vector<eval::PoseError> pose;    // per frame, when asked for; inf when RANSAC found nothing
  double median_px() const { return median(reprojection_px); }
  double share_below(double px) const {
    size_t n = 0;
    for (double e : reprojection_px) n += e < px;
    return reprojection_px.empty() ? 0 : double(n) / double(reprojection_px.size());
  }
};

// Backbone + head on each frame at `height` rows (no augmentation), as jobs::evaluate runs
// them; every cell's prediction is projected with the frame's true pose and the resized image's
// intrinsics and compared with the cell centre (8x + 4, 8y + 4).
HeldOut run_head(gpu::Context& ctx, backbone::Backbone& net, const head::HeadParams& params, const scene::Dataset& ds,
                 uint32_t height, bool estimate_poses) {
  localize::HeadInference head(ctx, params);
  HeldOut out;
  for (const scene::Frame& frame : ds.frames) {
    const image::RgbaImage img = io::load_image(frame.image_path);
    const image::WarpPlan plan =
        image::plan_warp(img.width, img.height, frame.intrinsics(img.width, img.height), height, image::Augmentation{});
    const VkDeviceSize pixels = VkDeviceSize(plan.width) * plan.height;
    const backbone::FeatureSize fsz = net.feature_size(plan.height, plan.width);
    const uint32_t cells = fsz.height * fsz.width;
    const VkDeviceSize fbytes = VkDeviceSize(net.channels()) * cells * nn::dtype_bytes(net.feature_dtype());
    gpu::Buffer gray = ctx.create_buffer(pixels * 4, "synthetic gray");
    gpu::Buffer mask = ctx.create_buffer(pixels * 4, "synthetic mask");
    gpu::Buffer features = ctx.create_buffer(fbytes, "synthetic features");
    const gpu::Buffer rgba = nn::upload_image(ctx, img);
    {
      gpu::Stream s(ctx);
      nn::warp_to_gray(s, rgba, plan, net.gray_conversion(), img.mean_gray, {&gray, 0, pixels * 4},
                          {&mask, 0, pixels * 4});
      net.forward(s, {&gray, 0, pixels * 4}, plan.height, plan.width, {&features, 0, fbytes});
      s.submit();
    }
    {
      gpu::Stream s(ctx);
      head.forward(s, {&features, 0, fbytes}, net.feature_dtype(), cells);
      s.submit();
    }
    const std::vector<double> scene = head.download_scene_coordinates();

    const geometry::Pose truth = plan.warp_pose(frame.camera_to_world);
    const Eigen::Matrix3d r_cw = truth.topLeftCorner<3, 3>().transpose();
    const Eigen::Vector3d centre = truth.topRightCorner<3, 1>();
    const geometry::Intrinsics& K = plan.intrinsics;
    pose::Correspondences corr;
    std::vector<double> frame_errors;
    for (uint32_t y = 0; y < fsz.height; ++y)
      for (uint32_t x = 0; x < fsz.width; ++x) {
        const size_t c = size_t(y) * fsz.width + x;
        const Eigen::Vector3d X(scene[c * 3], scene[c * 3 + 1], scene[c * 3 + 2]);
        const Eigen::Vector2d pixel(8.0 * x + 4.0, 8.0 * y + 4.0);
        const Eigen::Vector3d xc = r_cw * (X - centre);
        double err = std::numeric_limits<double>::infinity();
        if (X.allFinite() && xc.z() > 1e-6) {
          const Eigen::Vector2d r = Eigen::Vector2d(K.fx * xc.x() / xc.z() + K.cx, K.fy * xc.y() / xc.z() + K.cy) - pixel;
          err = r.norm();
          out.dx.push_back(r.x());
          out.dy.push_back(r.y());
        }
        frame_errors.push_back(err);
        corr.pixels.push_back(pixel);
        corr.points.push_back(X);
      }
    out.frame_median_px.push_back(median(frame_errors));
    out.reprojection_px.insert(out.reprojection_px.end(), frame_errors.begin(), frame_errors.end());
    if (estimate_poses) {
      geometry::Pose estimate = geometry::Pose::Identity();
      pose::RansacStats stats;
      pose::estimate_pose(corr, K, pose::RansacOptions{}, &estimate, &stats);
      const double inf = std::numeric_limits<double>::infinity();
      out.pose.push_back(stats.hypotheses > 0 ? eval::pose_error(estimate, truth) : eval::PoseError{inf, inf});
    }
  }
  return out;
}

}  // namespace

// ---- the scene itself, on the CPU: files in the layouts the readers expect, exact geometry ----

TEST(SyntheticScene, FilesReadBackWithTheRenderedGeometry) {
  SyntheticSceneOptions o;
  o.mapping_frames = 6;
  o.test_frames = 2;
  o.points = 1500;
  o.supersample = 1;
  const std::string root = temp_path("synthetic_files");
  const SyntheticScene scene = write_synthetic_scene(root, o);

  const scene::Dataset train = io::read_ace_split(scene.train());
  const scene::Dataset test = io::read_ace_split(scene.test());
  ASSERT_EQ(train.frames.size(), 6u);
  ASSERT_EQ(test.frames.size(), 2u);
  const scene::SfmModel model = io::read_colmap_model(scene.sfm(), io::ColmapFormat::Text);
  ASSERT_EQ(model.images.size(), 6u);
  ASSERT_EQ(model.cameras.size(), 1u);
  EXPECT_EQ(model.cameras[0].K.fx, o.K.fx);
  EXPECT_EQ(model.cameras[0].K.fy, o.K.fy);
  EXPECT_EQ(model.cameras[0].K.cx, o.K.cx);
  EXPECT_EQ(model.cameras[0].K.cy, o.K.cy);
  size_t observations = 0;
  for (size_t i = 0; i < train.frames.size(); ++i) {
    const scene::Frame& f = train.frames[i];
    EXPECT_FALSE(f.principal_point_is_centre);
    EXPECT_EQ(f.K.fx, o.K.fx);
    EXPECT_EQ(f.K.fy, o.K.fy);
    EXPECT_EQ(f.K.cx, o.K.cx);
    EXPECT_EQ(f.K.cy, o.K.cy);
    EXPECT_LE((f.camera_to_world - scene.train_poses[i]).cwiseAbs().maxCoeff(), 1e-12);
    // COLMAP's world-to-camera quaternion must come back as the same camera-to-world pose.
    EXPECT_EQ(model.images[i].name, f.name);
    EXPECT_LE((model.images[i].camera_to_world - f.camera_to_world).cwiseAbs().maxCoeff(), 1e-9);
    const image::RgbaImage img = io::load_image(f.image_path);
    EXPECT_EQ(img.width, o.width);
    EXPECT_EQ(img.height, o.height);
    // Plenty of texture: the gray values spread.
    double s = 0, s2 = 0;
    for (uint32_t p : img.pixels) {
      const double g = ((p & 255) + ((p >> 8) & 255) + ((p >> 16) & 255)) / 3.0;
      s += g;
      s2 += g * g;
    }
    const double n = double(img.pixels.size());
    EXPECT_GT(std::sqrt(s2 / n - (s / n) * (s / n)), 20.0) << f.name;
    // Each observation is its point projected with the read pose and K, in front of the camera.
    const scene::SfmImage& im = model.images[i];
    const Eigen::Matrix3d r_cw = im.camera_to_world.topLeftCorner<3, 3>().transpose();
    const Eigen::Vector3d c = im.camera_to_world.topRightCorner<3, 1>();
    for (size_t k = 0; k < im.observed_points.size(); ++k) {
      const Eigen::Vector3d xc = r_cw * (model.points[im.observed_points[k]] - c);
      ASSERT_GT(xc.z(), 0.0);
      const Eigen::Vector2d uv(o.K.fx * xc.x() / xc.z() + o.K.cx, o.K.fy * xc.y() / xc.z() + o.K.cy);
      EXPECT_LE((uv - im.observed_xy[k]).norm(), 1e-6);
    }
    observations += im.observed_points.size();
  }
  // About 70 points per square metre, a few square metres in view, some hidden by the boxes.
  EXPECT_EQ(observations, scene.observations);
  EXPECT_GT(observations / 6, 40u);

  // The renderer against hand geometry: a camera at the room centre looking along +z (the
  // identity pose) hits the wall z = +2 at distance 2 through the principal point, and a ray
  // straight down hits the floor at 1.5.
  const SyntheticRoom room(o.seed);
  EXPECT_NEAR(room.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1)), 2.0, 1e-12);
  EXPECT_NEAR(room.cast(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 1, 0)), 1.5, 1e-12);
  // The low box's top (y = 0.7) seen from above its centre.
  EXPECT_NEAR(room.cast(Eigen::Vector3d(1.35, -1, -1.3), Eigen::Vector3d(0, 1, 0)), 1.7, 1e-12);
  fs::remove_all(root);
}

// ---- mapping on it: XFeat features, focus sampling, a tiny budget ----

class MapSyntheticTest : public GpuTest {
 protected:
  void SetUp() override {
    GpuTest::SetUp();
    weights_ = shared_path("weights/xfeat/xfeat.onnx");
    if (weights_.empty()) GTEST_SKIP() << "SHARED DATA MISSING: weights/xfeat/xfeat.onnx under " << shared_root();
    root_ = temp_path("synthetic_map");
    const auto t0 = Clock::now();
    scene_ = write_synthetic_scene(root_, SyntheticSceneOptions{});
    std::printf("[ scene   ] %zu mapping + %zu held-out views of %ux%u, %zu observations, rendered in %.1f s\n",
                scene_.train_poses.size(), scene_.test_poses.size(), scene_.width, scene_.height,
                scene_.observations, seconds_since(t0));
  }
  void TearDown() override {
    if (!root_.empty()) fs::remove_all(root_);
    GpuTest::TearDown();
  }

  mapping::MapOptions options(mapping::SamplingMode sampling) {
    mapping::MapOptions o;
    o.input.scene = scene_.train();
    o.input.sfm = scene_.sfm();
    o.out = root_ + "/scene.map";
    o.sampling.mode = sampling;
    o.backbone.weights = weights_;
    o.backbone.precision = nn::Precision::Auto;
    o.fill.height = kHeight;
    // The budget: 94 visits (three passes with augmentation) of 128 cells, 690 iterations of
    // 512 on a 64-wide head, about a minute on lavapipe with 2 cores. The head then reprojects
    // to about 10 px on mapping and held-out views alike (the residuals are not biased: their
    // medians are 1-2 px): underfitted, since ACE's real budget is ~25k iterations of 5120, but
    // twenty times better than the untrained head. More iterations (920) or a wider batch
    // (1024) did not move it below 9 px.
    o.fill.buffer = 12000;
    o.sampling.samples_per_image = 128;
    o.training.epochs = 30;
    o.training.batch = 512;
    o.training.head_width = 64;
    o.seed = 2089;
    return o;
  }

  // Maps, then runs the trained head and an untrained one (ACE's initialisation with the run's
  // seed and the map's mean) on the held-out views.
  void map_and_check(mapping::SamplingMode sampling, double max_median_px) {
    const mapping::MapOptions o = options(sampling);
    auto t0 = Clock::now();
    const mapping::MapStats st = jobs::map_scene(ctx(), o).mapping;
    std::printf("[ map     ] %s: %llu visits, %llu instances, allowed %.3f, %llu iterations, loss %.2f -> %.2f, "
                "valid %.3f, fill %.1f s, train %.1f s\n",
                mapping::setting_text(o, "sampling").c_str(), (unsigned long long)st.visits, (unsigned long long)st.instances,
                st.allowed_cell_fraction, (unsigned long long)st.iterations, st.first_loss, st.final_loss,
                st.valid_fraction, st.fill_seconds, st.train_seconds);
    ASSERT_EQ(st.images, scene_.train_poses.size());
    ASSERT_EQ(st.instances, o.fill.buffer);
    // The median visit and iteration: positive, and at least half the visits (iterations) take as
    // long, all within the fill's (training's) wall time.
    EXPECT_GT(st.median_visit_seconds, 0.0);
    EXPECT_LE(st.median_visit_seconds * double((st.visits + 1) / 2), st.fill_seconds);
    EXPECT_GT(st.median_step_seconds, 0.0);
    EXPECT_LE(st.median_step_seconds * double((st.iterations + 1) / 2), st.train_seconds);

    const map::Map m = map::read_map(o.out);
    ASSERT_EQ(m.clusters.size(), 1u);
    auto net = backbone::create_backbone(ctx(), {"xfeat", weights_, nn::Precision::Auto, io::load_backbone_weights("xfeat", weights_)});
    ASSERT_EQ(m.backbone_hash, net->weights_hash());
    const scene::Dataset test = io::read_ace_split(scene_.test());
    ASSERT_EQ(test.frames.size(), scene_.test_poses.size());

    t0 = Clock::now();
    const HeldOut trained = run_head(ctx(), *net, m.clusters[0], test, m.image_height, true);
    head::HeadParams untrained = head::init_head(m.clusters[0].spec, o.seed);
    untrained.mean = m.clusters[0].mean;
    const HeldOut initial = run_head(ctx(), *net, untrained, test, m.image_height, false);
    std::vector<double> rot, trans;
    for (const eval::PoseError& e : trained.pose) {
      rot.push_back(e.rotation_deg);
      trans.push_back(e.translation_m * 100);
    }
    std::printf("[ heldout ] %zu views: median reprojection %.2f px (frame medians %.2f .. %.2f; median residual "
                "%.2f, %.2f), %.0f%% of cells < 5 px; untrained %.1f px; pose median %.3f deg, %.2f cm, worst %.3f deg, %.2f cm (%.1f s)\n",
                test.frames.size(), trained.median_px(),
                *std::min_element(trained.frame_median_px.begin(), trained.frame_median_px.end()),
                *std::max_element(trained.frame_median_px.begin(), trained.frame_median_px.end()),
                median(trained.dx), median(trained.dy), 100 * trained.share_below(5), initial.median_px(), median(rot), median(trans),
                *std::max_element(rot.begin(), rot.end()), *std::max_element(trans.begin(), trans.end()),
                seconds_since(t0));

    EXPECT_LT(trained.median_px(), max_median_px);
    // Every held-out view is learnt, not just most cells of some of them.
    EXPECT_LT(*std::max_element(trained.frame_median_px.begin(), trained.frame_median_px.end()), 2.5 * max_median_px);
    // The untrained head predicts roughly the mean for every cell: about 220 px off here.
    EXPECT_GT(initial.median_px(), 8 * max_median_px);
    EXPECT_LT(median(rot), kMaxMedianRotationDeg);
    EXPECT_LT(median(trans), kMaxMedianTranslationCm);
  }

  static constexpr uint32_t kHeight = 120;  // of 150 rendered rows: a non-integer resize
  // Measured at this budget: 3-6 degrees, 6-14 cm (the head is underfitted, see options()).
  static constexpr double kMaxMedianRotationDeg = 10.0;
  static constexpr double kMaxMedianTranslationCm = 30.0;

  std::string weights_, root_;
  SyntheticScene scene_;
};

// Measured: 9-11 px median on held-out views (frame medians 6-19 px).
TEST_F(MapSyntheticTest, FocusHeadReprojectsHeldOutViews) { map_and_check(mapping::SamplingMode::Focus, 16.0); }

// --max-lr reaches the optimiser: with a peak learning rate of 1e-12 the head a map stores is
// ACE's initialisation with the run's seed, to the last fp16 bit (AdamW moves no weight by more
// than lr per step); at ACE's 5e-3 the same run moves it.
TEST_F(TinyMapTest, PeakLearningRateReachesTheOptimiser) {
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  const auto largest_change = [&](double max_lr) {
    o.training.max_lr = max_lr;
    jobs::map_scene(ctx(), o).mapping;
    const map::Map m = map::read_map(o.out);
    EXPECT_EQ(m.metadata.at("max_lr"), max_lr == 0.005 ? "0.005" : "1e-12");
    const head::HeadParams init = head::init_head(m.clusters.at(0).spec, o.seed);
    double change = 0;
    for (size_t i = 0; i < init.layers.size(); ++i) {
      const std::vector<float> w0 = round_to_half(init.layers[i].weight);
      const std::vector<float>& w = m.clusters[0].layers.at(i).weight;
      EXPECT_EQ(w.size(), w0.size());
      for (size_t k = 0; k < std::min(w.size(), w0.size()); ++k) change = std::max(change, double(std::fabs(w[k] - w0[k])));
    }
    return change;
  };
  EXPECT_EQ(largest_change(1e-12), 0.0);
  EXPECT_GT(largest_change(0.005), 1e-3);
}

TEST(TrainingDiverged, MeansAFinalLossOverTenTimesTheFirstOrNotFinite) {
  EXPECT_FALSE(mapping::training_diverged(19.3, 3.6));  // the ci budget on redkitchen
  EXPECT_FALSE(mapping::training_diverged(19.3, 193));
  EXPECT_TRUE(mapping::training_diverged(19.3, 194));
  EXPECT_TRUE(mapping::training_diverged(18.1, 1.38e6));  // redkitchen, batch 1024, 3,900 iterations
  EXPECT_TRUE(mapping::training_diverged(19.3, std::numeric_limits<double>::quiet_NaN()));
  EXPECT_TRUE(mapping::training_diverged(19.3, std::numeric_limits<double>::infinity()));
}

// A diverged training writes its map and stats (to look at) but fails the command, saying what to
// change; the same run at ACE's learning rate does not.
TEST_F(TinyMapTest, OverflowingTrainingFailsTheCommandAndSaysWhy) {
  const std::string map = scene_.root + "/diverged.map", json = scene_.root + "/diverged.json";
  const std::string args = "-q --shared " + shared_root() + " map " + scene_.train() + " " + map + " --sfm " +
                           scene_.sfm() + " --height 48 --buffer 2000 --samples-per-image 64 --epochs 10 --batch 256"
                           " --head-width 16 --json " + json;
  // At an absurd peak learning rate the weights overflow: no map can hold them, and the error says
  // why. (Finite divergence, exit 1 with the map kept, is training_diverged()'s unit tests: since
  // the fix of head_loss.comp no setting of this tiny scene diverges without overflowing.)
  CliRun r = run_cli(args + " --max-lr 1000");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("training diverged: the head's weights are no longer finite"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("lower --max-lr (now 1000)"), std::string::npos) << r.output;
  for (const auto& e : fs::directory_iterator(scene_.root))
    EXPECT_NE(e.path().filename().string().rfind("diverged.map", 0), 0u) << e.path() << ": nothing is written";
  r = run_cli(args);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(read_bytes(json).find("\"diverged\": false"), std::string::npos) << read_bytes(json);
}

// The first test frame of the tiny scene localized with `source`: every cell gets a finite
// scene coordinate.
static void expect_first_test_frame_localizes(gpu::Context& ctx, const SyntheticScene& scene,
                                              const localize::HeadSource& source) {
  localize::Localizer localizer(ctx, source);
  const scene::Dataset test = io::read_ace_split(scene.test());
  ASSERT_FALSE(test.frames.empty());
  const image::RgbaImage img = io::load_image(test.frames[0].image_path);
  const localize::Localization l = localizer.localize(img, test.frames[0].intrinsics(img.width, img.height));
  ASSERT_EQ(l.scene_coordinates.size(), size_t(l.cells_x) * l.cells_y * 3);
  EXPECT_GT(l.cells_x * l.cells_y, 0u);
  for (double v : l.scene_coordinates) ASSERT_TRUE(std::isfinite(v));
}

// The multi-scale XFeat backbone end to end: the map records it, its head takes 192 channels,
// and the one Localizer builds the same backbone from the map and localizes with it.
TEST_F(TinyMapTest, MultiscaleBackboneMapsAndLocalizes) {
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  o.backbone.name = "xfeat-multiscale";
  jobs::map_scene(ctx(), o).mapping;
  const map::Map m = map::read_map(o.out);
  EXPECT_EQ(m.backbone, "xfeat-multiscale");
  EXPECT_EQ(m.clusters.at(0).spec.in_channels, 192u);
  localize::HeadSource source = localize::head_source_from_map(o.out);
  jobs::choose_backbone_weights(source, "", [&] { return weights_; });
  expect_first_test_frame_localizes(ctx(), scene_, source);
  // The plain XFeat backbone's 64-d features do not fit this head.
  source.backbone.name = "xfeat";
  EXPECT_THROW(localize::Localizer(ctx(), source), Error);
}

// --tune-backbone end to end: the head carries XFeat's fusion.1 and fusion.2 as its tail, started
// from XFeat's own weights (a peak learning rate of 1e-12 leaves them as they are, to the fp16
// bit) and moved by training at the default; the map records the setting, is version 2, and the
// one Localizer runs the backbone up to the tail and localizes with it.
TEST_F(TinyMapTest, TunedBackboneTailStartsFromXFeatAndLocalizes) {
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  o.training.tune_backbone = true;
  o.training.max_lr = 1e-12;
  jobs::map_scene(ctx(), o).mapping;
  const auto xfeat = io::load_backbone_weights("xfeat", weights_);
  const backbone::TailWeights tw = backbone::tail_weights("xfeat", *xfeat);
  map::Map m = map::read_map(o.out);
  ASSERT_EQ(m.clusters.size(), 1u);
  const head::HeadSpec& spec = m.clusters[0].spec;
  EXPECT_EQ(spec.tail_inputs, 576u);
  EXPECT_EQ(spec.in_channels, 64u);
  EXPECT_EQ(m.metadata.at("tune_backbone"), "true");
  EXPECT_EQ(m.metadata.at("tune_lr_scale"), "0.1");
  EXPECT_EQ(m.clusters[0].layer("tail.0").weight, round_to_half(tw.first));
  EXPECT_EQ(m.clusters[0].layer("tail.1").bias, round_to_half(tw.second_bias));

  o.training.max_lr = 0.005;
  jobs::map_scene(ctx(), o).mapping;
  m = map::read_map(o.out);
  double moved = 0;
  const std::vector<float>& w = m.clusters[0].layer("tail.0").weight;
  for (size_t k = 0; k < w.size(); ++k) moved = std::max(moved, double(std::fabs(w[k] - tw.first[k])));
  EXPECT_GT(moved, 1e-3) << "training moves the tail";

  localize::HeadSource source = localize::head_source_from_map(o.out);
  jobs::choose_backbone_weights(source, "", [&] { return weights_; });
  expect_first_test_frame_localizes(ctx(), scene_, source);
  // The untuned map of the same run has no tail and records no such setting.
  o.training.tune_backbone = false;
  jobs::map_scene(ctx(), o).mapping;
  const map::Map plain = map::read_map(o.out);
  EXPECT_FALSE(plain.clusters[0].spec.has_tail());
  EXPECT_EQ(plain.metadata.count("tune_backbone"), 0u);
  EXPECT_EQ(plain.metadata.count("tune_lr_scale"), 0u);
  // Multi-scale XFeat has no tail to tune (nor has ACE's encoder): the run says so before filling.
  o.training.tune_backbone = true;
  o.backbone.name = "xfeat-multiscale";
  EXPECT_THROW(jobs::map_scene(ctx(), o), Error);
}

}  // namespace focustune::test
