// Query-time head inference and the evaluation loop (src/localize). Inference is checked against
// the double-precision CPU head on random descriptors; the loop is checked end to end with ACE's
// own reference head (../shared/reference/ace-xfeat-uniform), whose per-frame poses we compare
// against ACE's output for the same frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "common/error.h"
#include "common/shared_data.h"
#include "common/stopwatch.h"
#include "common/version.h"
#include "cpu_reference/head.h"
#include "gpu_test.h"
#include "io/ace_head_file.h"
#include "io/ace_dataset.h"
#include "io/image_file.h"
#include "io/pose_file.h"
#include "jobs/evaluate.h"
#include "localize/head_inference.h"
#include "localize/localizer.h"
#include "shared_data.h"
#include "jobs/head_sources.h"

namespace focustune {
namespace {

class Evaluate : public test::GpuTest {
 protected:
  // Random descriptors of `cells` cells, channel-major like the backbone's output; the reference
  // wants one row per cell.
  void check_inference(const head::HeadParams& h, uint32_t cells, uint32_t seed, double tolerance) {
    const uint32_t c = h.spec.input_channels();
    std::mt19937 rng(seed);
    std::normal_distribution<float> nd(0.0f, 1.0f);
    std::vector<float> cm(size_t(c) * cells), rows(size_t(c) * cells);
    for (uint32_t ch = 0; ch < c; ++ch)
      for (uint32_t i = 0; i < cells; ++i) {
        const float v = nd(rng);
        cm[size_t(ch) * cells + i] = v;
        rows[size_t(i) * c + ch] = v;
      }
    const cpu_reference::HeadActivations ref = cpu_reference::head_forward(h, rows, cells);

    localize::HeadInference inf(ctx(), h);
    const gpu::Buffer features = upload(cm);
    gpu::Stream s(ctx());
    inf.forward(s, {&features}, nn::DType::F32, cells);
    s.submit();
    const std::vector<float> raw = inf.download_raw();
    const std::vector<double> scene = inf.download_scene_coordinates();
    ASSERT_EQ(raw.size(), ref.raw.size());
    ASSERT_EQ(scene.size(), ref.scene.size());
    double worst = 0;
    for (size_t i = 0; i < raw.size(); ++i)
      worst = std::max(worst, std::abs(raw[i] - ref.raw[i]) / std::max(1.0, std::abs(ref.raw[i])));
    for (size_t i = 0; i < scene.size(); ++i)
      worst = std::max(worst, std::abs(scene[i] - ref.scene[i]) / std::max(1.0, std::abs(ref.scene[i])));
    EXPECT_LT(worst, tolerance) << cells << " cells";
  }
};

TEST_F(Evaluate, HeadInferenceMatchesReferenceWithProjection) {
  head::HeadSpec spec;
  spec.in_channels = 13;
  spec.width = 36;
  spec.blocks = 2;
  head::HeadParams h = head::init_head(spec, 7);
  h.mean = {0.5, -1.0, 2.0};
  check_inference(h, 127, 1, 1e-5);
}

TEST_F(Evaluate, HeadInferenceMatchesReferenceIdentitySkip) {
  head::HeadSpec spec;
  spec.in_channels = 20;
  spec.width = 20;
  spec.blocks = 0;
  spec.homogeneous = false;
  check_inference(head::init_head(spec, 3), 13, 2, 1e-5);
}

TEST_F(Evaluate, HeadInferenceMatchesReferenceWithTail) {
  // A tuned backbone tail (map --tune-backbone) reads channel-major 3x3 patches.
  head::HeadSpec spec;
  spec.in_channels = 12;
  spec.tail_inputs = 9 * 12;
  spec.width = 24;
  head::HeadParams h = head::init_head(spec, 5);
  h.mean = {0.1, 0.2, -0.3};
  check_inference(h, 77, 4, 1e-5);
  spec.width = 12;  // identity skip behind the tail
  check_inference(head::init_head(spec, 6), 19, 5, 1e-5);
}

TEST_F(Evaluate, HeadInferenceMatchesReferenceAceHead) {
  const std::string path = test::shared_path("reference/ace-xfeat-uniform/head.pt");
  if (path.empty())
    GTEST_SKIP() << "SHARED DATA MISSING: reference/ace-xfeat-uniform/head.pt under " << test::shared_root();
  check_inference(io::load_ace_head(path), 131, 3, 1e-4);
}

TEST_F(Evaluate, HeadInferenceRejectsMismatchedLayers) {
  head::HeadSpec spec;
  spec.in_channels = 8;
  spec.width = 16;
  head::HeadParams h = head::init_head(spec, 1);
  h.layers.pop_back();
  EXPECT_THROW({ localize::HeadInference inf(ctx(), h); }, Error);
}

// ACE's reference head on the first frames of 7-Scenes redkitchen test: our poses must be as good
// as ACE's (it gets 93.7% within 10cm/5deg over all 300 frames) and close to ACE's own.
TEST_F(Evaluate, AceReferenceHeadOnRedkitchen) {
  const std::string head_path = test::shared_path("reference/ace-xfeat-uniform/head.pt");
  const std::string ace_poses = test::shared_path("reference/ace-xfeat-uniform/poses_test.txt");
  const std::string weights = test::shared_path("weights/xfeat/xfeat.onnx");
  const std::string split = test::shared_root() + "/data/7scenes_redkitchen/test";
  if (head_path.empty() || ace_poses.empty() || weights.empty() ||
      test::shared_path("data/7scenes_redkitchen/test/rgb/frame-000100.color.jpg").empty())
    GTEST_SKIP() << "SHARED DATA MISSING: ACE reference head, its poses, XFeat weights or redkitchen test under "
                 << test::shared_root();

  localize::HeadSource source = jobs::head_source_from_ace_head(head_path, "xfeat");
  jobs::choose_backbone_weights(source, "", [&] { return weights; });
  const scene::Dataset dataset = io::read_ace_split(split);
  jobs::EvaluateOptions opt;
  opt.limit = 10;
  const auto t0 = std::chrono::steady_clock::now();
  const jobs::EvaluationResult r = jobs::evaluate(ctx(), source, dataset, opt);
  const double seconds = seconds_since(t0);
  ASSERT_EQ(r.frames.size(), 10u);

  std::map<std::string, io::PoseRecord> ace;
  for (const io::PoseRecord& p : io::read_pose_file_ace(ace_poses)) ace[p.name] = p;
  std::vector<double> diffs_cm;
  int good = 0;
  for (const jobs::FrameResult& f : r.frames) {
    if (f.error.translation_m < 0.10 && f.error.rotation_deg < 5) ++good;
    ASSERT_TRUE(ace.count(f.record.name)) << f.record.name << " not in ACE's poses";
    const io::PoseRecord& a = ace[f.record.name];
    const eval::PoseError d = eval::pose_error(f.record.camera_to_world, a.camera_to_world);
    diffs_cm.push_back(100 * d.translation_m);
    std::printf("  %s: ours %.2f deg %.2f cm %u inliers | ACE %.2f deg %.2f cm %u inliers | diff %.2f cm %.2f deg\n",
                f.record.name.c_str(), f.error.rotation_deg, 100 * f.error.translation_m, f.record.inliers,
                a.rotation_error_deg, 100 * a.translation_error_m, a.inliers, 100 * d.translation_m, d.rotation_deg);
  }
  std::sort(diffs_cm.begin(), diffs_cm.end());
  const double median_diff = diffs_cm[diffs_cm.size() / 2];
  const eval::Accuracy& acc = r.accuracy;
  std::printf("  %zu frames: %.0f%% 10cm/5deg, %.0f%% 5cm/5deg, %.0f%% 2cm/2deg, %.0f%% 1cm/1deg, median %.2f deg "
              "%.2f cm; median diff to ACE %.2f cm\n"
              "  per frame (median ms): load %.1f, backbone %.1f, head %.1f, ransac %.1f; total %.1f s\n",
              acc.frames, acc.pct_10cm_5deg, acc.pct_5cm_5deg, acc.pct_2cm_2deg, acc.pct_1cm_1deg,
              acc.median_rotation_deg, acc.median_translation_cm, median_diff, r.median.load_ms,
              r.median.backbone_ms, r.median.head_ms, r.median.ransac_ms, seconds);
  EXPECT_GE(good, 8);
  EXPECT_LT(median_diff, 2.0);
  const std::string json = jobs::metrics_json(r);
  EXPECT_NE(json.find("\"focustune\": \"" + std::string(version_string()) + "\""), std::string::npos) << json;
  for (const char* key : {"\"frames\": 10", "median_rotation_deg", "median_translation_cm", "pct_10cm_5deg",
                          "pct_5cm_5deg", "pct_2cm_2deg", "pct_1cm_1deg", "ms_backbone", "ms_head", "ms_ransac"})
    EXPECT_NE(json.find(key), std::string::npos) << key;
}

// An ensemble keeps the pose of the head with the most inliers: ACE's reference head next to an
// untrained one must win, with exactly the pose it gives alone (same RANSAC seed).
TEST_F(Evaluate, EnsemblePicksTheHeadWithMostInliers) {
  const std::string head_path = test::shared_path("reference/ace-xfeat-uniform/head.pt");
  const std::string weights = test::shared_path("weights/xfeat/xfeat.onnx");
  const std::string image = test::shared_path("data/7scenes_redkitchen/test/rgb/frame-000100.color.jpg");
  if (head_path.empty() || weights.empty() || image.empty())
    GTEST_SKIP() << "SHARED DATA MISSING: ACE reference head, XFeat weights or redkitchen test under "
                 << test::shared_root();
  const scene::Dataset dataset = io::read_ace_split(test::shared_root() + "/data/7scenes_redkitchen/test");
  const scene::Frame& frame = dataset.frames.at(0);
  const image::RgbaImage img = io::load_image(frame.image_path);
  const geometry::Intrinsics K = frame.intrinsics(img.width, img.height);

  localize::HeadSource alone = jobs::head_source_from_ace_head(head_path, "xfeat");
  jobs::choose_backbone_weights(alone, "", [&] { return weights; });
  localize::Localizer single(ctx(), alone);
  const localize::Localization a = single.localize(img, K);
  ASSERT_TRUE(a.success);
  EXPECT_GT(a.backbone_ms, 0.0);  // the device-time split of the one submit
  EXPECT_GT(a.head_ms, 0.0);

  localize::HeadSource pair = alone;
  head::HeadParams untrained = head::init_head(alone.heads[0].spec, 7);
  untrained.mean = alone.heads[0].mean;
  pair.heads.insert(pair.heads.begin(), untrained);
  localize::Localizer ensemble(ctx(), pair);
  ASSERT_EQ(ensemble.heads(), 2u);
  const localize::Localization e = ensemble.localize(img, K);
  ASSERT_EQ(e.head_inliers.size(), 2u);
  std::printf("  inliers: untrained %u, ACE %u (alone %u)\n", e.head_inliers[0], e.head_inliers[1], a.inliers);
  EXPECT_EQ(e.head, 1u);
  EXPECT_EQ(e.head_inliers[1], a.inliers);
  EXPECT_LT(e.head_inliers[0], a.inliers / 10);
  EXPECT_EQ(e.inliers, a.inliers);
  EXPECT_TRUE(e.success);
  EXPECT_EQ((e.camera_to_world - a.camera_to_world).cwiseAbs().maxCoeff(), 0.0);
  const eval::PoseError err = eval::pose_error(e.camera_to_world, frame.camera_to_world);
  EXPECT_LT(err.translation_m, 0.10);
  EXPECT_LT(err.rotation_deg, 5.0);
}

}  // namespace
}  // namespace focustune
