// `focustune prepare`: tiny raw datasets in each published layout (7-Scenes, 12-Scenes, Cambridge
// Landmarks, a COLMAP project) written here with known numbers, converted by the command, and
// read back with the readers `map` and `eval` use (read_ace_split, read_colmap_model); the COLMAP
// text writer's round trip; the known-poses seed model on the real redkitchen frames.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "expect_error.h"
#include "io/ace_dataset.h"
#include "io/colmap_model.h"
#include "io/colmap_writer.h"
#include "io/sfm_match.h"
#include "io/twelvescenes_dataset.h"
#include "shared_data.h"
#include "test_files.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  write_bytes(p.string(), text);
}

// A small image whose pixels tell the frames apart (so copies can be compared byte for byte).
void write_image(const fs::path& p, int width, int height, int seed) {
  fs::create_directories(p.parent_path());
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(x * 7 + seed), uchar(y * 11), uchar(seed * 13));
  ASSERT_TRUE(cv::imwrite(p.string(), img)) << p;
}

// Frame i's camera-to-world pose: a rotation about a frame-dependent axis, digits everywhere.
geometry::Pose pose_of(int i) {
  geometry::Pose p = geometry::Pose::Identity();
  p.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3 + 0.17 * i, Eigen::Vector3d(1, 2, 3 + i).normalized()).toRotationMatrix();
  p.topRightCorner<3, 1>() = Eigen::Vector3d(0.5 * i + 0.123456789, -1.25 + 0.001 * i, 2.0 / (i + 3));
  return p;
}


double pose_diff(const geometry::Pose& a, const geometry::Pose& b) { return (a - b).cwiseAbs().maxCoeff(); }

std::vector<std::string> names_of(const scene::Dataset& ds) {
  std::vector<std::string> n;
  for (const scene::Frame& f : ds.frames) n.push_back(f.name);
  return n;
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

fs::path fresh_dir(const std::string& tag) {
  const fs::path d = temp_path("prepare_" + tag);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// No staging or moved-aside folders left beside an output.
void expect_no_leftovers(const fs::path& parent) {
  for (const fs::directory_entry& e : fs::directory_iterator(parent)) {
    const std::string n = e.path().filename().string();
    EXPECT_FALSE(contains(n, ".tmp-") || contains(n, ".old-")) << "left behind: " << e.path();
  }
}

// ---- 7-Scenes ----

// seq-01..03 with two frames each; frame (s, k) has pose_of(10 s + k).
fs::path write_7scenes(const fs::path& root) {
  const fs::path raw = root / "chess";
  for (int s = 1; s <= 3; ++s)
    for (int k = 0; k < 2; ++k) {
      char stem[64];
      std::snprintf(stem, sizeof stem, "seq-%02d/frame-%06d", s, k);
      write_image(raw / (std::string(stem) + ".color.png"), 8, 6, 10 * s + k);
      write_file(raw / (std::string(stem) + ".pose.txt"), io::format_pose_file(pose_of(10 * s + k)));
      write_file(raw / (std::string(stem) + ".depth.png"), "not read");
    }
  write_file(raw / "TrainSplit.txt", "sequence1\nsequence3\n");
  write_file(raw / "TestSplit.txt", "sequence2\n");
  return raw;
}

TEST(Prepare, SevenScenesToAceSplits) {
  const fs::path root = fresh_dir("7s");
  const fs::path raw = write_7scenes(root);
  const fs::path out = root / "out";
  const CliRun r = run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(out));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "train 4 frames, test 2 frames")) << r.output;

  const scene::Dataset train = io::read_ace_split((out / "train").string());
  const scene::Dataset test = io::read_ace_split((out / "test").string());
  EXPECT_EQ(names_of(train), (std::vector<std::string>{"seq-01-frame-000000.color.png", "seq-01-frame-000001.color.png",
                                                        "seq-03-frame-000000.color.png", "seq-03-frame-000001.color.png"}));
  EXPECT_EQ(names_of(test), (std::vector<std::string>{"seq-02-frame-000000.color.png", "seq-02-frame-000001.color.png"}));
  const int train_pose[4] = {10, 11, 30, 31};
  for (size_t i = 0; i < 4; ++i) EXPECT_LT(pose_diff(train.frames[i].camera_to_world, pose_of(train_pose[i])), 1e-9);
  EXPECT_LT(pose_diff(test.frames[1].camera_to_world, pose_of(21)), 1e-9);
  for (const scene::Dataset* ds : {&train, &test})
    for (const scene::Frame& f : ds->frames) {
      // ACE's calibration for the original poses: the focal 525, principal point at the centre.
      EXPECT_TRUE(f.principal_point_is_centre) << f.name;
      EXPECT_EQ(f.K.fx, 525.0);
      EXPECT_EQ(f.K.fy, 525.0);
      // Relative links that resolve to the raw images.
      ASSERT_TRUE(fs::is_symlink(f.image_path)) << f.image_path;
      EXPECT_TRUE(fs::read_symlink(f.image_path).is_relative()) << fs::read_symlink(f.image_path);
    }
  EXPECT_TRUE(fs::equivalent(train.frames[2].image_path, raw / "seq-03" / "frame-000000.color.png"));
  EXPECT_EQ(read_bytes((out / "train/calibration/seq-01-frame-000000.calibration.txt").string()), "525\n");
  expect_no_leftovers(root);

  // The two trees move together: relative links still resolve after both are moved.
  fs::rename(root, root.string() + "_moved");
  const fs::path moved = root.string() + "_moved";
  EXPECT_TRUE(fs::is_regular_file(moved / "out/test/rgb/seq-02-frame-000001.color.png"));
  fs::remove_all(moved);
}

