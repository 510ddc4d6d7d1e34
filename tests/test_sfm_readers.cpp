// SfM model readers (COLMAP .txt/.bin, NVM): the real 7-Scenes redkitchen COLMAP model and the
// Aachen NVM files in shared/, a hand-written tiny COLMAP model in both forms, and broken files
// whose errors must name the file and the line (text) or byte offset (binary).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "common/stopwatch.h"
#include "expect_error.h"
#include "common/error.h"
#include "io/ace_dataset.h"
#include "io/colmap_model.h"
#include "io/nvm_model.h"
#include "io/sfm_match.h"
#include "shared_data.h"
#include "test_files.h"

namespace focustune::test {
namespace {

using scene::SfmModel;


// ---- the shared redkitchen model, parsed once for all tests ----

std::string shared_sfm_dir() {
  const std::string p = shared_path("data/7scenes_redkitchen/sfm/images.bin");
  return p.empty() ? p : std::filesystem::path(p).parent_path().string();
}

const SfmModel& shared_model(io::ColmapFormat format) {
  static SfmModel text, binary;
  static bool text_read = false, binary_read = false;
  SfmModel& m = format == io::ColmapFormat::Text ? text : binary;
  bool& read = format == io::ColmapFormat::Text ? text_read : binary_read;
  if (!read) {
    const auto t0 = std::chrono::steady_clock::now();
    m = io::read_colmap_model(shared_sfm_dir(), format);
    std::printf("[ parse    ] shared COLMAP model (%s): %.3f s\n", format == io::ColmapFormat::Text ? ".txt" : ".bin",
                seconds_since(t0));
    read = true;
  }
  return m;
}

#define SKIP_WITHOUT_SHARED_SFM()                                                                      \
  if (shared_sfm_dir().empty()) GTEST_SKIP() << "SHARED DATA MISSING: data/7scenes_redkitchen/sfm/"

TEST(ColmapShared, TextAndBinaryReadToTheSameModel) {
  SKIP_WITHOUT_SHARED_SFM();
  const SfmModel& t = shared_model(io::ColmapFormat::Text);
  const SfmModel& b = shared_model(io::ColmapFormat::Binary);

  ASSERT_EQ(t.cameras.size(), 1u);
  ASSERT_EQ(b.cameras.size(), 1u);
  for (const SfmModel* m : {&t, &b}) {
    const scene::SfmCamera& c = m->cameras[0];
    EXPECT_EQ(c.model, "PINHOLE");
    EXPECT_EQ(c.width, 640u);
    EXPECT_EQ(c.height, 480u);
    EXPECT_DOUBLE_EQ(c.K.fx, 525.0);
    EXPECT_DOUBLE_EQ(c.K.fy, 525.0);
    EXPECT_DOUBLE_EQ(c.K.cx, 320.0);
    EXPECT_DOUBLE_EQ(c.K.cy, 240.0);
    EXPECT_TRUE(c.principal_point_known);
  }

  ASSERT_EQ(t.images.size(), 500u);
  ASSERT_EQ(b.images.size(), 500u);
  ASSERT_EQ(t.points.size(), 47325u);  // the README's count
  ASSERT_EQ(b.points.size(), 47325u);

  size_t total = 0, min_obs = SIZE_MAX;
  for (size_t i = 0; i < t.images.size(); ++i) {
    const scene::SfmImage& ti = t.images[i];
    const scene::SfmImage& bi = b.images[i];
    ASSERT_EQ(ti.name, bi.name) << i;
    EXPECT_EQ(ti.source_id, bi.source_id);
    EXPECT_EQ(ti.camera, 0);
    EXPECT_EQ(bi.camera, 0);
    EXPECT_LE((ti.camera_to_world - bi.camera_to_world).cwiseAbs().maxCoeff(), 1e-9) << ti.name;
    ASSERT_EQ(ti.observed_points, bi.observed_points) << ti.name;
    ASSERT_EQ(ti.observed_xy.size(), bi.observed_xy.size());
    for (size_t k = 0; k < ti.observed_xy.size(); ++k)
      ASSERT_LE((ti.observed_xy[k] - bi.observed_xy[k]).cwiseAbs().maxCoeff(), 1e-9) << ti.name << " obs " << k;
    total += ti.observed_points.size();
    min_obs = std::min(min_obs, ti.observed_points.size());
  }
  double max_point_diff = 0;
  for (size_t i = 0; i < t.points.size(); ++i)
    max_point_diff = std::max(max_point_diff, (t.points[i] - b.points[i]).cwiseAbs().maxCoeff());
  EXPECT_LE(max_point_diff, 1e-9);

  // README: every image observes at least 125 points, mean 1141; mean track length 12.05.
  EXPECT_GE(min_obs, 125u);
  EXPECT_NEAR(static_cast<double>(total) / 500.0, 1140.988, 0.01);
  EXPECT_NEAR(static_cast<double>(total) / 47325.0, 12.0548, 0.001);
}

TEST(ColmapShared, PosesEqualTheAceTrainPosesAndAllFramesMatch) {
  SKIP_WITHOUT_SHARED_SFM();
  const std::string train = shared_path("data/7scenes_redkitchen/train/poses/frame-000000.pose.txt");
  if (train.empty()) GTEST_SKIP() << "SHARED DATA MISSING: data/7scenes_redkitchen/train/";
  const scene::Dataset ds = io::read_ace_split(std::filesystem::path(train).parent_path().parent_path().string());
  ASSERT_EQ(ds.frames.size(), 500u);
  const SfmModel& m = shared_model(io::ColmapFormat::Binary);
  const io::SfmMatch match = io::match_frames_to_sfm(ds, m, 500);
  EXPECT_EQ(match.matched, 500u);
  EXPECT_EQ(match.by_exact_path, 500u);
  // Triangulated at the ground-truth poses, but those rotations are orthonormal only to ~4e-4
  // (KinectFusion output), and COLMAP stored them as unit quaternions (Eigen::Quaterniond(R))
  // with t = -R^T c. So: the rotation is the quaternion projection of the file's to 1e-9, the
  // world-to-camera translation is -R^T c to 1e-9, and the raw matrices agree to 1e-3.
  double max_raw = 0, max_rot = 0, max_t = 0, max_ortho = 0;
  for (size_t f = 0; f < ds.frames.size(); ++f) {
    ASSERT_GE(match.model_image_of_frame[f], 0);
    const scene::SfmImage& im = m.images[static_cast<size_t>(match.model_image_of_frame[f])];
    EXPECT_EQ(im.name, ds.frames[f].name);
    const geometry::Pose& a = ds.frames[f].camera_to_world;
    const Eigen::Matrix3d r = a.topLeftCorner<3, 3>();
    const Eigen::Vector3d c = a.topRightCorner<3, 1>();
    const Eigen::Matrix3d rb = im.camera_to_world.topLeftCorner<3, 3>();
    const Eigen::Vector3d tb = -rb.transpose() * im.camera_to_world.topRightCorner<3, 1>();
    max_raw = std::max(max_raw, (im.camera_to_world - a).cwiseAbs().maxCoeff());
    max_rot = std::max(max_rot, (rb - Eigen::Quaterniond(r).normalized().toRotationMatrix()).cwiseAbs().maxCoeff());
    max_t = std::max(max_t, (tb + r.transpose() * c).cwiseAbs().maxCoeff());
    max_ortho = std::max(max_ortho, (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff());
  }
  std::printf("[ poses    ] max |diff| raw %.2e, rotation %.2e, t %.2e; ground truth max |R^T R - I| %.2e\n", max_raw,
              max_rot, max_t, max_ortho);
  EXPECT_LE(max_rot, 1e-9);
  EXPECT_LE(max_t, 1e-9);
  EXPECT_LE(max_raw, 1e-3);
  EXPECT_LE(max_ortho, geometry::kRotationTolerance);
}

TEST(ColmapShared, PointsReprojectOntoTheirObservations) {
  SKIP_WITHOUT_SHARED_SFM();
  // Checks the pose direction: with a world-to-camera pose taken for camera-to-world, points
  // would land far from where they were seen.
  const SfmModel& m = shared_model(io::ColmapFormat::Binary);
  double sum = 0;
  size_t n = 0, behind = 0;
  for (const scene::SfmImage& im : m.images) {
    const Eigen::Matrix4d w2c = im.camera_to_world.inverse();
    const geometry::Intrinsics& K = m.cameras[static_cast<size_t>(im.camera)].K;
    for (size_t k = 0; k < im.observed_points.size(); ++k) {
      const Eigen::Vector3d x = w2c.topLeftCorner<3, 3>() * m.points[im.observed_points[k]] + w2c.topRightCorner<3, 1>();
      if (x.z() <= 0) {
        ++behind;
        continue;
      }
      const Eigen::Vector2d uv(K.fx * x.x() / x.z() + K.cx, K.fy * x.y() / x.z() + K.cy);
      sum += (uv - im.observed_xy[k]).norm();
      ++n;
    }
  }
  EXPECT_EQ(behind, 0u);
  const double mean = sum / static_cast<double>(n);
  std::printf("[ reproj   ] mean reprojection error %.3f px over %zu observations\n", mean, n);
  EXPECT_LT(mean, 3.0);  // README: 1.5 px
  EXPECT_GT(mean, 0.1);  // real SIFT keypoints, not synthetic projections
}

TEST(ColmapShared, ParseTimes) {
  SKIP_WITHOUT_SHARED_SFM();
  const auto t0 = std::chrono::steady_clock::now();
  const SfmModel t = io::read_colmap_model(shared_sfm_dir(), io::ColmapFormat::Text);
  const double text_s = seconds_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  const SfmModel b = io::read_colmap_model(shared_sfm_dir(), io::ColmapFormat::Binary);
  const double bin_s = seconds_since(t1);
  std::printf("[ parse    ] .txt %.3f s, .bin %.3f s\n", text_s, bin_s);
  EXPECT_EQ(t.images.size(), b.images.size());
#ifdef NDEBUG
  EXPECT_LT(text_s, 5.0);
  EXPECT_LT(bin_s, 2.0);
#endif
  // Auto picks .bin when all three are there; a file path picks its own format.
  const SfmModel a = io::read_colmap_model(shared_sfm_dir());
  EXPECT_EQ(a.images.size(), 500u);
  EXPECT_EQ(io::read_colmap_model(shared_sfm_dir() + "/cameras.txt").points.size(), 47325u);
}

// ---- a tiny hand-written COLMAP model ----

struct TinyColmap {
  std::string cameras = "# Camera list\n7 PINHOLE 100 80 50 60 49.5 40.25\n";
  // Image 3 is rotated 90 degrees about z (world-to-camera), image 1 is not; file order is not
  // id order.
  std::string images =
      "# Image list\n"
      "3 0.70710678118654757 0 0 0.70710678118654746 0 0 5 7 b.png\n"
      "10.5 20.5 10 11 21 -1 12 22 5\n"
      "1 1 0 0 0 1 2 3 7 sub/a b.png\n"
      "30 40 5\n";
  std::string points =
      "# 3D point list\n"
      "10 0 0 0 255 0 0 0.5 3 0\n"
      "5 1 1 1 0 255 0 0.25 3 2 1 0\n";
};

std::string write_tiny_text(const std::string& tag, const TinyColmap& m) {
  const std::string dir = temp_path("colmap_" + tag);
  std::filesystem::create_directories(dir);
  write_bytes(dir + "/cameras.txt", m.cameras);
  write_bytes(dir + "/images.txt", m.images);
  write_bytes(dir + "/points3D.txt", m.points);
  return dir;
}

template <typename T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

// The same model as TinyColmap, as COLMAP writes it in binary.
std::string write_tiny_binary(const std::string& tag) {
  const std::string dir = temp_path("colmapbin_" + tag);
  std::filesystem::create_directories(dir);
  std::string c;
  put<uint64_t>(c, 1);
  put<int32_t>(c, 7);
  put<int32_t>(c, 1);  // PINHOLE
  put<uint64_t>(c, 100);
  put<uint64_t>(c, 80);
  for (double v : {50.0, 60.0, 49.5, 40.25}) put(c, v);
  write_bytes(dir + "/cameras.bin", c);

  std::string im;
  put<uint64_t>(im, 2);
  auto image = [&](uint32_t id, std::vector<double> qt, const std::string& name,
                   std::vector<std::tuple<double, double, int64_t>> pts) {
    put(im, id);
    for (double v : qt) put(im, v);
    put<uint32_t>(im, 7);
    im += name;
    im += '\0';
    put<uint64_t>(im, pts.size());
    for (const auto& [x, y, p] : pts) {
      put(im, x);
      put(im, y);
      put(im, p);
    }
  };
  image(3, {0.70710678118654757, 0, 0, 0.70710678118654746, 0, 0, 5}, "b.png", {{10.5, 20.5, 10}, {11, 21, -1}, {12, 22, 5}});
  image(1, {1, 0, 0, 0, 1, 2, 3}, "sub/a b.png", {{30, 40, 5}});
  write_bytes(dir + "/images.bin", im);

  std::string p;
  put<uint64_t>(p, 2);
  auto point = [&](uint64_t id, Eigen::Vector3d x, std::vector<std::pair<uint32_t, uint32_t>> track) {
    put(p, id);
    for (int k = 0; k < 3; ++k) put(p, x[k]);
    p += std::string("\x01\x02\x03", 3);
    put(p, 0.5);
    put<uint64_t>(p, track.size());
    for (const auto& [i, k] : track) {
      put(p, i);
      put(p, k);
    }
  };
  point(10, {0, 0, 0}, {{3, 0}});
  point(5, {1, 1, 1}, {{3, 2}, {1, 0}});
  write_bytes(dir + "/points3D.bin", p);
  return dir;
}

void expect_tiny_model(const SfmModel& m) {
  ASSERT_EQ(m.cameras.size(), 1u);
  EXPECT_EQ(m.cameras[0].model, "PINHOLE");
  EXPECT_EQ(m.cameras[0].width, 100u);
  EXPECT_EQ(m.cameras[0].height, 80u);
  EXPECT_EQ(m.cameras[0].K.fx, 50);
  EXPECT_EQ(m.cameras[0].K.fy, 60);
  EXPECT_EQ(m.cameras[0].K.cx, 49.5);
  EXPECT_EQ(m.cameras[0].K.cy, 40.25);
  ASSERT_EQ(m.images.size(), 2u);
  ASSERT_EQ(m.points.size(), 2u);
  // Sorted by id: image 1 first, point 5 first.
  EXPECT_EQ(m.images[0].name, "sub/a b.png");
  EXPECT_EQ(m.images[0].source_id, 1);
  EXPECT_EQ(m.images[1].name, "b.png");
  EXPECT_EQ(m.points[0], Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(m.points[1], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(m.images[0].observed_points, (std::vector<uint32_t>{0}));
  EXPECT_EQ(m.images[1].observed_points, (std::vector<uint32_t>{1, 0}));
  ASSERT_EQ(m.images[1].observed_xy.size(), 2u);
  EXPECT_EQ(m.images[1].observed_xy[1], Eigen::Vector2d(12, 22));

  // Hand-computed: image 1 has R = I, t = (1, 2, 3): camera centre -t.
  Eigen::Matrix4d e1 = Eigen::Matrix4d::Identity();
  e1.topRightCorner<3, 1>() = Eigen::Vector3d(-1, -2, -3);
  EXPECT_LE((m.images[0].camera_to_world - e1).cwiseAbs().maxCoeff(), 1e-12);
  // Image 3: R_wc = Rz(90) = [0 -1 0; 1 0 0; 0 0 1], t = (0, 0, 5): c2w rotation R^T, centre
  // -R^T t = (0, 0, -5).
  Eigen::Matrix4d e3;
  e3 << 0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, -5, 0, 0, 0, 1;
  EXPECT_LE((m.images[1].camera_to_world - e3).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ColmapTiny, TextAndBinaryGiveTheHandComputedModel) {
  expect_tiny_model(io::read_colmap_model(write_tiny_text("ok", TinyColmap{})));
  expect_tiny_model(io::read_colmap_model(write_tiny_binary("ok")));
  expect_tiny_model(io::read_colmap_model(write_tiny_binary("ok2") + "/images.bin"));
}

// Replaces the first occurrence of `from` in one file of the tiny model; expects the error to
// name that file and line.
void expect_text_error(const std::string& tag, std::string TinyColmap::*file, const std::string& from,
                       const std::string& to, const std::string& file_name, int line, const std::string& words) {
  TinyColmap m;
  std::string& s = m.*file;
  const size_t at = s.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
  const std::string dir = write_tiny_text(tag, m);
  const std::string msg = error_of([&] { io::read_colmap_model(dir, io::ColmapFormat::Text); });
  EXPECT_NE(msg.find(dir + "/" + file_name + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find(words), std::string::npos) << msg;
}

TEST(ColmapTiny, MalformedTextNamesFileAndLine) {
  using T = TinyColmap;
  expect_text_error("trunc_header", &T::images, "1 1 0 0 0 1 2 3 7 sub/a b.png", "1 1 0 0 0 1 2 3", "images.txt", 4,
                    "expected CAMERA_ID");
  expect_text_error("trunc_points", &T::images, "10.5 20.5 10 11 21 -1 12 22 5", "10.5 20.5 10 11", "images.txt", 3,
                    "expected POINTS2D y");
  expect_text_error("nonnum", &T::points, "5 1 1 1", "5 1 x 1", "points3D.txt", 3, "'x' is not a number");
  expect_text_error("nan", &T::points, "5 1 1 1", "5 1 nan 1", "points3D.txt", 3, "not finite");
  expect_text_error("few_params", &T::cameras, "50 60 49.5 40.25", "50 60 49.5", "cameras.txt", 2,
                    "expected a camera parameter");
  expect_text_error("many_params", &T::cameras, "50 60 49.5 40.25", "50 60 49.5 40.25 0.1", "cameras.txt", 2,
                    "PINHOLE takes 4 parameters");
  expect_text_error("model", &T::cameras, "PINHOLE", "PINHOLE_X", "cameras.txt", 2, "unknown camera model");
  expect_text_error("qnorm", &T::images, "1 1 0 0 0 1 2 3", "1 1 0 0 0.5 1 2 3", "images.txt", 4, "norm");
  expect_text_error("no_point", &T::images, "30 40 5", "30 40 99", "images.txt", 4, "3D point 99");
  expect_text_error("no_image", &T::points, "3 2 1 0", "3 2 4 0", "points3D.txt", 3, "image 4");
  expect_text_error("bad_idx", &T::points, "3 2 1 0", "3 2 1 7", "points3D.txt", 3, "2D point 7");
  expect_text_error("no_camera", &T::images, "0 0 5 7 b.png", "0 0 5 8 b.png", "images.txt", 2, "camera 8");
  expect_text_error("dup", &T::points, "5 1 1 1", "10 1 1 1", "points3D.txt", 3, "appears twice");
  // The last image lacks its POINTS2D line.
  expect_text_error("no_points_line", &T::images, "\n30 40 5\n", "", "images.txt", 4, "POINTS2D line");

  // A missing file: Error(Io) naming it.
  const std::string dir = write_tiny_text("missing", TinyColmap{});
  std::filesystem::remove(dir + "/points3D.txt");
  const std::string msg = error_of([&] { io::read_colmap_model(dir); }, ErrorCode::Io);
  EXPECT_NE(msg.find(dir + "/points3D.txt"), std::string::npos) << msg;
  const std::string msg2 = error_of([&] { io::read_colmap_model(dir + "/nothing_here"); }, ErrorCode::Io);
  EXPECT_NE(msg2.find("nothing_here"), std::string::npos) << msg2;
}

TEST(ColmapTiny, EveryTruncationOfTheBinaryFilesNamesFileAndOffset) {
  const std::string dir = write_tiny_binary("trunc");
  for (const char* name : {"cameras.bin", "images.bin", "points3D.bin"}) {
    const std::string path = dir + "/" + name;
    const std::string whole = read_bytes(path);
    for (size_t n = 0; n < whole.size(); ++n) {
      write_bytes(path, whole.substr(0, n));
      const std::string msg = error_of([&] { io::read_colmap_model(dir); });
      ASSERT_NE(msg.find(path + ": byte offset "), std::string::npos) << n << ": " << msg;
    }
    // Trailing bytes are as wrong as missing ones.
    write_bytes(path, whole + "x");
    const std::string msg = error_of([&] { io::read_colmap_model(dir); });
    EXPECT_NE(msg.find(path + ": byte offset " + std::to_string(whole.size())), std::string::npos) << msg;
    write_bytes(path, whole);
  }
  expect_tiny_model(io::read_colmap_model(dir));

  // The first image's quaternion starts at byte 8 (count) + 4 (IMAGE_ID).
  std::string im = read_bytes(dir + "/images.bin");
  const double bad = 0.9;
  std::memcpy(&im[12], &bad, sizeof bad);
  write_bytes(dir + "/images.bin", im);
  const std::string msg = error_of([&] { io::read_colmap_model(dir); });
  EXPECT_NE(msg.find(dir + "/images.bin: byte offset 12: quaternion"), std::string::npos) << msg;
}

TEST(ColmapShared, TruncatedRealBinaryNamesFileAndOffset) {
  SKIP_WITHOUT_SHARED_SFM();
  const std::string dir = temp_path("colmap_real_trunc");
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(shared_sfm_dir() + "/cameras.bin", dir + "/cameras.bin",
                             std::filesystem::copy_options::overwrite_existing);
  write_bytes(dir + "/points3D.bin", std::string(8, '\0'));
  const std::string images = read_bytes(shared_sfm_dir() + "/images.bin");
  write_bytes(dir + "/images.bin", images.substr(0, images.size() / 2));
  const std::string msg = error_of([&] { io::read_colmap_model(dir); });
  EXPECT_NE(msg.find(dir + "/images.bin: byte offset "), std::string::npos) << msg;
  // Either the read that runs off the end or a count the rest of the file cannot hold.
  EXPECT_TRUE(msg.find("the file ends") != std::string::npos || msg.find("more bytes, the file has") != std::string::npos)
      << msg;
}

// ---- NVM ----

const std::string kNvmDir = "formats/nvm/";

void expect_camera_line(const scene::SfmModel& m, size_t i, const std::string& name, double focal, Eigen::Vector4d q,
                        Eigen::Vector3d c) {
  const scene::SfmImage& im = m.images.at(i);
  EXPECT_EQ(im.name, name);
  const scene::SfmCamera& cam = m.cameras.at(static_cast<size_t>(im.camera));
  EXPECT_EQ(cam.K.fx, focal);
  EXPECT_EQ(cam.K.fy, focal);
  EXPECT_FALSE(cam.principal_point_known);
  EXPECT_EQ(cam.model, "NVM");
  // NVM's rotation is world-to-camera, c the camera centre.
  const Eigen::Matrix3d r_wc = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  EXPECT_LE((im.camera_to_world.topLeftCorner<3, 3>() - r_wc.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((im.camera_to_world.topRightCorner<3, 1>() - c).cwiseAbs().maxCoeff(), 1e-12);
}

size_t observations(const scene::SfmModel& m) {
  size_t n = 0;
  for (const scene::SfmImage& im : m.images) n += im.observed_points.size();
  return n;
}

TEST(Nvm, AachenDatabaseModel) {
  const std::string path = shared_path(kNvmDir + "aachen_cvpr2018_db.nvm");
  if (path.empty()) GTEST_SKIP() << "SHARED DATA MISSING: " << kNvmDir;
  const auto models = io::read_nvm(path);
  ASSERT_EQ(models.size(), 1u);
  const scene::SfmModel& m = models[0];
  EXPECT_EQ(m.images.size(), 3u);  // the file's header counts: 3 cameras, 5 points
  EXPECT_EQ(m.cameras.size(), 3u);
  EXPECT_EQ(m.points.size(), 5u);
  EXPECT_EQ(observations(m), 4u + 4 + 3 + 3 + 13);
  expect_camera_line(m, 0, "db/1045.jpg", 1084.59, {-0.0305504, -0.212047, 0.12058, 0.969311},
                     {738.038, -6.17486, -41.8371});
  expect_camera_line(m, 2, "db/1135.jpg", 1103.4, {0.0000484722, -0.0201698, 0.127634, 0.991616},
                     {775.482, -8.07969, 41.4042});
  EXPECT_EQ(m.points[0], Eigen::Vector3d(769.607, 14.6241, 19.7262));
  EXPECT_EQ(m.cameras[0].params, (std::vector<double>{1084.59, 0.0810989}));
  // Point 0's first measurement: image 1, u v = 980.898 247.696.
  ASSERT_FALSE(m.images[1].observed_points.empty());
  EXPECT_EQ(m.images[1].observed_points[0], 0u);
  EXPECT_EQ(m.images[1].observed_xy[0], Eigen::Vector2d(980.898, 247.696));

  // Once the image size is known, the principal point goes to the centre and observations follow.
  scene::SfmModel copy = m;
  scene::set_image_size(copy, 1, 1600, 1200);
  EXPECT_EQ(copy.cameras[1].K.cx, 800);
  EXPECT_EQ(copy.cameras[1].K.cy, 600);
  EXPECT_TRUE(copy.cameras[1].principal_point_known);
  EXPECT_LE((copy.images[1].observed_xy[0] - Eigen::Vector2d(1780.898, 847.696)).norm(), 1e-9);
}

TEST(Nvm, TwoModelsInOneFile) {
  const std::string path = shared_path(kNvmDir + "aachen_two_parts.nvm");
  if (path.empty()) GTEST_SKIP() << "SHARED DATA MISSING: " << kNvmDir;
  const auto models = io::read_nvm(path);
  ASSERT_EQ(models.size(), 2u);
  EXPECT_EQ(models[0].images.size(), 2u);
  EXPECT_EQ(models[0].points.size(), 3u);
  EXPECT_EQ(observations(models[0]), 4u + 4 + 3);
  EXPECT_EQ(models[1].images.size(), 1u);
  EXPECT_EQ(models[1].points.size(), 2u);
  EXPECT_EQ(observations(models[1]), 3u + 13);
  expect_camera_line(models[1], 0, "db/1135.jpg", 1103.4, {0.0000484722, -0.0201698, 0.127634, 0.991616},
                     {775.482, -8.07969, 41.4042});
}

const std::string kTinyNvm =
    "NVM_V3\n"
    "\n"
    "2\n"
    "a.jpg 500 1 0 0 0 1 2 3 0.1 0\n"
    "b.jpg 600 0.70710678118654757 0 0 0.70710678118654746 0 0 5 0 0\n"
    "\n"
    "2\n"
    "1 2 3 10 20 30 2 0 7 -1.5 2.5 1 8 3 4\n"
    "4 5 6 10 20 30 1 1 9 5 6\n"
    "\n"
    "0\n";

TEST(Nvm, HandWrittenModelAndFixedK) {
  const std::string path = temp_path("tiny.nvm");
  write_bytes(path, kTinyNvm);
  const auto models = io::read_nvm(path);
  ASSERT_EQ(models.size(), 1u);
  const scene::SfmModel& m = models[0];
  ASSERT_EQ(m.images.size(), 2u);
  Eigen::Matrix4d e0 = Eigen::Matrix4d::Identity();
  e0.topRightCorner<3, 1>() = Eigen::Vector3d(1, 2, 3);  // the camera centre as written
  EXPECT_LE((m.images[0].camera_to_world - e0).cwiseAbs().maxCoeff(), 1e-12);
  Eigen::Matrix4d e1;
  e1 << 0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 5, 0, 0, 0, 1;
  EXPECT_LE((m.images[1].camera_to_world - e1).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(m.images[0].observed_points, (std::vector<uint32_t>{0}));
  EXPECT_EQ(m.images[0].observed_xy[0], Eigen::Vector2d(-1.5, 2.5));
  EXPECT_EQ(m.images[1].observed_points, (std::vector<uint32_t>{0, 1}));

  std::string fixed = kTinyNvm;
  fixed.replace(0, 6, "NVM_V3 FixedK 510 320 520 240 0");
  write_bytes(path, fixed);
  const scene::SfmModel f = io::read_nvm(path).at(0);
  EXPECT_TRUE(f.cameras[0].principal_point_known);
  EXPECT_EQ(f.cameras[0].K.fx, 510);
  EXPECT_EQ(f.cameras[0].K.fy, 520);
  EXPECT_EQ(f.images[0].observed_xy[0], Eigen::Vector2d(318.5, 242.5));
}

void expect_nvm_error(const std::string& tag, const std::string& from, const std::string& to, int line,
                      const std::string& words) {
  std::string s = kTinyNvm;
  const size_t at = s.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
  const std::string path = temp_path("bad_" + tag + ".nvm");
  write_bytes(path, s);
  const std::string msg = error_of([&] { io::read_nvm(path); });
  EXPECT_NE(msg.find(path + ":" + std::to_string(line) + ":"), std::string::npos) << tag << ": " << msg;
  EXPECT_NE(msg.find(words), std::string::npos) << tag << ": " << msg;
}

TEST(Nvm, MalformedFilesNameFileAndLine) {
  expect_nvm_error("magic", "NVM_V3", "NVM_V2", 1, "expected 'NVM_V3'");
  expect_nvm_error("variant", "NVM_V3", "NVM_V3_R9T", 1, "unsupported NVM variant");
  expect_nvm_error("trunc_cam", "a.jpg 500 1 0 0 0 1 2 3 0.1 0", "a.jpg 500 1 0 0", 4, "expected a quaternion value");
  expect_nvm_error("nonnum", "b.jpg 600", "b.jpg 6O0", 5, "'6O0' is not a number");
  expect_nvm_error("qnorm", "a.jpg 500 1 0 0 0", "a.jpg 500 1 0 0 0.5", 4, "norm");
  expect_nvm_error("few_cams", "\n2\na.jpg", "\n3\na.jpg", 7, "is the count before it right?");
  expect_nvm_error("many_points", "\n2\n1 2 3", "\n3\n1 2 3", 11, "is the count before it right?");
  expect_nvm_error("few_points", "\n2\n1 2 3", "\n1\n1 2 3", 9, "the number of cameras");
  expect_nvm_error("bad_image", "1 1 9 5 6", "1 2 9 5 6", 9, "refers to image 2");
  expect_nvm_error("trunc_meas", "1 1 9 5 6", "1 1 9 5", 9, "expected a measurement's v");
  expect_nvm_error("extra_meas", "1 1 9 5 6", "1 1 9 5 6 7", 9, "more fields than its 1 measurements");
  expect_nvm_error("zero", "0.1 0\n", "0.1 1\n", 4, "end with 0");
  const std::string empty = temp_path("empty.nvm");
  write_bytes(empty, "");
  EXPECT_NE(error_of([&] { io::read_nvm(empty); }).find(empty), std::string::npos);
  const std::string missing = temp_path("missing.nvm");
  EXPECT_NE(error_of([&] { io::read_nvm(missing); }, ErrorCode::Io).find(missing), std::string::npos);
}

}  // namespace
}  // namespace focustune::test
