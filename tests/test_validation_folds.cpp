// Validation folds (issue 24): the fold plan by hand, the coverage figures by hand, and
// `focustune prepare folds` on the real redkitchen train split and its COLMAP model, checked
// against figures numpy computed from the same pose files (tools/compare_poses.py's definitions).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "common/error.h"
#include "eval/coverage.h"
#include "io/ace_dataset.h"
#include "io/colmap_model.h"
#include "jobs/validation_folds.h"
#include "shared_data.h"
#include "test_files.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> frame_names(const std::vector<int>& numbers) {
  std::vector<std::string> names;
  for (int n : numbers) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "frame-%06d.color.jpg", n);
    names.push_back(buf);
  }
  return names;
}

std::vector<int> range(int first, int last) {
  std::vector<int> r;
  for (int i = first; i <= last; ++i) r.push_back(i);
  return r;
}

std::vector<size_t> indices(size_t first, size_t last) {
  std::vector<size_t> r;
  for (size_t i = first; i <= last; ++i) r.push_back(i);
  return r;
}

// Two recorded stretches of 30 and 10 frames; a gap of 20 with margins of 4.
TEST(ValidationFolds, PlanByHand) {
  std::vector<int> numbers = range(0, 29);
  for (int n : range(100, 109)) numbers.push_back(n);
  const std::vector<std::string> names = frame_names(numbers);
  jobs::FoldOptions o;
  o.gap = 20;
  o.margin = 4;
  const std::vector<jobs::ValidationFold> folds = jobs::plan_validation_folds(names, o);
  ASSERT_EQ(folds.size(), 2u);
  // Segment 1: frames 0-29, the gap is frames 5-24 (centred), queries 9-20.
  EXPECT_EQ(folds[0].segment_first, names[0]);
  EXPECT_EQ(folds[0].segment_last, names[29]);
  EXPECT_EQ(folds[0].queries, indices(9, 20));
  std::vector<size_t> mapping = indices(0, 4);
  for (size_t i : indices(25, 39)) mapping.push_back(i);
  EXPECT_EQ(folds[0].mapping, mapping);
  // Segment 2 (10 frames) is shorter than the gap: all of it is held out, queries 4-5 of it.
  EXPECT_EQ(folds[1].segment_first, names[30]);
  EXPECT_EQ(folds[1].queries, indices(34, 35));
  EXPECT_EQ(folds[1].mapping, indices(0, 29));

  // Blocks of 10 instead of the recorded stretches: four folds.
  o.segment_frames = 10;
  o.gap = 6;
  o.margin = 1;
  const std::vector<jobs::ValidationFold> blocks = jobs::plan_validation_folds(names, o);
  ASSERT_EQ(blocks.size(), 4u);
  EXPECT_EQ(blocks[1].segment_first, names[10]);
  EXPECT_EQ(blocks[1].queries, indices(13, 16));  // the gap is 12-17
  EXPECT_EQ(blocks[1].mapping.size(), names.size() - 6);
  EXPECT_EQ(blocks[3].queries, indices(33, 36));
}

TEST(ValidationFolds, RefusesFoldsWithoutQueriesOrMapping) {
  const std::vector<std::string> names = frame_names(range(0, 29));
  jobs::FoldOptions o;
  o.gap = 8;
  o.margin = 4;  // 8 held out, 4 + 4 margins: nothing to query
  EXPECT_THROW(jobs::plan_validation_folds(names, o), Error);
  o.gap = 0;
  EXPECT_THROW(jobs::plan_validation_folds(names, o), Error);
  o.gap = 100;  // one segment, all of it held out
  o.margin = 2;
  EXPECT_THROW(jobs::plan_validation_folds(names, o), Error);
  o.gap = 10;
  EXPECT_EQ(jobs::plan_validation_folds(names, o).at(0).queries, indices(12, 17));
}