TEST(Prepare, CopyAndAbsoluteLinks) {
  const fs::path root = fresh_dir("7s_copy");
  const fs::path raw = write_7scenes(root);
  ASSERT_EQ(run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(root / "copy") + " --copy").code, 0);
  const fs::path copied = root / "copy/test/rgb/seq-02-frame-000001.color.png";
  EXPECT_FALSE(fs::is_symlink(copied));
  EXPECT_EQ(read_bytes(copied.string()), read_bytes((raw / "seq-02/frame-000001.color.png").string()));
  ASSERT_EQ(run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(root / "abs") + " --absolute-links").code, 0);
  const fs::path link = root / "abs/test/rgb/seq-02-frame-000001.color.png";
  EXPECT_TRUE(fs::read_symlink(link).is_absolute()) << fs::read_symlink(link);
  EXPECT_TRUE(fs::equivalent(link, raw / "seq-02/frame-000001.color.png"));
  EXPECT_EQ(run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(root / "x") + " --copy --absolute-links").code, 3);
}

TEST(Prepare, RefusesANonEmptyOutputUnlessForced) {
  const fs::path root = fresh_dir("7s_force");
  const fs::path raw = write_7scenes(root);
  const fs::path out = root / "out";
  write_file(out / "precious.txt", "x");
  const CliRun r = run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(out));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "is not empty; pass --force")) << r.output;
  EXPECT_TRUE(fs::exists(out / "precious.txt"));
  // An empty folder is fine, and --force replaces a full one.
  fs::create_directories(root / "empty");
  EXPECT_EQ(run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(root / "empty")).code, 0);
  const CliRun forced = run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(out) + " --force");
  EXPECT_EQ(forced.code, 0) << forced.output;
  EXPECT_FALSE(fs::exists(out / "precious.txt"));
  EXPECT_EQ(io::read_ace_split((out / "test").string()).frames.size(), 2u);
  // --force never deletes the input: an output that holds it is refused.
  const CliRun self = run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(root) + " --force");
  EXPECT_EQ(self.code, 3) << self.output;
  EXPECT_TRUE(fs::exists(raw / "TrainSplit.txt"));
  expect_no_leftovers(root);
}

TEST(Prepare, SevenScenesErrorsNameTheFile) {
  const fs::path root = fresh_dir("7s_err");
  const fs::path raw = write_7scenes(root);
  fs::remove(raw / "TestSplit.txt");
  const CliRun missing = run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(root / "out"));
  EXPECT_EQ(missing.code, 3) << missing.output;
  EXPECT_TRUE(contains(missing.output, (raw / "TestSplit.txt").string())) << missing.output;

  write_file(raw / "TestSplit.txt", "sequence2\n");
  const fs::path pose = raw / "seq-02/frame-000001.pose.txt";
  write_file(pose, "1 0 0 0\n0 1 zero 0\n0 0 1 0\n0 0 0 1\n");
  const CliRun bad = run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(root / "out"));
  EXPECT_EQ(bad.code, 3) << bad.output;
  EXPECT_TRUE(contains(bad.output, pose.string() + ":2:")) << bad.output;
  EXPECT_FALSE(fs::exists(root / "out"));
  expect_no_leftovers(root);
}

// ---- 12-Scenes ----

// Frames 0..5; sequence0 (the test split) is frames 0-1; frame 1's pose holds nan, frame 3's -inf.
fs::path write_12scenes(const fs::path& root) {
  const fs::path scene = root / "apt1" / "kitchen";
  for (int i = 0; i < 6; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "frame-%06d", i);
    write_image(scene / "data" / (std::string(stem) + ".color.jpg"), 12, 8, i);
    std::string pose = io::format_pose_file(pose_of(i));
    if (i == 1) pose = "nan nan nan nan\nnan nan nan nan\nnan nan nan nan\n0 0 0 1\n";
    if (i == 3) pose = "-inf -inf -inf -inf\n-inf -inf -inf -inf\n-inf -inf -inf -inf\n-inf -inf -inf -inf\n";
    write_file(scene / "data" / (std::string(stem) + ".pose.txt"), pose);
  }
  write_file(scene / "info.txt",
             "m_versionNumber = 4\n"
             "m_sensorName = StructureSensor\n"
             "m_colorWidth = 12\n"
             "m_colorHeight = 8\n"
             "m_depthWidth = 640\n"
             "m_depthHeight = 480\n"
             "m_depthShift = 1000\n"
             "m_calibrationColorIntrinsic = 1170.5 0 647.25 0 0 1169.5 483.75 0 0 0 1 0 0 0 0 1 \n"
             "m_calibrationColorExtrinsic = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 \n"
             "m_calibrationDepthIntrinsic = 572 0 320 0 0 572 240 0 0 0 1 0 0 0 0 1 \n"
             "m_frames.size = 6\n");
  write_file(scene / "split.txt", "sequence0 [frames=2]  [start=0 ; end=1]\nsequence1 [frames=4]  [start=2 ; end=5]\n");
  return scene;
}

TEST(Prepare, TwelveScenesSkipsInvalidPoses) {
  const fs::path root = fresh_dir("12s");
  const fs::path scene = write_12scenes(root);
  const fs::path out = root / "out";
  const CliRun r = run_cli("prepare 12scenes " + quoted(scene) + " " + quoted(out));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "skipped 2 frames with invalid (inf/nan) poses: 1 train, 1 test")) << r.output;
  EXPECT_TRUE(contains(r.output, "train 3 frames, test 1 frames")) << r.output;
  const scene::Dataset train = io::read_ace_split((out / "train").string());
  const scene::Dataset test = io::read_ace_split((out / "test").string());
  EXPECT_EQ(names_of(train), (std::vector<std::string>{"frame-000002.color.jpg", "frame-000004.color.jpg", "frame-000005.color.jpg"}));
  EXPECT_EQ(names_of(test), (std::vector<std::string>{"frame-000000.color.jpg"}));
  EXPECT_LT(pose_diff(train.frames[1].camera_to_world, pose_of(4)), 1e-9);
  EXPECT_LT(pose_diff(test.frames[0].camera_to_world, pose_of(0)), 1e-9);
  // DSAC*'s and ACE's calibration: the mean of fx and fy, at the image centre.
  EXPECT_TRUE(test.frames[0].principal_point_is_centre);
  EXPECT_EQ(test.frames[0].K.fx, 1170.0);

  const CliRun full = run_cli("prepare 12scenes " + quoted(scene) + " " + quoted(root / "full") + " --full-k");
  ASSERT_EQ(full.code, 0) << full.output;
  const scene::Frame f = io::read_ace_split((root / "full/train").string()).frames.at(0);
  EXPECT_FALSE(f.principal_point_is_centre);
  EXPECT_EQ(f.K.fx, 1170.5);
  EXPECT_EQ(f.K.fy, 1169.5);
  EXPECT_EQ(f.K.cx, 647.25);
  EXPECT_EQ(f.K.cy, 483.75);
}

