// Pose files and accuracy metrics: hand-computed cases, a round trip, and ACE's own output for
// the redkitchen test split re-scored against the ground truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "common/error.h"
#include "eval/metrics.h"
#include "eval/segments.h"
#include "io/ace_dataset.h"
#include "io/pose_file.h"
#include "shared_data.h"
#include "test_files.h"

namespace focustune::test {
namespace {

geometry::Pose pose(const Eigen::Matrix3d& r, const Eigen::Vector3d& centre) {
  geometry::Pose p = geometry::Pose::Identity();
  p.topLeftCorner<3, 3>() = r;
  p.topRightCorner<3, 1>() = centre;
  return p;
}

TEST(Metrics, HandComputedErrorsAndShares) {
  const geometry::Pose gt = pose(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix(), {1, 2, 3});
  // 3 deg about another axis and 4 cm along x.
  const geometry::Pose est = pose(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                                      Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                                  {1.04, 2, 3});
  const eval::PoseError e = eval::pose_error(est, gt);
  EXPECT_NEAR(e.rotation_deg, 3.0, 1e-9);
  EXPECT_NEAR(e.translation_m, 0.04, 1e-12);

  // Five frames: medians are the sorted element n/2 (the third).
  const std::vector<eval::PoseError> errs{{0.5, 0.005}, {1.5, 0.015}, {3, 0.04}, {6, 0.03}, {INFINITY, INFINITY}};
  const eval::Accuracy a = eval::summarize(errs);
  EXPECT_EQ(a.frames, 5u);
  EXPECT_DOUBLE_EQ(a.median_rotation_deg, 3);
  EXPECT_DOUBLE_EQ(a.median_translation_cm, 3);
  EXPECT_DOUBLE_EQ(a.pct_10cm_5deg, 60);  // frames 1-3 (frame 4 fails 5 deg)
  EXPECT_DOUBLE_EQ(a.pct_5cm_5deg, 60);
  EXPECT_DOUBLE_EQ(a.pct_2cm_2deg, 40);
  EXPECT_DOUBLE_EQ(a.pct_1cm_1deg, 20);
  // Strictly below the thresholds: exactly 5 cm is not within 5 cm.
  EXPECT_DOUBLE_EQ(eval::summarize({{1, 0.05}}).pct_5cm_5deg, 0);
}

TEST(PoseFile, RoundTripKeepsPosesAndConvertsToWorldToCamera) {
  std::vector<io::PoseRecord> recs;
  for (int i = 0; i < 4; ++i)
    recs.push_back({"seq/frame-" + std::to_string(i) + ".png",
                    pose(Eigen::AngleAxisd(0.7 * i + 0.1, Eigen::Vector3d(1, -2, 0.5 * i).normalized()).toRotationMatrix(),
                         {0.1 * i, -1, 2}),
                    0.25 * i, 0.01 * i, uint32_t(100 * i)});
  const std::string path = temp_path("poses.txt");
  io::write_pose_file(path, recs);
  const auto back = io::read_pose_file_ace(path);
  ASSERT_EQ(back.size(), recs.size());
  for (size_t i = 0; i < recs.size(); ++i) {
    EXPECT_EQ(back[i].name, recs[i].name);
    EXPECT_LT((back[i].camera_to_world - recs[i].camera_to_world).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(back[i].inliers, recs[i].inliers);
    EXPECT_DOUBLE_EQ(back[i].rotation_error_deg, recs[i].rotation_error_deg);
  }
  // The file holds world-to-camera: a camera at (0,0,5) looking down +z has t = (0,0,-5).
  const std::string line = io::format_pose_record({"a", pose(Eigen::Matrix3d::Identity(), {0, 0, 5}), 0, 0, 7});
  EXPECT_EQ(line, "a 1 0 0 0 -0 -0 -5 0 0 7");
  write_bytes(path, "frame.png 1 0 0 0 0 0\n");
  try {
    io::read_pose_file_ace(path);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":1"), std::string::npos) << e.what();
  }
  write_bytes(path, "ok.png 1 0 0 0 0 0 0 0 0 1\nbad.png 2 0 0 0 0 0 0 0 0 1\n");
  try {
    io::read_pose_file_ace(path);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":2"), std::string::npos) << e.what();
  }
  write_bytes(path, "far.png 1 0 0 0 1e308 0 0 0 0 1\n");
  try {
    io::read_pose_file_ace(path);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":1: a translation component '1e308' is beyond"), std::string::npos)
        << e.what();
  }
  std::remove(path.c_str());
}

