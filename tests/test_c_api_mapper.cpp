// ft_mapper (include/focustune/focustune.h) as an AR app uses it: the redkitchen mapping frames
// handed over as pixels, poses and SfM observations in memory must give the very map
// `focustune map` writes from the files (the recorded ci-budget hash), which then localizes test
// photos through the same library; bad input is a status and a message, a cancel flag stops it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_runner.h"
#include "eval/metrics.h"
#include "focustune/focustune.h"
#include "io/ace_dataset.h"
#include "io/colmap_model.h"
#include "io/sfm_match.h"
#include "recorded_map.h"
#include "shared_data.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

class CApiMapper : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("focustune_c_api_mapper_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    head_ = shared_path("reference/ace-xfeat-uniform/head.pt");
    weights_ = shared_path("weights/xfeat/xfeat.onnx");
    if (head_.empty() || weights_.empty() || shared_path("data/7scenes_redkitchen/sfm/images.bin").empty())
      GTEST_SKIP() << "SHARED DATA MISSING: ACE reference head, XFeat weights or redkitchen under " << shared_root();
    // The template an app ships for its backbone: any map with the weights inside, here in fp32
    // so that features (and so the map) are exactly those of the ONNX file the command reads.
    template_ = (dir_ / "template.map").string();
    const CliRun r = run_cli("import-ace " + head_ + " " + template_ + " --weights " + weights_ + " --embed-backbone fp32");
    ASSERT_EQ(r.code, 0) << r.output;
    ASSERT_EQ(ft_context_create(nullptr, 1, &ctx_), FT_OK) << ft_last_error();
    ft_map* t = nullptr;
    ASSERT_EQ(ft_map_load(ctx_, template_.c_str(), &t), FT_OK) << ft_last_error();
    ASSERT_EQ(ft_mapper_create(ctx_, t, &mapper_), FT_OK) << ft_last_error();
    ft_map_destroy(t);  // the mapper keeps what it needs
  }
  void TearDown() override {
    ft_mapper_destroy(mapper_);
    ft_context_destroy(ctx_);
    fs::remove_all(dir_);
  }

  // Frames [0, count) of the train split (all when count is 0) as an app holds them: RGB pixels,
  // intrinsics, camera-to-world poses and, with the model, the points each frame observes.
  void add_train_frames(size_t count, bool with_points) {
    const std::string scene = shared_root() + "/data/7scenes_redkitchen";
    const scene::Dataset train = io::read_ace_split(scene + "/train");
    std::vector<int32_t> model_image(train.frames.size(), -1);
    scene::SfmModel model;
    if (with_points) {
      model = io::read_colmap_model(scene + "/sfm");
      model_image = io::match_frames_to_sfm(train, model, train.frames.size()).model_image_of_frame;
      std::vector<double> xyz;
      for (const Eigen::Vector3d& p : model.points) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
      ASSERT_EQ(ft_mapper_set_points(mapper_, xyz.data(), model.points.size()), FT_OK) << ft_last_error();
    }
    const size_t n = count ? count : train.frames.size();
    for (size_t i = 0; i < n; ++i) {
      const scene::Frame& f = train.frames[i];
      cv::Mat rgb;
      cv::cvtColor(cv::imread(f.image_path, cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
      ASSERT_FALSE(rgb.empty()) << f.image_path;
      ft_mapping_frame frame{};
      frame.image = {rgb.data, uint32_t(rgb.cols), uint32_t(rgb.rows), rgb.step[0], FT_PIXELS_RGB8};
      const geometry::Intrinsics K = f.intrinsics(uint32_t(rgb.cols), uint32_t(rgb.rows));
      frame.intrinsics = {K.fx, K.fy, K.cx, K.cy};
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) frame.camera_to_world[4 * r + c] = f.camera_to_world(r, c);
      if (with_points) {
        const std::vector<uint32_t>& seen = model.images.at(size_t(model_image[i])).observed_points;
        frame.observed_points = seen.data();
        frame.observed_count = uint32_t(seen.size());
      }
      ASSERT_EQ(ft_mapper_add_frame(mapper_, &frame), FT_OK) << ft_last_error();
    }
  }

  // `focustune map` flags ("--height 240 --radius 2.5 ...") through ft_mapper_set.
  void set_flags(const std::string& flags) {
    std::istringstream words(flags);
    for (std::string flag, value; words >> flag >> value;)
      ASSERT_EQ(ft_mapper_set(mapper_, flag.c_str(), value.c_str()), FT_OK) << flag << ": " << ft_last_error();
  }

  fs::path dir_;
  std::string head_, weights_, template_;
  ft_context* ctx_ = nullptr;
  ft_mapper* mapper_ = nullptr;
};