TEST(Prepare, TwelveScenesReaderErrorsNameFileAndLine) {
  const fs::path root = fresh_dir("12s_err");
  const fs::path scene = write_12scenes(root);
  const std::string split = (scene / "split.txt").string();
  write_file(split, "\nsequence1 [frames=4]\n");
  EXPECT_TRUE(contains(error_of([&] { io::read_12scenes_split_file(split); }), split + ":2: expected 'sequence0'"));
  write_file(split, "sequence0 [frames=3]  [start=0 ; end=1]\n");
  EXPECT_TRUE(contains(error_of([&] { io::read_12scenes_split_file(split); }), split + ":1: sequence0's range [0, 1]"));
  write_file(split, "sequence0 [frames=x]\n");
  EXPECT_TRUE(contains(error_of([&] { io::read_12scenes_split_file(split); }), split + ":1: 'frames' has value 'x'"));
  write_file(split, "sequence0 [frames=3]  [start=5 ; end=7]\n");
  const io::FrameRange range = io::read_12scenes_split_file(split);
  EXPECT_EQ(range.first, 5u);
  EXPECT_EQ(range.last, 7u);

  const std::string info = (scene / "info.txt").string();
  write_file(info, "m_colorWidth = 640\nm_calibrationColorIntrinsic = 500 0 320 0 0 500 240\n");
  EXPECT_TRUE(contains(error_of([&] { io::read_12scenes_info(info); }), info + ":2: 7 values"));
  write_file(info, "m_colorWidth = 640\n");
  EXPECT_TRUE(contains(error_of([&] { io::read_12scenes_info(info); }), "no m_calibrationColorIntrinsic"));
  write_file(info, "m_calibrationColorIntrinsic = 500 0 320 0 500 240 0 0 1\nm_colorHeight = 480\n");
  const io::TwelveScenesCalibration c = io::read_12scenes_info(info);
  EXPECT_EQ(c.K.fx, 500);
  EXPECT_EQ(c.K.cy, 240);
  EXPECT_EQ(c.height, 480u);

  // A pose that is broken in another way than inf/nan is an error, not a skipped frame.
  write_file(split, "sequence0 [frames=2]  [start=0 ; end=1]\n");
  const fs::path pose = scene / "data/frame-000004.pose.txt";
  write_file(pose, "1 0 0 0\n0 1 0 0 7\n0 0 1 0\n0 0 0 1\n");
  const CliRun r = run_cli("prepare 12scenes " + quoted(scene) + " " + quoted(root / "out"));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, pose.string() + ":2:")) << r.output;
  fs::remove(scene / "split.txt");
  const CliRun nosplit = run_cli("prepare 12scenes " + quoted(scene) + " " + quoted(root / "out"));
  EXPECT_EQ(nosplit.code, 3) << nosplit.output;
  EXPECT_TRUE(contains(nosplit.output, split)) << nosplit.output;
}

// ---- COLMAP text writer ----

TEST(ColmapWriter, RoundTripsThroughTheReader) {
  scene::SfmModel m;
  scene::SfmCamera pinhole;
  pinhole.width = 640;
  pinhole.height = 480;
  pinhole.model = "PINHOLE";
  pinhole.params = {525.25, 524.75, 319.5, 241.125};
  pinhole.K = {525.25, 524.75, 319.5, 241.125};
  scene::SfmCamera opencv;
  opencv.width = 1920;
  opencv.height = 1080;
  opencv.model = "OPENCV";
  opencv.params = {1500, 1501, 960.5, 540.25, -0.1, 0.01, 0.001, -0.002};
  opencv.K = {1500, 1501, 960.5, 540.25};
  scene::SfmCamera nvm;  // focal-only, sized: written as PINHOLE at the centre
  nvm.width = 100;
  nvm.height = 50;
  nvm.model = "NVM";
  nvm.params = {90, 0.01};
  nvm.K = {90, 90, 50, 25};
  m.cameras = {pinhole, opencv, nvm};
  m.points = {{1, 2, 3}, {-0.5, 0.25, 8}, {4, 4, 4}};
  for (int i = 0; i < 3; ++i) {
    scene::SfmImage im;
    im.name = i == 1 ? "sub dir/img 1.jpg" : "img" + std::to_string(i) + ".png";
    im.camera_to_world = pose_of(i);
    im.camera = i;
    if (i != 2) {
      im.observed_points = {0, static_cast<uint32_t>(i + 1)};
      im.observed_xy = {{10.5, 20.25}, {100.125 + i, 7}};
    }
    m.images.push_back(im);
  }
  const fs::path dir = fresh_dir("colmap_writer");
  io::ColmapWriteOptions w;
  w.image_ids = {42, 7, 1000};
  io::write_colmap_text_model(m, dir.string(), w);
  const scene::SfmModel r = io::read_colmap_model(dir.string(), io::ColmapFormat::Text);

  ASSERT_EQ(r.cameras.size(), 3u);
  EXPECT_EQ(r.cameras[0].model, "PINHOLE");
  EXPECT_EQ(r.cameras[0].params, pinhole.params);
  EXPECT_EQ(r.cameras[1].model, "OPENCV");
  EXPECT_EQ(r.cameras[1].params, opencv.params);
  EXPECT_EQ(r.cameras[1].width, 1920u);
  EXPECT_EQ(r.cameras[2].model, "PINHOLE");
  EXPECT_EQ(r.cameras[2].params, (std::vector<double>{90, 90, 50, 25}));
  ASSERT_EQ(r.images.size(), 3u);  // sorted by id: 7, 42, 1000
  const int order[3] = {1, 0, 2};
  for (int k = 0; k < 3; ++k) {
    const scene::SfmImage& im = r.images[k];
    const scene::SfmImage& src = m.images[order[k]];
    EXPECT_EQ(im.name, src.name);
    EXPECT_EQ(im.source_id, w.image_ids[order[k]]);
    EXPECT_LT(pose_diff(im.camera_to_world, src.camera_to_world), 1e-9) << im.name;
    EXPECT_EQ(im.camera, order[k]);
    ASSERT_EQ(im.observed_points.size(), src.observed_points.size());
    for (size_t o = 0; o < im.observed_points.size(); ++o) {
      EXPECT_EQ(r.points[im.observed_points[o]], m.points[src.observed_points[o]]);
      EXPECT_EQ(im.observed_xy[o], src.observed_xy[o]);
    }
  }
  EXPECT_EQ(r.points, m.points);
  // The tracks are consistent (the reader checks each entry); point 1 is seen by two images.
  EXPECT_TRUE(contains(read_bytes((dir / "points3D.txt").string()), "\n1 1 2 3 128 128 128 0 42 0 7 0\n"));

  scene::SfmModel unsized = m;
  unsized.cameras[2].width = 0;
  EXPECT_TRUE(contains(error_of([&] { io::write_colmap_text_model(unsized, dir.string()); }, ErrorCode::InvalidArgument),
                       "camera 3 has no image size"));
  w.image_ids = {1, 1, 2};
  EXPECT_TRUE(contains(error_of([&] { io::write_colmap_text_model(m, dir.string(), w); }, ErrorCode::InvalidArgument),
                       "image id 1 is 0 or given twice"));
}

