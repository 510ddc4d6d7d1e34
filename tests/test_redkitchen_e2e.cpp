// End to end on real data at a CI budget: `focustune map` on 40 consecutive redkitchen mapping
// frames (60-99) with FocusTune sampling, then `focustune eval` on the 12 query frames that
// follow them (100-111) with a floor on the share within 10cm/5deg, and the C API example on one
// of them. A regression in any stage (backbone, sampling, training, inference, RANSAC) drops the
// share. Measured when the floor was set (lavapipe, 2 cores): 11 of 12 frames within 10cm/5deg,
// median 1.7 deg / 7.6 cm, 110 s for the whole test.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "cli_runner.h"
#include "eval/metrics.h"
#include "example_output.h"
#include "map/map_file.h"
#include "gpu_test.h"
#include "io/ace_dataset.h"
#include "recorded_map.h"
#include "shared_data.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

double json_number(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return -1;
  return std::stod(json.substr(at + key.size() + 4));
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// An ACE split of frames [first, last] of `from`, as links to the shared files.
void link_split(const std::string& from, const fs::path& to, int first, int last) {
  for (const char* sub : {"rgb", "poses", "calibration"}) fs::create_directories(to / sub);
  for (int i = first; i <= last; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame-%06d", i);
    const std::string n(name);
    fs::create_symlink(from + "/rgb/" + n + ".color.jpg", to / "rgb" / (n + ".color.jpg"));
    fs::create_symlink(from + "/poses/" + n + ".pose.txt", to / "poses" / (n + ".pose.txt"));
    fs::create_symlink(from + "/calibration/" + n + ".calibration.txt", to / "calibration" / (n + ".calibration.txt"));
  }
}

TEST(RedkitchenEndToEnd, MapEvalAndCApiAtCiBudget) {
  const std::string scene = shared_root() + "/data/7scenes_redkitchen";
  if (shared_path("data/7scenes_redkitchen/sfm/images.bin").empty() ||
      shared_path("data/7scenes_redkitchen/test/rgb/frame-000111.color.jpg").empty() ||
      shared_path("weights/xfeat/xfeat.onnx").empty())
    GTEST_SKIP() << "SHARED DATA MISSING: data/7scenes_redkitchen or weights/xfeat under " << shared_root();
  const fs::path dir = fs::temp_directory_path() / ("focustune_e2e_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  link_split(scene + "/train", dir / "train", 60, 99);
  link_split(scene + "/test", dir / "test", 100, 111);
  const std::string shared = " --shared " + shared_root();
  const std::string map = (dir / "local.map").string(), stats = (dir / "map.json").string();

  CliRun r = run_cli("--profile map " + (dir / "train").string() + " " + map + " --sfm " + scene + "/sfm" + shared +
                     " --height 240 --radius 2.5 --head-width 128 --buffer 100000 --batch 1024 --epochs 4 --json " + stats);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string st = read_text(stats);
  std::printf("%s", st.c_str());
  EXPECT_EQ(json_number(st, "iterations"), 4 * (100000 / 1024));
  EXPECT_GT(json_number(st, "allowed_cell_fraction"), 0.08);  // ~16% at 2.5 px of 240 rows
  EXPECT_LT(json_number(st, "allowed_cell_fraction"), 0.30);
  EXPECT_LT(json_number(st, "final_loss"), 0.5 * json_number(st, "first_loss"));
  EXPECT_GT(json_number(st, "median_visit_seconds"), 0.0);
  EXPECT_LE(json_number(st, "median_visit_seconds") * (json_number(st, "visits") / 2), json_number(st, "fill_seconds"));
  EXPECT_GT(json_number(st, "median_step_seconds"), 0.0);
  EXPECT_LE(json_number(st, "median_step_seconds") * (json_number(st, "iterations") / 2), json_number(st, "train_seconds"));
  // The memory a run needed: at least the training buffer (100,000 x 64 fp16 features and
  // 12-byte targets), within the CI budget's measured 256 MiB of reserved blocks; the process
  // holds at least what it used of the device (lavapipe's device memory is host memory).
  EXPECT_GE(json_number(st, "peak_device_used_bytes"), 100000.0 * (128 + 12));
  EXPECT_GE(json_number(st, "peak_device_bytes"), json_number(st, "peak_device_used_bytes"));
  EXPECT_LE(json_number(st, "peak_device_bytes"), 512.0 * (1 << 20));
  EXPECT_GT(json_number(st, "peak_host_bytes"), 0.0);
  // --profile: the pipelines' first dispatches (lavapipe's compile at its first use) are part of
  // the fill and the training, and the list of pipelines shows each one's.
  EXPECT_GT(json_number(st, "pipeline_first_dispatch_seconds"), 0.0);
  EXPECT_LT(json_number(st, "pipeline_first_dispatch_seconds"),
            json_number(st, "fill_seconds") + json_number(st, "train_seconds"));
  EXPECT_NE(r.output.find("their first dispatches:"), std::string::npos) << r.output;

  const std::string metrics = (dir / "eval.json").string();
  r = run_cli("eval " + map + " " + (dir / "test").string() + shared + " -v --json " + metrics);
  ASSERT_EQ(r.code, 0) << r.output;
  std::printf("%s", r.output.c_str());
  const std::string m = read_text(metrics);
  EXPECT_EQ(json_number(m, "frames"), 12);
  EXPECT_GE(json_number(m, "pct_10cm_5deg"), 60.0) << m;
  EXPECT_LT(json_number(m, "median_translation_cm"), 15.0) << m;
  EXPECT_GT(json_number(m, "peak_device_bytes"), 0.0);
  EXPECT_LE(json_number(m, "peak_device_bytes"), 300.0 * (1 << 20)) << "localization within 300 MB";

  // The C API example on the first query (5 cm / 1.7 deg when measured), from the map alone: it
  // carries the backbone (fp16, since the features were), and no shared folder is there to fall
  // back on.
  const map::Map written = map::read_map(map);
  ASSERT_TRUE(written.embedded_backbone);
  EXPECT_EQ(written.embedded_backbone->weights->layers.size(), 20u);  // XFeat's descriptor path
  const std::string ppm = (dir / "query.ppm").string();
  ASSERT_TRUE(cv::imwrite(ppm, cv::imread(scene + "/test/rgb/frame-000100.color.jpg", cv::IMREAD_COLOR)));
  r = run_shell("FOCUSTUNE_SHARED=/nonexistent " + std::string(FOCUSTUNE_EXAMPLE_PATH) + " " + map + " " + ppm +
                " 525 525 320 240");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::optional<geometry::Pose> est = example_camera_to_world(r.output);
  ASSERT_TRUE(est) << r.output;
  const scene::Dataset test = io::read_ace_split((dir / "test").string());
  const eval::PoseError err = eval::pose_error(*est, test.frames.at(0).camera_to_world);
  std::printf("C API example: %.2f deg, %.1f cm\n", err.rotation_deg, 100 * err.translation_m);
  EXPECT_LT(err.translation_m, 0.10);
  EXPECT_LT(err.rotation_deg, 5.0);
  fs::remove_all(dir);
}

// The `ci` budget of tools/bench_redkitchen.sh on the whole scene (500 mapping frames, all 300
// queries), FocusTune sampling: measured 45.7% within 5cm/5deg, 69.3% within 10cm/5deg, median
// 1.38 deg / 5.5 cm, about a minute of mapping on lavapipe (uniform sampling: 22.0% / 66.0%);
// seeds 2090 and 2091 gave 30.7% / 65.0% and 44.3% / 65.3%: the floors below hold for all three.
// Under device profiles (tools/test.sh runs this case under two): nvidia-desktop's GPU kernels
// give this map byte for byte; android-baseline-2022 (no fp16 storage, so fp32 features) gives
// 42.3% / 65.0%, median 1.55 deg / 6.1 cm, within the seed spread above. Since maps carry their
// backbone (fp16 here, the features' storage), queries use those rounded weights: 45.3% / 69.0%,
// median 1.36 deg / 5.47 cm (2026-12-17).
TEST(RedkitchenEndToEnd, WholeSceneAtCiBudget) {
  const std::string scene = shared_root() + "/data/7scenes_redkitchen";
  if (shared_path("data/7scenes_redkitchen/sfm/images.bin").empty() ||
      shared_path("data/7scenes_redkitchen/test/rgb/frame-000999.color.jpg").empty() ||
      shared_path("weights/xfeat/xfeat.onnx").empty())
    GTEST_SKIP() << "SHARED DATA MISSING: data/7scenes_redkitchen or weights/xfeat under " << shared_root();
  const fs::path dir = fs::temp_directory_path() / ("focustune_e2e_whole_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string shared = " --shared " + shared_root();
  const std::string map = (dir / "ci.map").string();
  // The same arguments as the ci budget in tools/bench_redkitchen.sh.
  CliRun r = run_cli("map " + scene + "/train " + map + " --sfm " + scene + "/sfm" + shared + " " + kCiBudgetMapFlags +
                     " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  // Byte for byte the map of the build before the refactor into layers (issue 21), where this
  // machine's arithmetic is the one recorded (the refactor changed no computation; a change
  // that does must record the new hash, with the reason, in tests/recorded/ci_map.sha256). The
  // record predates embedded backbones and mapping views: it is of the map less those sections.
  ASSERT_TRUE(map::read_map(map).embedded_backbone);
  ASSERT_EQ(map::read_map(map).views.size(), 1u);
  expect_recorded_ci_map(map, (dir / "ci.heads.map").string());
  const std::string metrics = (dir / "eval.json").string();
  r = run_cli("eval " + map + " " + scene + "/test" + shared + " -q --json " + metrics);
  ASSERT_EQ(r.code, 0) << r.output;
  std::printf("%s", r.output.c_str());
  const std::string m = read_text(metrics);
  EXPECT_EQ(json_number(m, "frames"), 300);
  EXPECT_GE(json_number(m, "pct_5cm_5deg"), 30.0) << m;
  EXPECT_GE(json_number(m, "pct_10cm_5deg"), 55.0) << m;
  EXPECT_LT(json_number(m, "median_translation_cm"), 9.0) << m;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace focustune::test
