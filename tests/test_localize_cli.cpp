// `focustune localize` and `focustune import-ace` as a user runs them: photos without poses in,
// one line per photo out, the same poses `focustune eval` gives for the same images and map.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "shared_data.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

std::vector<std::vector<std::string>> fields_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::vector<std::string> f;
    for (std::string t; ss >> t;) f.push_back(t);
    if (!f.empty()) rows.push_back(f);
  }
  return rows;
}

class LocalizeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    head_ = shared_path("reference/ace-xfeat-uniform/head.pt");
    weights_ = shared_path("weights/xfeat/xfeat.onnx");
    split_ = shared_root() + "/data/7scenes_redkitchen/test";
    if (head_.empty() || weights_.empty() || shared_path("data/7scenes_redkitchen/test/rgb/frame-000101.color.jpg").empty())
      GTEST_SKIP() << "SHARED DATA MISSING: ACE reference head, XFeat weights or redkitchen test under " << shared_root();
    dir_ = fs::temp_directory_path() / ("focustune_localize_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "photos");
    // Photos without poses or calibration, as a user has them.
    for (const char* f : {"frame-000100.color.jpg", "frame-000101.color.jpg"})
      fs::copy_file(split_ + "/rgb/" + f, dir_ / "photos" / f);
    map_ = (dir_ / "ace.map").string();
    const CliRun r = run_cli("import-ace " + head_ + " " + map_ + " --weights " + weights_);
    ASSERT_EQ(r.code, 0) << r.output;
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  std::string head_, weights_, split_, map_;
  fs::path dir_;
};

TEST_F(LocalizeCli, GivesEvalsPosesForPhotosWithoutPoses) {
  // 240 rows keep the test quick; both commands use the same height.
  const std::string eval_out = (dir_ / "eval.txt").string();
  CliRun r = run_cli("eval " + map_ + " " + split_ + " --weights " + weights_ + " --limit 2 --height 240 --out " + eval_out);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string loc_out = (dir_ / "localize.txt").string(), loc_json = (dir_ / "localize.json").string();
  r = run_cli("localize " + map_ + " " + (dir_ / "photos").string() + " --weights " + weights_ +
              " --intrinsics 525 --height 240 --out " + loc_out + " --json " + loc_json);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("localized"), std::string::npos) << r.output;

  const auto ev = fields_of(eval_out), lo = fields_of(loc_out);
  ASSERT_EQ(ev.size(), 2u);
  ASSERT_EQ(lo.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    ASSERT_EQ(ev[i].size(), 11u);  // name, quaternion, translation, errors, inliers
    ASSERT_EQ(lo[i].size(), 9u);   // name, quaternion, translation, inliers
    EXPECT_EQ(lo[i][0], ev[i][0]);
    for (size_t k = 1; k < 8; ++k) EXPECT_EQ(lo[i][k], ev[i][k]) << "image " << i << " field " << k;
    EXPECT_EQ(lo[i][8], ev[i][10]) << "inliers of image " << i;
    EXPECT_GT(std::stoi(lo[i][8]), 100);
  }
  std::ifstream j(loc_json);
  const std::string json((std::istreambuf_iterator<char>(j)), std::istreambuf_iterator<char>());
  for (const char* key :
       {"\"camera_to_world\": [[", "\"inliers\": ", "\"ms_backbone\"", "\"heads_run\": [0]", "frame-000101.color.jpg"})
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
}

TEST_F(LocalizeCli, BadIntrinsicsAndMissingImagesAreNamed) {
  CliRun r = run_cli("localize " + map_ + " " + (dir_ / "photos").string() + " --intrinsics 525,525,320");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("fx,fy,cx,cy"), std::string::npos) << r.output;
  r = run_cli("localize " + map_ + " " + (dir_ / "photos").string() + " --intrinsics -5");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("positive"), std::string::npos) << r.output;
  const std::string missing = (dir_ / "nope.jpg").string();
  r = run_cli("localize " + map_ + " " + missing + " --intrinsics 525");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find(missing), std::string::npos) << r.output;
  r = run_cli("localize " + map_ + " " + (dir_ / "photos").string());
  EXPECT_EQ(r.code, 2) << r.output;  // --intrinsics is required
}

}  // namespace
}  // namespace focustune::test