// ---- Cambridge Landmarks ----

struct CambridgeFrame {
  const char* name;  // in the lists (.png); the NVM names the .jpg
  bool train;
  double focal;
};
constexpr CambridgeFrame kCambridge[] = {
    {"seq1/frame00001.png", true, 1670.5}, {"seq1/frame00002.png", true, 1671.25}, {"seq2/frame00001.png", true, 1672},
    {"seq3/frame00007.png", false, 1669.75}, {"seq3/frame00008.png", false, 1673.5},
};

Eigen::Vector4d unit_q(int i) { return Eigen::Vector4d(0.9, 0.1 * i - 0.2, 0.3, -0.05 * i).normalized(); }
Eigen::Vector3d centre_of(int i) { return {1.5 * i - 3, 0.25 * i, 10.0 / (i + 1)}; }

// Camera-to-world from a world-to-camera quaternion and the centre, by the textbook formula.
geometry::Pose cambridge_pose(int i) {
  const Eigen::Vector4d q = unit_q(i);
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Eigen::Matrix3d r;
  r << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), 2 * (x * y + w * z), 1 - 2 * (x * x + z * z),
      2 * (y * z - w * x), 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  geometry::Pose p = geometry::Pose::Identity();
  p.topLeftCorner<3, 3>() = r.transpose();
  p.topRightCorner<3, 1>() = centre_of(i);
  return p;
}

// Points: 0 seen by frames 0 and 3, 1 by 1 and 2, 2 only by test frame 4, 3 by frame 2.
fs::path write_cambridge(const fs::path& root) {
  const fs::path scene = root / "KingsCollege";
  std::string train = "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n";
  std::string test = train;
  std::string nvm = "NVM_V3\n\n5\n";
  char buf[512];
  for (int i = 0; i < 5; ++i) {
    const CambridgeFrame& f = kCambridge[i];
    write_image(scene / f.name, 16, 12, i);
    const Eigen::Vector4d q = unit_q(i);
    const Eigen::Vector3d c = centre_of(i);
    std::snprintf(buf, sizeof buf, "%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", f.name, c[0], c[1], c[2], q[0], q[1],
                  q[2], q[3]);
    (f.train ? train : test) += buf;
    std::string jpg = f.name;
    jpg.replace(jpg.size() - 4, 4, ".jpg");
    std::snprintf(buf, sizeof buf, "%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g -0.01 0\n", jpg.c_str(), f.focal,
                  q[0], q[1], q[2], q[3], c[0], c[1], c[2]);
    nvm += buf;
  }
  nvm += "\n4\n"
         "1 2 3 255 0 0 2 0 11 1.5 -2.5 3 12 -4 0.5\n"
         "4 5 6 0 255 0 2 1 21 2.25 3 2 22 -1 -1\n"
         "7 8 9 0 0 255 1 4 41 0 0\n"
         "-1 -2 -3 9 9 9 1 2 23 6 5\n"
         "\n0\n";
  write_file(scene / "dataset_train.txt", train);
  write_file(scene / "dataset_test.txt", test);
  write_file(scene / "reconstruction.nvm", nvm);
  return scene;
}