// ACE's poses for the 300 test frames (shared/reference), scored by us against the ground truth:
// the per-frame errors ACE wrote and the published summary must come out again.
TEST(Metrics, ReproduceAcesScoresOfItsRedkitchenPoses) {
  const std::string poses = shared_path("reference/ace-xfeat-uniform/poses_test.txt");
  const std::string test_dir = shared_root() + "/data/7scenes_redkitchen/test";
  if (poses.empty() || shared_path("data/7scenes_redkitchen/test/poses/frame-000100.pose.txt").empty())
    GTEST_SKIP() << "SHARED DATA MISSING: the ACE reference poses or the redkitchen test split under " << shared_root();
  const auto recs = io::read_pose_file_ace(poses);
  const scene::Dataset test = io::read_ace_split(test_dir);
  ASSERT_EQ(recs.size(), 300u);
  std::vector<eval::PoseError> errs;
  double worst_r = 0, worst_t = 0;
  for (const auto& r : recs) {
    const auto it = std::find_if(test.frames.begin(), test.frames.end(), [&](const scene::Frame& f) { return f.name == r.name; });
    ASSERT_NE(it, test.frames.end()) << r.name;
    const eval::PoseError e = eval::pose_error(r.camera_to_world, it->camera_to_world);
    worst_r = std::max(worst_r, std::abs(e.rotation_deg - r.rotation_error_deg));
    worst_t = std::max(worst_t, std::abs(e.translation_m - r.translation_error_m));
    errs.push_back(e);
  }
  // ACE computed in float32 from a ground truth whose rotations are orthonormal to ~1e-3.
  EXPECT_LT(worst_r, 0.05) << "deg";
  EXPECT_LT(worst_t, 1e-4) << "m";
  const eval::Accuracy a = eval::summarize(errs);
  EXPECT_NEAR(a.pct_5cm_5deg, 74.0, 0.4);
  EXPECT_NEAR(a.pct_10cm_5deg, 93.7, 0.4);
  EXPECT_NEAR(a.pct_2cm_2deg, 51.7, 0.4);
  EXPECT_NEAR(a.pct_1cm_1deg, 16.3, 0.4);
  EXPECT_NEAR(a.median_rotation_deg, 0.58, 0.01);
  EXPECT_NEAR(a.median_translation_cm, 1.90, 0.01);
}

// Segments by hand: frames 100-103 are one recorded stretch and 500-501 another (the default
// splits where the frame number jumps), seq-02/ starts a third; with --segment-frames 3 the
// blocks are positions 0-2, 3-5 and 6.
TEST(Segments, SplitWhereFrameNumbersJumpOrFoldersChangeAndInFixedBlocks) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::string> names = {"frame-000100.color.png", "frame-000101.color.png", "frame-000102.color.png",
                                          "frame-000103.color.png", "frame-000500.color.png", "frame-000501.color.png",
                                          "seq-02/frame-000502.color.png"};
  // (rotation deg, translation m): within 5 cm, within 10 cm only, failed, ...
  const std::vector<eval::PoseError> errors = {{1, 0.01}, {1, 0.07}, {inf, inf}, {1, 0.03},
                                               {6, 0.01}, {1, 0.08}, {0.5, 0.005}};
  const std::vector<eval::SegmentAccuracy> runs = eval::segment_accuracy(names, errors, 0);
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].first, names[0]);
  EXPECT_EQ(runs[0].last, names[3]);
  EXPECT_EQ(runs[0].accuracy.frames, 4u);
  EXPECT_DOUBLE_EQ(runs[0].accuracy.pct_10cm_5deg, 75.0);
  EXPECT_DOUBLE_EQ(runs[0].accuracy.pct_5cm_5deg, 50.0);
  EXPECT_DOUBLE_EQ(runs[0].accuracy.median_translation_cm, 7.0);  // element 2 of 1, 3, 7, inf
  EXPECT_EQ(runs[1].first, names[4]);
  EXPECT_EQ(runs[1].accuracy.frames, 2u);
  EXPECT_DOUBLE_EQ(runs[1].accuracy.pct_10cm_5deg, 50.0);  // 6 deg fails the rotation test
  EXPECT_DOUBLE_EQ(runs[1].accuracy.pct_5cm_5deg, 0.0);
  EXPECT_EQ(runs[2].first, names[6]);
  EXPECT_DOUBLE_EQ(runs[2].accuracy.pct_1cm_1deg, 100.0);
  const eval::SegmentAccuracy* worst = eval::worst_segment(runs);
  ASSERT_NE(worst, nullptr);
  EXPECT_EQ(worst->first, names[4]);

  const std::vector<eval::SegmentAccuracy> blocks = eval::segment_accuracy(names, errors, 3);
  ASSERT_EQ(blocks.size(), 3u);
  EXPECT_EQ(blocks[0].last, names[2]);
  EXPECT_EQ(blocks[1].first, names[3]);
  EXPECT_EQ(blocks[1].last, names[5]);
  EXPECT_EQ(blocks[2].accuracy.frames, 1u);
  EXPECT_NEAR(blocks[0].accuracy.pct_10cm_5deg, 200.0 / 3, 1e-12);
  EXPECT_NEAR(blocks[1].accuracy.pct_10cm_5deg, 200.0 / 3, 1e-12);
  // Blocks 0 and 1 tie at 10 cm (2 of 3) and at 5 cm (1 of 3): the earlier is the worst.
  EXPECT_EQ(eval::worst_segment(blocks), &blocks[0]);

  EXPECT_TRUE(eval::segment_accuracy({}, {}, 0).empty());
  EXPECT_EQ(eval::worst_segment({}), nullptr);
  EXPECT_THROW(eval::segment_accuracy(names, {}, 0), Error);
  // Names without numbers: one segment.
  EXPECT_EQ(eval::segment_accuracy({"a.png", "b.png"}, {{1, 0.01}, {1, 0.01}}, 0).size(), 1u);
}

}  // namespace
}  // namespace focustune::test