geometry::Pose camera_at(const Eigen::Vector3d& centre, double yaw_deg) {
  geometry::Pose p = geometry::Pose::Identity();
  p.topLeftCorner<3, 3>() = Eigen::AngleAxisd(yaw_deg * 3.14159265358979323846 / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  p.topRightCorner<3, 1>() = centre;
  return p;
}

// Mapping cameras at the origin (yaw 0) and 0.2 m along x (yaw 30 deg), one far away (yaw 3).
TEST(Coverage, ByHand) {
  const std::vector<geometry::Pose> mapping = {camera_at({0, 0, 0}, 0), camera_at({0.2, 0, 0}, 30),
                                               camera_at({5, 0, 0}, 3)};
  const std::vector<geometry::Pose> queries = {
      camera_at({0.1, 0, 0}, 20),   // 0.1 m from both near ones: gaps 20 and 10 -> 10
      camera_at({0, 0.3, 0}, 0),    // 0.3 m from the origin, nothing within 0.25 m
      camera_at({0, 0, 0.05}, -12)  // 0.05 m from the origin (gap 12); 0.206 m from the second (gap 42)
  };
  const std::vector<eval::QueryCoverage> c = eval::query_coverage(mapping, queries);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_NEAR(c[0].nearest_camera_m, 0.1, 1e-12);
  EXPECT_NEAR(c[0].view_gap_deg, 10, 1e-9);
  EXPECT_NEAR(c[1].nearest_camera_m, 0.3, 1e-12);
  EXPECT_EQ(c[1].view_gap_deg, 180);
  EXPECT_NEAR(c[2].nearest_camera_m, 0.05, 1e-12);
  EXPECT_NEAR(c[2].view_gap_deg, 12, 1e-9);
  const eval::CoverageSummary s = eval::summarize_coverage(c);
  EXPECT_EQ(s.queries, 3u);
  EXPECT_NEAR(s.median_nearest_camera_m, 0.1, 1e-12);  // element 1 of 0.05, 0.1, 0.3
  EXPECT_NEAR(s.median_view_gap_deg, 12, 1e-9);        // of 10, 12, 180
  EXPECT_NEAR(s.pct_without_near_camera, 100.0 / 3, 1e-9);
  EXPECT_THROW(eval::query_coverage({}, queries), Error);
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The number after "KEY": at or after `from` in a JSON text.
double json_value(const std::string& json, const std::string& key, size_t from = 0) {
  const size_t at = json.find("\"" + key + "\": ", from);
  if (at == std::string::npos) return -1;
  return std::stod(json.substr(at + key.size() + 4));
}

TEST(PrepareFolds, OnTheRedkitchenTrainSplit) {
  const std::string probe = shared_path("data/7scenes_redkitchen/sfm/images.txt");
  if (probe.empty()) GTEST_SKIP() << "SHARED DATA MISSING: data/7scenes_redkitchen/ under " << shared_root();
  const fs::path scene = fs::path(probe).parent_path().parent_path();
  const fs::path root = temp_path("prepare_folds");
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path out = root / "folds";
  const CliRun r = run_cli("prepare folds '" + (scene / "train").string() + "' '" + out.string() + "' --sfm '" +
                           (scene / "sfm").string() + "' --test-split '" + (scene / "test").string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("5 validation folds"), std::string::npos) << r.output;

  const scene::SfmModel full = io::read_colmap_model((scene / "sfm").string());
  for (int k = 1; k <= 5; ++k) {
    const fs::path fold = out / ("fold-" + std::to_string(k));
    const int base = (2 * k - 2) * 100;  // train's segments start at 0, 200, 400, 600, 800
    const scene::Dataset train = io::read_ace_split((fold / "train").string());
    const scene::Dataset test = io::read_ace_split((fold / "test").string());
    ASSERT_EQ(train.frames.size(), 420u) << fold;
    ASSERT_EQ(test.frames.size(), 60u) << fold;
    EXPECT_EQ(test.frames.front().name, frame_names({base + 20})[0]);
    EXPECT_EQ(test.frames.back().name, frame_names({base + 79})[0]);
    std::set<std::string> mapped;
    for (const scene::Frame& f : train.frames) mapped.insert(f.name);
    for (const std::string& held : frame_names(range(base + 10, base + 89))) EXPECT_FALSE(mapped.count(held)) << held;
    EXPECT_TRUE(mapped.count(frame_names({base + 9})[0]));
    EXPECT_TRUE(mapped.count(frame_names({base + 90})[0]));
    // A query keeps the source frame's pose and image.
    const std::string first = frame_names({base + 20})[0].substr(0, 12);  // "frame-000420"
    EXPECT_EQ(test.frames.front().camera_to_world,
              io::read_pose_file((scene / "train" / "poses" / (first + ".pose.txt")).string()));
    EXPECT_EQ(fs::canonical(test.frames.front().image_path), fs::canonical(scene / "train" / "rgb" / (first + ".color.jpg")));

    // The fold's model: the mapping frames' images, and only points two of them observe.
    const scene::SfmModel sfm = io::read_colmap_model((fold / "sfm").string());
    ASSERT_EQ(sfm.images.size(), 420u);
    std::set<std::string> image_names;
    for (const scene::SfmImage& im : sfm.images) image_names.insert(im.name);
    EXPECT_EQ(image_names, mapped);
    std::vector<std::set<size_t>> seen_by(sfm.points.size());
    for (size_t i = 0; i < sfm.images.size(); ++i)
      for (uint32_t p : sfm.images[i].observed_points) seen_by.at(p).insert(i);
    for (const std::set<size_t>& s : seen_by) EXPECT_GE(s.size(), 2u);
    // Independently: the full model's points that at least two mapping images observe.
    size_t expected_points = 0;
    {
      std::vector<std::set<size_t>> views(full.points.size());
      for (size_t i = 0; i < full.images.size(); ++i)
        if (mapped.count(full.images[i].name))
          for (uint32_t p : full.images[i].observed_points) views[p].insert(i);
      for (const std::set<size_t>& v : views) expected_points += v.size() >= 2;
    }
    EXPECT_EQ(sfm.points.size(), expected_points) << fold;
  }

  // Coverage as numpy computed it from the pose files (median = element n/2 of the sorted values).
  const std::string json = read_text(out / "folds.json");
  const double nearest[5] = {0.095447, 0.208989, 0.196188, 0.100058, 0.104342};
  const double gap[5] = {2.862122, 2.920775, 5.460546, 4.920427, 10.937433};
  const double without[5] = {0, 28.333333, 30, 0, 0};
  size_t from = 0;
  for (int k = 0; k < 5; ++k) {
    from = json.find("\"name\": \"fold-" + std::to_string(k + 1) + "\"", from);
    ASSERT_NE(from, std::string::npos) << json;
    EXPECT_EQ(json_value(json, "mapping_frames", from), 420);
    EXPECT_NEAR(json_value(json, "median_nearest_camera_m", from), nearest[k], 1e-5) << k;
    EXPECT_NEAR(json_value(json, "median_view_gap_deg", from), gap[k], 1e-5) << k;
    EXPECT_NEAR(json_value(json, "pct_without_near_camera", from), without[k], 1e-5) << k;
  }
  const size_t test_at = json.find("\"test_split_coverage\"");
  ASSERT_NE(test_at, std::string::npos);
  EXPECT_NEAR(json_value(json, "median_nearest_camera_m", test_at), 0.146710, 1e-5);
  EXPECT_NEAR(json_value(json, "median_view_gap_deg", test_at), 6.331265, 1e-5);
  EXPECT_NEAR(json_value(json, "pct_without_near_camera", test_at), 6.0, 1e-5);

  // An existing output is kept unless --force.
  const CliRun again = run_cli("prepare folds '" + (scene / "train").string() + "' '" + out.string() + "'");
  EXPECT_EQ(again.code, 3) << again.output;
  EXPECT_TRUE(fs::exists(out / "fold-5" / "sfm"));
  // A gap the margins swallow names the segment.
  const CliRun bad = run_cli("prepare folds '" + (scene / "train").string() + "' '" + (root / "bad").string() +
                             "' --gap 20 --margin 10");
  EXPECT_EQ(bad.code, 3) << bad.output;
  EXPECT_NE(bad.output.find("frame-000000.color.jpg .. frame-000099.color.jpg"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(root / "bad"));
  fs::remove_all(root);
}

}  // namespace
}  // namespace focustune::test