TEST(Prepare, CambridgeWithItsSfmModel) {
  const fs::path root = fresh_dir("cambridge");
  const fs::path scene = write_cambridge(root);
  const fs::path out = root / "out";
  const CliRun r = run_cli("prepare cambridge " + quoted(scene) + " " + quoted(out));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "train 3 frames, test 2 frames")) << r.output;
  EXPECT_TRUE(contains(r.output, "3 images, 3 points")) << r.output;

  const scene::Dataset train = io::read_ace_split((out / "train").string());
  const scene::Dataset test = io::read_ace_split((out / "test").string());
  EXPECT_EQ(names_of(train), (std::vector<std::string>{"seq1_frame00001.png", "seq1_frame00002.png", "seq2_frame00001.png"}));
  EXPECT_EQ(names_of(test), (std::vector<std::string>{"seq3_frame00007.png", "seq3_frame00008.png"}));
  for (int i = 0; i < 5; ++i) {
    const scene::Frame& f = i < 3 ? train.frames[i] : test.frames[i - 3];
    EXPECT_LT(pose_diff(f.camera_to_world, cambridge_pose(i)), 1e-9) << f.name;
    EXPECT_TRUE(f.principal_point_is_centre);
    EXPECT_EQ(f.K.fx, kCambridge[i].focal) << f.name;  // the NVM's, for the images as shipped
  }

  const scene::SfmModel sfm = io::read_colmap_model((out / "train/sfm").string());
  ASSERT_EQ(sfm.images.size(), 3u);
  const io::SfmMatch match = io::match_frames_to_sfm(train, sfm, 3);
  EXPECT_EQ(match.by_exact_path, 3u);  // `map --sfm` finds every mapping frame by its name
  for (int i = 0; i < 3; ++i) {
    const scene::SfmImage& im = sfm.images[i];
    EXPECT_EQ(im.name, train.frames[i].name);
    EXPECT_LT(pose_diff(im.camera_to_world, cambridge_pose(i)), 1e-9);
    const scene::SfmCamera& cam = sfm.cameras.at(im.camera);
    EXPECT_EQ(cam.model, "PINHOLE");
    EXPECT_EQ(cam.params, (std::vector<double>{kCambridge[i].focal, kCambridge[i].focal, 8, 6}));
  }
  // Only the points the mapping frames observe (not point 2, seen by a query only), with the
  // NVM's centre-relative measurements in pixels of the 16x12 images.
  ASSERT_EQ(sfm.points.size(), 3u);
  auto seen = [&](int image, size_t k) { return sfm.points[sfm.images[image].observed_points.at(k)]; };
  ASSERT_EQ(sfm.images[0].observed_points.size(), 1u);
  EXPECT_EQ(seen(0, 0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(sfm.images[0].observed_xy[0], Eigen::Vector2d(9.5, 3.5));
  ASSERT_EQ(sfm.images[2].observed_points.size(), 2u);
  EXPECT_EQ(seen(2, 0), Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(sfm.images[2].observed_xy[0], Eigen::Vector2d(7, 5));
  EXPECT_EQ(seen(2, 1), Eigen::Vector3d(-1, -2, -3));
  EXPECT_EQ(sfm.images[2].observed_xy[1], Eigen::Vector2d(14, 11));
}

TEST(Prepare, CambridgeErrorsAndFramesTheNvmLacks) {
  const fs::path root = fresh_dir("cambridge_err");
  const fs::path scene = write_cambridge(root);
  const std::string list = (scene / "dataset_test.txt").string();
  std::string text = read_bytes(list);
  write_file(list, text + "seq3/frame00009.png 1 2 3 1 0 0\n");
  const CliRun bad = run_cli("prepare cambridge " + quoted(scene) + " " + quoted(root / "out"));
  EXPECT_EQ(bad.code, 3) << bad.output;
  EXPECT_TRUE(contains(bad.output, list + ":6:")) << bad.output;
  EXPECT_FALSE(fs::exists(root / "out"));
  // As ACE's setup: a listed frame the NVM lacks (so has no focal) is left out, and said so.
  write_file(list, text + "seq3/frame00009.png 1 2 3 1 0 0 0\n");
  const CliRun skipped = run_cli("prepare cambridge " + quoted(scene) + " " + quoted(root / "out"));
  ASSERT_EQ(skipped.code, 0) << skipped.output;
  EXPECT_TRUE(contains(skipped.output, "skipped 1 frames as ACE's setup does: 0 train, 1 test; 1 not in")) << skipped.output;
  EXPECT_TRUE(contains(skipped.output, "(first: seq3/frame00009.png)")) << skipped.output;
  EXPECT_EQ(io::read_ace_split((root / "out/test").string()).frames.size(), 2u);
  // An NVM whose point count promises more points than it holds (issue 8's "wrong counts").
  const fs::path nvm = scene / "reconstruction.nvm";
  std::string model = read_bytes(nvm.string());
  model.replace(model.find("\n4\n"), 3, "\n7\n");
  write_file(nvm, model);
  write_file(list, text);
  fs::remove_all(root / "out");
  const CliRun counts = run_cli("prepare cambridge " + quoted(scene) + " " + quoted(root / "out"));
  EXPECT_EQ(counts.code, 3) << counts.output;
  EXPECT_TRUE(contains(counts.output, nvm.string() + ":")) << counts.output;
  EXPECT_TRUE(contains(counts.output, "is the count before it right?")) << counts.output;
  EXPECT_FALSE(fs::exists(root / "out"));
}

TEST(Prepare, CambridgeLeavesOutFarOutliers) {
  const fs::path root = fresh_dir("cambridge_far");
  const fs::path scene = write_cambridge(root);
  // Frame seq3/frame00008 (index 4) moved 20 km away in the list: |t| > 10 km.
  const std::string list = (scene / "dataset_test.txt").string();
  std::string text = read_bytes(list);
  const size_t at = text.find("seq3/frame00008.png ");
  ASSERT_NE(at, std::string::npos);
  const size_t end = text.find('\n', at);
  const Eigen::Vector4d q = unit_q(4);
  char buf[256];
  std::snprintf(buf, sizeof buf, "seq3/frame00008.png 20000 0 0 %.17g %.17g %.17g %.17g", q[0], q[1], q[2], q[3]);
  text.replace(at, end - at, buf);
  write_file(list, text);
  const CliRun r = run_cli("prepare cambridge " + quoted(scene) + " " + quoted(root / "out"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "0 not in")) << r.output;
  EXPECT_TRUE(contains(r.output, "1 with a translation over 10 km (first: seq3/frame00008.png)")) << r.output;
  EXPECT_EQ(names_of(io::read_ace_split((root / "out/test").string())), (std::vector<std::string>{"seq3_frame00007.png"}));
}

// ---- known-poses seed model ----

TEST(Prepare, KnownPosesSeedModel) {
  const fs::path root = fresh_dir("known");
  const fs::path raw = write_7scenes(root);
  ASSERT_EQ(run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(root / "ace")).code, 0);
  // A full K on one frame: written as given, not at the centre.
  write_file(root / "ace/test/calibration/seq-02-frame-000001.calibration.txt", "500 0 3.25\n0 510 2.5\n0 0 1\n");
  const fs::path split = root / "ace/test";
  const fs::path out = root / "seed";
  const CliRun r = run_cli("prepare colmap-known-poses " + quoted(split) + " " + quoted(out) + " --image-list " +
                           quoted(root / "list.txt"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(read_bytes((root / "list.txt").string()), "seq-02-frame-000000.color.png\nseq-02-frame-000001.color.png\n");
  const scene::SfmModel m = io::read_colmap_model(out.string());
  ASSERT_EQ(m.images.size(), 2u);
  EXPECT_TRUE(m.points.empty());
  EXPECT_EQ(m.images[0].name, "seq-02-frame-000000.color.png");
  EXPECT_EQ(m.images[0].source_id, 1);
  EXPECT_LT(pose_diff(m.images[0].camera_to_world, pose_of(20)), 1e-9);
  EXPECT_LT(pose_diff(m.images[1].camera_to_world, pose_of(21)), 1e-9);
  const scene::SfmCamera& c0 = m.cameras.at(m.images[0].camera);
  EXPECT_EQ(c0.model, "PINHOLE");
  EXPECT_EQ(c0.width, 8u);
  EXPECT_EQ(c0.height, 6u);
  EXPECT_EQ(c0.params, (std::vector<double>{525, 525, 4, 3}));
  EXPECT_EQ(m.cameras.at(m.images[1].camera).params, (std::vector<double>{500, 510, 3.25, 2.5}));

  // COLMAP's database ids, as the script reads them ("IMAGE_ID NAME"; other images ignored).
  write_file(root / "ids.txt", "# from database.db\n17 seq-02-frame-000001.color.png\n3 seq-02-frame-000000.color.png\n9 other.png\n");
  const CliRun ids = run_cli("prepare colmap-known-poses " + quoted(split) + " " + quoted(out) + " --force --image-ids " +
                             quoted(root / "ids.txt"));
  ASSERT_EQ(ids.code, 0) << ids.output;
  const scene::SfmModel m2 = io::read_colmap_model(out.string());
  ASSERT_EQ(m2.images.size(), 2u);
  EXPECT_EQ(m2.images[0].source_id, 3);
  EXPECT_EQ(m2.images[0].name, "seq-02-frame-000000.color.png");
  EXPECT_EQ(m2.images[1].source_id, 17);
  EXPECT_LT(pose_diff(m2.images[1].camera_to_world, pose_of(21)), 1e-9);

  write_file(root / "ids.txt", "3 seq-02-frame-000000.color.png\n");
  const CliRun lacking = run_cli("prepare colmap-known-poses " + quoted(split) + " " + quoted(root / "seed2") +
                                 " --image-ids " + quoted(root / "ids.txt"));
  EXPECT_EQ(lacking.code, 3) << lacking.output;
  EXPECT_TRUE(contains(lacking.output, "no id for frame 'seq-02-frame-000001.color.png'")) << lacking.output;
  write_file(root / "ids.txt", "3 seq-02-frame-000000.color.png\n3 seq-02-frame-000001.color.png\n");
  const CliRun twice = run_cli("prepare colmap-known-poses " + quoted(split) + " " + quoted(root / "seed2") +
                               " --image-ids " + quoted(root / "ids.txt"));
  EXPECT_EQ(twice.code, 3) << twice.output;
  EXPECT_TRUE(contains(twice.output, (root / "ids.txt").string() + ":2: IMAGE_ID 3 is given twice")) << twice.output;
}

TEST(Prepare, KnownPosesOnTheRedkitchenFrames) {
  const std::string probe = shared_path("data/7scenes_redkitchen/sfm/images.txt");
  if (probe.empty()) GTEST_SKIP() << "SHARED DATA MISSING: data/7scenes_redkitchen/";
  const fs::path scene = fs::path(probe).parent_path().parent_path();
  const fs::path out = fresh_dir("known_redkitchen") / "seed";
  const CliRun r = run_cli("prepare colmap-known-poses " + quoted(scene / "train") + " " + quoted(out));
  ASSERT_EQ(r.code, 0) << r.output;
  const scene::SfmModel seed = io::read_colmap_model(out.string());
  // The shared model was triangulated by COLMAP at the ground-truth poses with the 525 focal:
  // the seed must hold the same cameras and poses for every image.
  const scene::SfmModel colmap = io::read_colmap_model(scene.string() + "/sfm", io::ColmapFormat::Text);
  const scene::Dataset train = io::read_ace_split((scene / "train").string());
  ASSERT_EQ(seed.images.size(), 500u);
  const io::SfmMatch match = io::match_frames_to_sfm(train, seed, 500);
  EXPECT_EQ(match.by_exact_path, 500u);
  std::map<std::string, const scene::SfmImage*> by_name;
  for (const scene::SfmImage& im : colmap.images) by_name[im.name] = &im;
  double worst = 0;
  for (size_t i = 0; i < seed.images.size(); ++i) {
    const scene::SfmImage& im = seed.images[i];
    EXPECT_EQ(im.name, train.frames[i].name);
    // 7-Scenes' rotations are orthonormal to ~2e-4 only; a quaternion holds the rotation near them.
    EXPECT_LT(pose_diff(im.camera_to_world, train.frames[i].camera_to_world), geometry::kRotationTolerance) << im.name;
    ASSERT_TRUE(by_name.count(im.name)) << im.name;
    worst = std::max(worst, pose_diff(im.camera_to_world, by_name[im.name]->camera_to_world));
    EXPECT_EQ(seed.cameras.at(im.camera).params, (std::vector<double>{525, 525, 320, 240}));
  }
  EXPECT_LT(worst, 1e-6);
}

// ---- a COLMAP project (phone capture) ----

TEST(Prepare, ColmapModelToAceSplits) {
  const fs::path root = fresh_dir("colmap");
  const fs::path images = root / "images";
  const char* names[4] = {"a/IMG_0001.jpg", "a/IMG_0002.jpg", "b/IMG_0003.jpg", "b/IMG_0004.jpg"};
  for (int i = 0; i < 4; ++i) write_image(images / names[i], 16, 12, i);
  const fs::path model = root / "sparse/0";
  write_file(model / "cameras.txt", "1 PINHOLE 16 12 20.5 21.25 7.5 6.25\n2 SIMPLE_RADIAL 16 12 19 8 6 0.01\n");
  // World-to-camera (q, t) per image; the expected camera-to-world is its inverse.
  std::string text;
  std::vector<geometry::Pose> expected;
  char buf[512];
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector4d q = unit_q(i);
    const Eigen::Vector3d t(0.5 * i, -1, 2 + i);
    const Eigen::Matrix3d r = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
    geometry::Pose p = geometry::Pose::Identity();
    p.topLeftCorner<3, 3>() = r.transpose();
    p.topRightCorner<3, 1>() = -r.transpose() * t;
    expected.push_back(p);
    std::snprintf(buf, sizeof buf, "%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %d %s\n", 10 + i, q[0], q[1], q[2], q[3],
                  t[0], t[1], t[2], i < 3 ? 1 : 2, names[i]);
    text += buf;
    // Image i observes point 100 + i and point 200 (all of them).
    std::snprintf(buf, sizeof buf, "1.5 2.5 %d 3 4 -1 5.5 6.5 200\n", 100 + i);
    text += buf;
  }
  write_file(model / "images.txt", text);
  write_file(model / "points3D.txt",
             "100 1 1 1 0 0 0 0.5 10 0\n101 2 2 2 0 0 0 0.5 11 0\n102 3 3 3 0 0 0 0.5 12 0\n103 4 4 4 0 0 0 0.5 13 0\n"
             "200 9 9 9 0 0 0 0.5 10 2 11 2 12 2 13 2\n");
  const fs::path out = root / "out";
  const CliRun r = run_cli("prepare colmap " + quoted(model) + " " + quoted(images) + " " + quoted(out) + " --test-every 2");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "SIMPLE_RADIAL cameras: their distortion is ignored")) << r.output;
  EXPECT_TRUE(contains(r.output, "train 2 frames, test 2 frames")) << r.output;
  const scene::Dataset train = io::read_ace_split((out / "train").string());
  const scene::Dataset test = io::read_ace_split((out / "test").string());
  EXPECT_EQ(names_of(train), (std::vector<std::string>{"a_IMG_0001.jpg", "b_IMG_0003.jpg"}));
  EXPECT_EQ(names_of(test), (std::vector<std::string>{"a_IMG_0002.jpg", "b_IMG_0004.jpg"}));
  EXPECT_LT(pose_diff(train.frames[1].camera_to_world, expected[2]), 1e-9);
  EXPECT_LT(pose_diff(test.frames[1].camera_to_world, expected[3]), 1e-9);
  EXPECT_FALSE(train.frames[0].principal_point_is_centre);
  EXPECT_EQ(train.frames[0].K.fx, 20.5);
  EXPECT_EQ(train.frames[0].K.fy, 21.25);
  EXPECT_EQ(train.frames[0].K.cx, 7.5);
  EXPECT_EQ(train.frames[0].K.cy, 6.25);
  EXPECT_EQ(test.frames[1].K.fy, 19);  // SIMPLE_RADIAL's single focal

  const scene::SfmModel sfm = io::read_colmap_model((out / "train/sfm").string());
  ASSERT_EQ(sfm.images.size(), 2u);
  EXPECT_EQ(sfm.images[1].name, "b_IMG_0003.jpg");
  EXPECT_LT(pose_diff(sfm.images[1].camera_to_world, expected[2]), 1e-9);
  // Points 100, 102 and 200: those the two mapping images observe.
  ASSERT_EQ(sfm.points.size(), 3u);
  ASSERT_EQ(sfm.images[1].observed_points.size(), 2u);
  EXPECT_EQ(sfm.points[sfm.images[1].observed_points[0]], Eigen::Vector3d(3, 3, 3));
  EXPECT_EQ(sfm.images[1].observed_xy[1], Eigen::Vector2d(5.5, 6.5));

  write_file(root / "test.txt", "a/IMG_0002.jpg\nc/nothing.jpg\n");
  const CliRun bad = run_cli("prepare colmap " + quoted(model) + " " + quoted(images) + " " + quoted(root / "out2") +
                             " --test-list " + quoted(root / "test.txt"));
  EXPECT_EQ(bad.code, 3) << bad.output;
  EXPECT_TRUE(contains(bad.output, (root / "test.txt").string() + ":2: 'c/nothing.jpg'")) << bad.output;
}