struct Progress {
  uint64_t fill_calls = 0, train_calls = 0, last_train_done = 0, train_total = 0;
  int* cancel_after_fill = nullptr;  // set: the callback raises the cancel flag at the first fill report
};

void on_progress(void* user, const char* phase, uint64_t done, uint64_t total) {
  Progress& p = *static_cast<Progress*>(user);
  if (std::string(phase) == "fill") {
    ++p.fill_calls;
    if (p.cancel_after_fill) *p.cancel_after_fill = 1;
  } else {
    ++p.train_calls;
    p.last_train_done = done;
    p.train_total = total;
  }
}

// The whole scene at the ci budget (RedkitchenEndToEnd.WholeSceneAtCiBudget maps it with the
// command): the same settings through ft_mapper_set, the frames and observations from memory.
TEST_F(CApiMapper, MapsTheCiBudgetSceneFromMemoryExactlyAsTheCommandDoes) {
  add_train_frames(0, true);
  set_flags(kCiBudgetMapFlags);
  const std::string path = (dir_ / "from_memory.map").string();
  Progress progress;
  const int cancel = 0;
  ft_map* made = nullptr;
  ASSERT_EQ(ft_mapper_run(mapper_, path.c_str(), on_progress, &progress, &cancel, &made), FT_OK) << ft_last_error();
  EXPECT_GT(progress.fill_calls, 100u);
  EXPECT_EQ(progress.last_train_done, progress.train_total);
  EXPECT_GT(progress.train_total, 0u);
  expect_recorded_ci_map(path, (dir_ / "from_memory.heads.map").string());

  // The map in memory localizes test photos handed over as pixels: every 10th of the 300.
  ASSERT_NE(made, nullptr);
  ft_localizer* loc = nullptr;
  ASSERT_EQ(ft_localizer_create(ctx_, made, nullptr, &loc), FT_OK) << ft_last_error();
  ft_map_destroy(made);
  const scene::Dataset test = io::read_ace_split(shared_root() + "/data/7scenes_redkitchen/test");
  size_t within = 0, tried = 0;
  for (size_t i = 0; i < test.frames.size(); i += 10, ++tried) {
    const scene::Frame& f = test.frames[i];
    cv::Mat rgb;
    cv::cvtColor(cv::imread(f.image_path, cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
    const ft_image image{rgb.data, uint32_t(rgb.cols), uint32_t(rgb.rows), rgb.step[0], FT_PIXELS_RGB8};
    const geometry::Intrinsics K = f.intrinsics(uint32_t(rgb.cols), uint32_t(rgb.rows));
    const ft_intrinsics k{K.fx, K.fy, K.cx, K.cy};
    ft_pose pose;
    ASSERT_EQ(ft_localize(loc, &image, &k, &pose), FT_OK) << ft_last_error();
    geometry::Pose est;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) est(r, c) = pose.camera_to_world[4 * r + c];
    const eval::PoseError e = eval::pose_error(est, f.camera_to_world);
    within += pose.success && e.translation_m < 0.10 && e.rotation_deg < 5.0;
  }
  ft_localizer_destroy(loc);
  std::printf("ft_mapper map: %zu of %zu test frames within 10cm/5deg\n", within, tried);
  // The command's map of these settings: 69.3% of all 300 within 10cm/5deg.
  EXPECT_GE(within, tried / 2) << within << " of " << tried;
}

TEST_F(CApiMapper, BadInputGivesAStatusAndAMessage) {
  ft_mapping_frame frame{};
  std::vector<uint8_t> px(64 * 48 * 3, 90);
  frame.image = {px.data(), 64, 48, 64 * 3, FT_PIXELS_RGB8};
  frame.intrinsics = {50, 50, 32, 24};
  for (int i = 0; i < 4; ++i) frame.camera_to_world[5 * i] = 1;
  ft_mapping_frame nan_pose = frame;
  nan_pose.camera_to_world[3] = std::nan("");
  EXPECT_EQ(ft_mapper_add_frame(mapper_, &nan_pose), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(ft_last_error()).find("pose is not finite"), std::string::npos) << ft_last_error();
  ft_mapping_frame sheared = frame;
  sheared.camera_to_world[1] = 0.5;
  EXPECT_EQ(ft_mapper_add_frame(mapper_, &sheared), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(ft_last_error()).find("not orthonormal"), std::string::npos) << ft_last_error();
  ft_mapping_frame short_stride = frame;
  short_stride.image.stride_bytes = 10;
  EXPECT_EQ(ft_mapper_add_frame(mapper_, &short_stride), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(ft_last_error()).find("stride"), std::string::npos) << ft_last_error();
  const uint32_t seen[] = {0, 7};
  ft_mapping_frame observes = frame;
  observes.observed_points = seen;
  observes.observed_count = 2;
  EXPECT_EQ(ft_mapper_add_frame(mapper_, &observes), FT_ERROR_INVALID_ARGUMENT);  // no points yet
  const double xyz[] = {0, 0, 1, 1, 0, 1};
  ASSERT_EQ(ft_mapper_set_points(mapper_, xyz, 2), FT_OK);
  EXPECT_EQ(ft_mapper_add_frame(mapper_, &observes), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(ft_last_error()).find("observes point 7 of 2"), std::string::npos) << ft_last_error();

  EXPECT_EQ(ft_mapper_set(mapper_, "epochs", "many"), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(ft_last_error()).find("--epochs takes a whole number"), std::string::npos) << ft_last_error();
  EXPECT_EQ(ft_mapper_set(mapper_, "no-such-setting", "1"), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(ft_mapper_set(mapper_, "--sfm", "/data/sfm"), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(ft_last_error()).find("names a file"), std::string::npos) << ft_last_error();
  EXPECT_EQ(ft_mapper_run(nullptr, nullptr, nullptr, nullptr, nullptr, nullptr), FT_ERROR_INVALID_ARGUMENT);
  // No frame yet: nothing to map.
  EXPECT_EQ(ft_mapper_run(mapper_, nullptr, nullptr, nullptr, nullptr, nullptr), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(ft_last_error()).find("no mapping frame"), std::string::npos) << ft_last_error();

  // A map without embedded weights cannot be a template.
  const std::string bare = (dir_ / "bare.map").string();
  ASSERT_EQ(run_cli("import-ace " + head_ + " " + bare + " --weights " + weights_ + " --embed-backbone off").code, 0);
  ft_map* bare_map = nullptr;
  ft_mapper* other = nullptr;
  ASSERT_EQ(ft_map_load(ctx_, bare.c_str(), &bare_map), FT_OK) << ft_last_error();
  EXPECT_EQ(ft_mapper_create(ctx_, bare_map, &other), FT_ERROR_UNSUPPORTED);
  EXPECT_NE(std::string(ft_last_error()).find("focustune embed"), std::string::npos) << ft_last_error();
  EXPECT_EQ(other, nullptr);
  ft_map_destroy(bare_map);
}

// A flag raised from another thread (here: the progress callback) stops the run before any file
// is written; a file already there stays as it was.
TEST_F(CApiMapper, CancelStopsTheRunAndLeavesTheFileAlone) {
  add_train_frames(4, false);
  set_flags("--height 120 --buffer 2000 --epochs 1 --head-width 64");
  const std::string path = (dir_ / "kept.map").string();
  ASSERT_TRUE(std::ofstream(path) << "an earlier map");
  int cancel = 0;
  Progress progress;
  progress.cancel_after_fill = &cancel;
  ft_map* made = nullptr;
  EXPECT_EQ(ft_mapper_run(mapper_, path.c_str(), on_progress, &progress, &cancel, &made), FT_ERROR_INTERRUPTED);
  EXPECT_NE(std::string(ft_last_error()).find("interrupted"), std::string::npos) << ft_last_error();
  EXPECT_EQ(made, nullptr);
  EXPECT_EQ(progress.fill_calls, 1u);
  std::ifstream in(path);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), "an earlier map");

  // Uniform sampling (no points were given), run to the end: the map localizes nothing yet
  // (4 frames, one epoch), but it is a map, in memory and in the file.
  cancel = 0;
  progress.cancel_after_fill = nullptr;
  ASSERT_EQ(ft_mapper_run(mapper_, path.c_str(), on_progress, &progress, &cancel, &made), FT_OK) << ft_last_error();
  ASSERT_NE(made, nullptr);
  EXPECT_EQ(ft_map_heads(made), 1u);
  EXPECT_EQ(ft_map_image_height(made), 120u);
  ft_map_destroy(made);
  const map::Map written = map::read_map(path);
  EXPECT_EQ(written.metadata.at("sampling"), "uniform");
  EXPECT_EQ(written.metadata.at("images"), "4");
}

}  // namespace
}  // namespace focustune::test
