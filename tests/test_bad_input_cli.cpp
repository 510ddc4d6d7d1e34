// Issue 8's bad-input checklist, as a user meets it: each malformed input given to the command
// gives exit code 3 (bad input), one message naming the file (and line or record) and the
// problem, and no output file. The inputs start from a small valid synthetic scene, broken one way
// per case.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "map/map_file.h"
#include "shared_data.h"
#include "synthetic_scene.h"
#include "test_files.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

class BadInputCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new SyntheticScene(write_synthetic_scene(temp_path("bad_input_scene"), tiny_scene_options()));
  }
  static void TearDownTestSuite() {
    fs::remove_all(scene_->root);
    delete scene_;
  }

  // A fresh copy of the valid scene for one case.
  fs::path copy_scene(const std::string& name) {
    const fs::path dir = temp_path("bad_input_" + name);
    fs::remove_all(dir);
    fs::copy(scene_->root, dir, fs::copy_options::recursive);
    cases_.push_back(dir);
    return dir;
  }
  void TearDown() override {
    for (const fs::path& d : cases_) fs::remove_all(d);
  }

  // `focustune map` of a (broken) copy: exit 3, every phrase in the message, no map written.
  void expect_map_refused(const fs::path& dir, const std::vector<std::string>& phrases, const std::string& extra = "") {
    // `map` loads the backbone's weights before it reads the scene, so without them every case
    // would fail on the weights instead of the broken input.
    if (shared_path("weights/xfeat/xfeat.onnx").empty())
      GTEST_SKIP() << "SHARED DATA MISSING: weights/xfeat/xfeat.onnx under " << shared_root();
    const std::string out = (dir / "out.map").string();
    const CliRun r = run_cli("-q map " + (dir / "train").string() + " " + out + " --sfm " + (dir / "sfm").string() +
                             " --height 48 --buffer 2000 --epochs 1 --batch 256 --head-width 16 " + extra);
    EXPECT_EQ(r.code, 3) << r.output;
    for (const std::string& p : phrases) EXPECT_NE(r.output.find(p), std::string::npos) << "'" << p << "' in: " << r.output;
    EXPECT_FALSE(fs::exists(out));
    for (const auto& e : fs::directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find("out.map"), std::string::npos) << "left behind: " << e.path();
  }

  static SyntheticScene* scene_;
  std::vector<fs::path> cases_;
};

SyntheticScene* BadInputCli::scene_ = nullptr;

const std::string kPose1 = "train/poses/frame-000001.pose.txt";