double json_number(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": ");
  return at == std::string::npos ? -1 : std::stod(json.substr(at + key.size() + 4));
}

// A COLMAP project as `prepare colmap` takes it (the shared redkitchen model and its images):
// the ACE split and SfM model it writes map with focus sampling as the originals do.
TEST(Prepare, ColmapProjectMapsLikeTheOriginals) {
  const std::string probe = shared_path("data/7scenes_redkitchen/sfm/images.bin");
  if (probe.empty() || shared_path("weights/xfeat/xfeat.onnx").empty())
    GTEST_SKIP() << "SHARED DATA MISSING: data/7scenes_redkitchen or weights/xfeat under " << shared_root();
  const fs::path scene = fs::path(probe).parent_path().parent_path();
  const fs::path root = fresh_dir("colmap_redkitchen");
  const fs::path out = root / "out";
  CliRun r = run_cli("prepare colmap " + quoted(scene / "sfm") + " " + quoted(scene / "train/rgb") + " " + quoted(out));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "500 images, 47325 points")) << r.output;
  const scene::Dataset prepared = io::read_ace_split((out / "train").string());
  const scene::Dataset original = io::read_ace_split((scene / "train").string());
  ASSERT_EQ(names_of(prepared), names_of(original));
  for (size_t i = 0; i < prepared.frames.size(); ++i) {
    const scene::Frame& f = prepared.frames[i];
    ASSERT_LT(pose_diff(f.camera_to_world, original.frames[i].camera_to_world), geometry::kRotationTolerance) << f.name;
    ASSERT_FALSE(f.principal_point_is_centre);
    ASSERT_EQ(f.K.fx, 525);
    ASSERT_EQ(f.K.cx, 320);
    ASSERT_EQ(f.K.cy, 240);
  }
  // Same budget and seed on both: the FocusTune mask keeps the same share of the cells.
  const std::string budget = " --shared " + shared_root() +
                             " --height 64 --buffer 4096 --epochs 1 --batch 1024 --samples-per-image 256 --head-width 32 -q --json ";
  r = run_cli("map " + quoted(out / "train") + " " + quoted(root / "a.map") + " --sfm " + quoted(out / "train/sfm") +
              budget + quoted(root / "a.json"));
  ASSERT_EQ(r.code, 0) << r.output;
  r = run_cli("map " + quoted(scene / "train") + " " + quoted(root / "b.map") + " --sfm " + quoted(scene / "sfm") + budget +
              quoted(root / "b.json"));
  ASSERT_EQ(r.code, 0) << r.output;
  const double a = json_number(read_bytes((root / "a.json").string()), "allowed_cell_fraction");
  const double b = json_number(read_bytes((root / "b.json").string()), "allowed_cell_fraction");
  std::printf("allowed cell fraction: prepared %.4f, original %.4f\n", a, b);
  EXPECT_GT(b, 0.3);  // focus sampling did restrict the cells (71.7% measured at 64 rows)
  EXPECT_LT(b, 0.95);
  EXPECT_NEAR(a, b, 0.005);  // poses differ by the 7-Scenes rotations' non-orthonormality only
  fs::remove_all(root);
}

// ---- tools/triangulate_seed_model.sh ----

TEST(Prepare, TriangulateScriptFailsClearlyWithoutColmap) {
  const fs::path root = fresh_dir("script");
  const std::string script = std::string(FOCUSTUNE_SOURCE_DIR) + "/tools/triangulate_seed_model.sh";
  const CliRun r = run_shell("COLMAP=/nonexistent/colmap FOCUSTUNE=" FOCUSTUNE_CLI_PATH " " + script + " " +
                             quoted(root / "split") + " " + quoted(root / "out"));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "COLMAP ('/nonexistent/colmap') is not installed")) << r.output;
  EXPECT_FALSE(fs::exists(root / "out"));
  EXPECT_EQ(run_shell(script + " only-one-argument").code, 2);
}

// The script's plumbing with a stand-in for COLMAP that logs its command lines, gives the images
// database ids in reverse name order (so ids 1, 2, ... by name would be wrong) and "triangulates"
// by copying the seed: the model that comes out must carry the database's ids.
TEST(Prepare, TriangulateScriptUsesTheDatabaseIds) {
  if (run_shell("python3 -c 'import sqlite3'").code != 0) GTEST_SKIP() << "python3 with sqlite3 is not installed";
  const fs::path root = fresh_dir("script_ids");
  const fs::path raw = write_7scenes(root);
  ASSERT_EQ(run_cli("prepare 7scenes " + quoted(raw) + " " + quoted(root / "ace")).code, 0);
  const fs::path fake = root / "fake_colmap";
  write_file(fake,
             "#!/usr/bin/env bash\n"
             "echo \"$*\" >> \"$FAKE_COLMAP_LOG\"\n"
             "cmd=$1; shift; declare -A o\n"
             "while [[ $# -ge 2 ]]; do o[$1]=$2; shift 2; done\n"
             "case $cmd in\n"
             "  feature_extractor) python3 -c 'import sqlite3, sys\n"
             "names = open(sys.argv[2]).read().split()\n"
             "db = sqlite3.connect(sys.argv[1])\n"
             "db.execute(\"CREATE TABLE images (image_id INTEGER PRIMARY KEY, name TEXT)\")\n"
             "db.executemany(\"INSERT INTO images VALUES (?, ?)\", [(100 + len(names) - i, n) for i, n in enumerate(names)])\n"
             "db.commit()' \"${o[--database_path]}\" \"${o[--image_list_path]}\" ;;\n"
             "  point_triangulator|model_converter) cp \"${o[--input_path]}\"/*.txt \"${o[--output_path]}\"/ ;;\n"
             "esac\n");
  fs::permissions(fake, fs::perms::owner_all);
  const std::string script = std::string(FOCUSTUNE_SOURCE_DIR) + "/tools/triangulate_seed_model.sh";
  const fs::path log = root / "colmap.log";
  const fs::path out = root / "seed";
  const CliRun r = run_shell("COLMAP=" + quoted(fake) + " FAKE_COLMAP_LOG=" + quoted(log) + " FOCUSTUNE=" FOCUSTUNE_CLI_PATH " " +
                             script + " --matcher sequential " + quoted(root / "ace/test") + " " + quoted(out));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "+ " + fake.string() + " point_triangulator")) << r.output;  // command lines shown
  const std::string calls = read_bytes(log.string());
  EXPECT_TRUE(contains(calls, "--ImageReader.camera_params 525,525,4,3")) << calls;  // the split's one camera
  EXPECT_TRUE(contains(calls, "sequential_matcher --database_path")) << calls;
  const scene::SfmModel m = io::read_colmap_model(out.string());
  ASSERT_EQ(m.images.size(), 2u);
  EXPECT_EQ(m.images[0].source_id, 101);
  EXPECT_EQ(m.images[0].name, "seq-02-frame-000001.color.png");
  EXPECT_LT(pose_diff(m.images[0].camera_to_world, pose_of(21)), 1e-9);
  EXPECT_EQ(m.images[1].source_id, 102);
  EXPECT_EQ(m.images[1].name, "seq-02-frame-000000.color.png");
  expect_no_leftovers(root);
  EXPECT_EQ(std::distance(fs::directory_iterator(root), fs::directory_iterator()), 5);  // no work folder left
}

}  // namespace
}  // namespace focustune::test