TEST_F(BadInputCli, PosesWithNanInfOrANonRotation) {
  fs::path d = copy_scene("nan");
  write_bytes((d / kPose1).string(), "1 0 0 0\n0 1 0 nan\n0 0 1 0\n0 0 0 1\n");
  expect_map_refused(d, {(d / kPose1).string() + ":2", "'nan' is not finite"});
  d = copy_scene("inf");
  write_bytes((d / kPose1).string(), "1 0 0 0\n0 1 0 0\n0 0 1 inf\n0 0 0 1\n");
  expect_map_refused(d, {(d / kPose1).string() + ":3", "not finite"});
  d = copy_scene("scaled");
  write_bytes((d / kPose1).string(), "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  expect_map_refused(d, {(d / kPose1).string() + ":1", "rotation row 1 has norm"});
  d = copy_scene("mirror");
  write_bytes((d / kPose1).string(), "1 0 0 0\n0 1 0 0\n0 0 -1 0\n0 0 0 1\n");
  expect_map_refused(d, {(d / kPose1).string() + ":1-3", "reflection"});
}

TEST_F(BadInputCli, MissingOrUnreadableCalibration) {
  fs::path d = copy_scene("nocalib");
  fs::remove(d / "train/calibration/frame-000002.calibration.txt");
  expect_map_refused(d, {"image 'frame-000002.color.png' has no calibration file", (d / "train/calibration").string()});
  d = copy_scene("calibdir");
  // A folder where the file should be: it cannot be read (chmod does not stop root, this does).
  const fs::path c = d / "train/calibration/frame-000002.calibration.txt";
  fs::remove(c);
  fs::create_directory(c);
  expect_map_refused(d, {"frame-000002"});
  d = copy_scene("calibtext");
  write_bytes((d / "train/calibration/frame-000002.calibration.txt").string(), "focal 165\n");
  expect_map_refused(d, {(d / "train/calibration/frame-000002.calibration.txt").string() + ":1", "not a number"});
}

TEST_F(BadInputCli, ImagesAndPosesThatDoNotPair) {
  fs::path d = copy_scene("nopose");
  fs::remove(d / kPose1);
  expect_map_refused(d, {"image 'frame-000001.color.png' has no pose file", (d / "train/poses").string()});
  d = copy_scene("orphan");
  fs::remove(d / "train/rgb/frame-000003.color.png");
  expect_map_refused(d, {"1 of the 4 files in '" + (d / "train/poses").string() + "' have no image",
                         "frame-000003.pose.txt", "3 images"});
}

TEST_F(BadInputCli, ImagesThatDoNotDecodeOrAreEmpty) {
  fs::path d = copy_scene("corrupt");
  const fs::path img = d / "train/rgb/frame-000000.color.png";
  std::string bytes = read_bytes(img.string());
  write_bytes(img.string(), bytes.substr(0, 40));  // the PNG signature and a cut header
  expect_map_refused(d, {"image '" + img.string() + "'", "decode"});
  d = copy_scene("empty_image");
  write_bytes((d / "train/rgb/frame-000002.color.png").string(), "");
  expect_map_refused(d, {"image '" + (d / "train/rgb/frame-000002.color.png").string() + "'"});
}

TEST_F(BadInputCli, EmptyAndMissingFolders) {
  fs::path d = copy_scene("empty_rgb");
  fs::remove_all(d / "train/rgb");
  fs::create_directory(d / "train/rgb");
  expect_map_refused(d, {"no .png/.jpg images in '" + (d / "train/rgb").string() + "'"});
  d = copy_scene("no_poses");
  fs::remove_all(d / "train/poses");
  expect_map_refused(d, {"the poses folder '" + (d / "train/poses").string() + "' does not exist"});
  d = copy_scene("empty_sfm");
  fs::remove_all(d / "sfm");
  fs::create_directory(d / "sfm");
  expect_map_refused(d, {(d / "sfm").string()});
}

TEST_F(BadInputCli, SfmModelsThatAreMalformedOrMatchNoImage) {
  fs::path d = copy_scene("sfm_names");
  // Every image renamed in the model: no mapping frame has its seeds.
  std::string images = read_bytes((d / "sfm/images.txt").string());
  for (size_t at = images.find("frame-"); at != std::string::npos; at = images.find("frame-", at + 6))
    images.replace(at, 6, "photo-");
  write_bytes((d / "sfm/images.txt").string(), images);
  expect_map_refused(d, {"photo-", "frame-000000.color.png"});
  d = copy_scene("sfm_points");
  std::string points = read_bytes((d / "sfm/points3D.txt").string());
  const size_t line = points.find('\n', points.find_first_not_of('#') == 0 ? 0 : points.find("\n1 ") + 1);
  points.insert(line, " x");
  write_bytes((d / "sfm/points3D.txt").string(), points);
  expect_map_refused(d, {(d / "sfm/points3D.txt").string() + ":"});

  const std::string shared_bin = shared_path("data/7scenes_redkitchen/sfm/points3D.bin");
  if (shared_bin.empty()) GTEST_SKIP() << "SHARED DATA MISSING: the redkitchen COLMAP .bin model under " << shared_root();
  d = copy_scene("sfm_bin");
  fs::remove_all(d / "sfm");
  fs::create_directory(d / "sfm");
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin"})
    fs::copy(fs::path(shared_bin).parent_path() / f, d / "sfm" / f);
  const std::string pts = read_bytes((d / "sfm/points3D.bin").string());
  write_bytes((d / "sfm/points3D.bin").string(), pts.substr(0, pts.size() / 2 + 3));
  expect_map_refused(d, {(d / "sfm/points3D.bin").string(), "more bytes, the file has"});
}

// A map file damaged, from a newer version, or made with other backbone weights.
TEST_F(BadInputCli, MapFilesThatAreDamagedNewerOrForOtherWeights) {
  map::Map m;
  m.backbone = "xfeat";
  m.backbone_hash = 12345;  // not XFeat's weights
  m.image_height = 48;
  m.gray_mode = "luma";
  head::HeadSpec spec;
  spec.in_channels = 64;
  spec.width = 16;
  m.clusters.push_back(head::init_head(spec, 3));
  const std::string good = map::encode_map(m);
  const std::string damaged_path = temp_path("damaged.map"), newer_path = temp_path("newer.map");
  std::string damaged = good;
  damaged[damaged.size() / 2] ^= 0x20;
  write_bytes(damaged_path, damaged);
  std::string newer = good;
  newer[8] = 9;
  write_bytes(newer_path, newer);
  for (const std::string& cmd : {"info " + damaged_path, "localize " + damaged_path + " " + scene_->test() + "/rgb --intrinsics 165"}) {
    const CliRun r = run_cli(cmd);
    EXPECT_EQ(r.code, 3) << cmd << ": " << r.output;
    EXPECT_NE(r.output.find(damaged_path), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("checksum"), std::string::npos) << r.output;
  }
  CliRun r = run_cli("info " + newer_path);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("newer"), std::string::npos) << r.output;

  if (shared_path("weights/xfeat/xfeat.onnx").empty())
    GTEST_SKIP() << "SHARED DATA MISSING: weights/xfeat/xfeat.onnx under " << shared_root();
  const std::string other_path = temp_path("other_weights.map");
  write_bytes(other_path, good);
  r = run_cli("eval " + other_path + " " + scene_->test());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("hash"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("xfeat.onnx"), std::string::npos) << r.output;
  for (const std::string& p : {damaged_path, newer_path, other_path}) fs::remove(p);
}

TEST_F(BadInputCli, WeightsOfTheWrongFormatOrArchitecture) {
  const std::string image = scene_->test() + "/rgb/frame-000000.color.png";
  const std::string out = temp_path("wrong_weights.npy");
  // A pose file given as ONNX weights, and an ONNX file given as ACE's torch encoder.
  const std::string not_onnx = scene_->train() + "/poses/frame-000000.pose.txt";
  CliRun r = run_cli("features " + image + " -o " + out + " --weights " + not_onnx);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find(not_onnx), std::string::npos) << r.output;
  const std::string head = shared_path("reference/ace-xfeat-uniform/head.pt");
  const std::string xfeat = shared_path("weights/xfeat/xfeat.onnx");
  if (head.empty() || xfeat.empty()) GTEST_SKIP() << "SHARED DATA MISSING: ACE's head.pt or xfeat.onnx under " << shared_root();
  r = run_cli("features " + image + " -o " + out + " --backbone ace --weights " + xfeat);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find(xfeat), std::string::npos) << r.output;
  // A real torch file of another network: ACE's head where its encoder belongs.
  r = run_cli("features " + image + " -o " + out + " --backbone ace --weights " + head);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find(head), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace focustune::test
