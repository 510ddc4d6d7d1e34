// Dataset layout readers (ACE / DSAC*, 7-Scenes raw, Cambridge Landmarks) and the frame <-> SfM
// image matcher: the real redkitchen splits in shared/, hand-written tiny datasets, broken files.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "expect_error.h"
#include "common/error.h"
#include "io/ace_dataset.h"
#include "io/cambridge_dataset.h"
#include "io/nvm_model.h"
#include "io/sevenscenes_dataset.h"
#include "io/sfm_match.h"
#include "shared_data.h"
#include "test_files.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  write_bytes(p.string(), text);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A rotation about z by 90 degrees (camera-to-world) with translation (1, 2, 3).
const char* kPoseText =
    "0 -1 0 1\n"
    "1 0 0 2\n"
    "0 0 1 3\n"
    "0 0 0 1\n";

geometry::Pose pose_of_text() {
  geometry::Pose p;
  p << 0, -1, 0, 1, 1, 0, 0, 2, 0, 0, 1, 3, 0, 0, 0, 1;
  return p;
}

// ---- ACE layout ----

fs::path write_ace_split(const std::string& tag) {
  const fs::path dir = temp_path("ace_" + tag);
  fs::remove_all(dir);
  for (const char* f : {"frame-000002.color.jpg", "frame-000000.color.jpg", "frame-000001.color.png"})
    write_file(dir / "rgb" / f, "not decoded");
  write_file(dir / "rgb" / "notes.md", "not an image");
  for (const char* f : {"frame-000000", "frame-000001", "frame-000002"})
    write_file(dir / "poses" / (std::string(f) + ".pose.txt"), kPoseText);
  write_file(dir / "calibration" / "frame-000000.calibration.txt", "525.0\n");
  // fx != fy and an off-centre principal point, as a 3x3 K.
  write_file(dir / "calibration" / "frame-000001.calibration.txt", "500 0 300.5\n0 510 250.25\n0 0 1\n");
  write_file(dir / "calibration" / "frame-000002.calibration.txt", "  6.0e2 \r\n");
  return dir;
}

TEST(AceDataset, FocalOnlyAndFullKCalibration) {
  const fs::path dir = write_ace_split("ok");
  const scene::Dataset ds = io::read_ace_split(dir.string());
  ASSERT_EQ(ds.frames.size(), 3u);
  EXPECT_EQ(ds.frames[0].name, "frame-000000.color.jpg");
  EXPECT_EQ(ds.frames[1].name, "frame-000001.color.png");
  EXPECT_EQ(ds.frames[2].name, "frame-000002.color.jpg");
  EXPECT_EQ(ds.frames[1].image_path, (dir / "rgb" / "frame-000001.color.png").string());
  for (const scene::Frame& f : ds.frames) EXPECT_EQ(f.camera_to_world, pose_of_text()) << f.name;

  const scene::Frame& focal = ds.frames[0];
  EXPECT_TRUE(focal.principal_point_is_centre);
  EXPECT_EQ(focal.K.fx, 525);
  EXPECT_EQ(focal.K.fy, 525);
  const geometry::Intrinsics k0 = focal.intrinsics(640, 480);
  EXPECT_EQ(k0.cx, 320);
  EXPECT_EQ(k0.cy, 240);

  const scene::Frame& full = ds.frames[1];
  EXPECT_FALSE(full.principal_point_is_centre);
  EXPECT_EQ(full.K.fx, 500);
  EXPECT_EQ(full.K.fy, 510);
  EXPECT_EQ(full.K.cx, 300.5);
  EXPECT_EQ(full.K.cy, 250.25);
  const geometry::Intrinsics k1 = full.intrinsics(640, 480);  // known: not moved to the centre
  EXPECT_EQ(k1.cx, 300.5);
  EXPECT_EQ(k1.cy, 250.25);

  EXPECT_EQ(ds.frames[2].K.fx, 600);
}

TEST(AceDataset, NamesWithDotsPairWithoutTheirExtension) {
  const fs::path dir = temp_path("ace_dots");
  fs::remove_all(dir);
  for (const char* f : {"img.01", "img.02"}) {
    write_file(dir / "rgb" / (std::string(f) + ".png"), "x");
    write_file(dir / "poses" / (std::string(f) + ".txt"), kPoseText);
    write_file(dir / "calibration" / (std::string(f) + ".txt"), std::string(f) == "img.01" ? "400" : "410");
  }
  const scene::Dataset ds = io::read_ace_split(dir.string());
  ASSERT_EQ(ds.frames.size(), 2u);
  EXPECT_EQ(ds.frames[0].K.fx, 400);
  EXPECT_EQ(ds.frames[1].K.fx, 410);
}

TEST(AceDataset, MissingFilesNameTheImage) {
  {
    const fs::path dir = write_ace_split("nopose");
    fs::remove(dir / "poses" / "frame-000002.pose.txt");
    const std::string msg = error_of([&] { io::read_ace_split(dir.string()); });
    EXPECT_TRUE(contains(msg, "'frame-000002.color.jpg' has no pose file")) << msg;
  }
  {
    const fs::path dir = write_ace_split("nocalib");
    fs::remove(dir / "calibration" / "frame-000001.calibration.txt");
    const std::string msg = error_of([&] { io::read_ace_split(dir.string()); });
    EXPECT_TRUE(contains(msg, "'frame-000001.color.png' has no calibration file")) << msg;
  }
  {
    const fs::path dir = write_ace_split("norgb");
    fs::remove_all(dir / "rgb");
    const std::string msg = error_of([&] { io::read_ace_split(dir.string()); }, ErrorCode::Io);
    EXPECT_TRUE(contains(msg, (dir / "rgb").string())) << msg;
  }
}

// Writes `text` as frame-000001's pose (or calibration) and expects an error naming it and `where`.
void expect_split_error(const std::string& tag, const char* folder, const char* file, const std::string& text,
                        const std::string& where, const std::string& words) {
  const fs::path dir = write_ace_split(tag);
  const fs::path p = dir / folder / file;
  write_file(p, text);
  const std::string msg = error_of([&] { io::read_ace_split(dir.string()); });
  EXPECT_TRUE(contains(msg, p.string() + ":" + where + ":")) << tag << ": " << msg;
  EXPECT_TRUE(contains(msg, words)) << tag << ": " << msg;
}

TEST(AceDataset, BadPosesNameFileAndLine) {
  const char* pose = "frame-000001.pose.txt";
  expect_split_error("nan", "poses", pose, "0 -1 0 1\n1 0 nan 2\n0 0 1 3\n0 0 0 1\n", "2", "not finite");
  expect_split_error("inf", "poses", pose, "0 -1 0 1\n1 0 0 2\n0 0 1 -inf\n0 0 0 1\n", "3", "not finite");
  // Finite but absurd: squared in the first distance it would overflow to infinity.
  expect_split_error("huge", "poses", pose, "0 -1 0 1e308\n1 0 0 2\n0 0 1 3\n0 0 0 1\n", "1", "beyond");
  expect_split_error("word", "poses", pose, "0 -1 0 1\n1 0 0 2\n0 0 one 3\n0 0 0 1\n", "3", "'one' is not a number");
  expect_split_error("scaled", "poses", pose, "0 -1 0 1\n1.1 0 0 2\n0 0 1 3\n0 0 0 1\n", "2", "rotation row 2 has norm");
  // Unit rows that are not orthogonal: only the whole rotation is wrong.
  expect_split_error("skewed", "poses", pose, "1 0 0 1\n0.6 0.8 0 2\n0 0 1 3\n0 0 0 1\n", "1-3", "not orthonormal");
  expect_split_error("mirror", "poses", pose, "1 0 0 1\n0 1 0 2\n0 0 -1 3\n0 0 0 1\n", "1-3", "reflection");
  expect_split_error("short", "poses", pose, "0 -1 0 1\n1 0 0 2\n0 0 1\n0 0 0 1\n", "3", "expected a matrix value");
  expect_split_error("long", "poses", pose, "0 -1 0 1\n1 0 0 2 5\n0 0 1 3\n0 0 0 1\n", "2", "after 4 values");
  expect_split_error("lastrow", "poses", pose, "0 -1 0 1\n1 0 0 2\n0 0 1 3\n0 0 1 1\n", "4", "0 0 0 1");
  expect_split_error("rows", "poses", pose, "0 -1 0 1\n1 0 0 2\n0 0 1 3\n", "3", "ends after 3 rows");
  expect_split_error("extra", "poses", pose, std::string(kPoseText) + "1 2 3 4\n", "5", "after the 4x4");
  const char* calib = "frame-000001.calibration.txt";
  expect_split_error("four", "calibration", calib, "500 510\n320 240\n", "1-2", "4 values; expected 1");
  expect_split_error("skew", "calibration", calib, "500 3 320\n0 500 240\n0 0 1\n", "1-3", "skew");
  expect_split_error("neg", "calibration", calib, "-525\n", "1", "not positive");
  expect_split_error("calnum", "calibration", calib, "\n525x\n", "2", "'525x' is not a number");
}

TEST(AceDataset, SharedRedkitchenSplits) {
  const std::string probe = shared_path("data/7scenes_redkitchen/train/poses/frame-000000.pose.txt");
  if (probe.empty()) GTEST_SKIP() << "SHARED DATA MISSING: data/7scenes_redkitchen/";
  const fs::path scene = fs::path(probe).parent_path().parent_path().parent_path();
  const scene::Dataset train = io::read_ace_split((scene / "train").string());
  const scene::Dataset test = io::read_ace_split((scene / "test").string());
  ASSERT_EQ(train.frames.size(), 500u);
  ASSERT_EQ(test.frames.size(), 300u);
  EXPECT_EQ(train.frames[0].name, "frame-000000.color.jpg");
  EXPECT_EQ(train.frames[100].name, "frame-000200.color.jpg");  // 100-199 are test frames
  EXPECT_EQ(test.frames[0].name, "frame-000100.color.jpg");
  for (const scene::Dataset* ds : {&train, &test})
    for (const scene::Frame& f : ds->frames) {
      ASSERT_TRUE(f.principal_point_is_centre) << f.name;
      ASSERT_EQ(f.K.fx, 525.0);
      ASSERT_EQ(f.K.fy, 525.0);
    }
  EXPECT_EQ(train.frames[0].intrinsics(640, 480).cx, 320.0);
  // frame-000000.pose.txt's first and last rotation values as written.
  EXPECT_DOUBLE_EQ(train.frames[0].camera_to_world(0, 0), 9.093128999999999795e-01);
  EXPECT_DOUBLE_EQ(train.frames[0].camera_to_world(2, 3), 2.965691699999999931e-01);
}

// ---- 7-Scenes raw ----

fs::path write_7scenes(const std::string& tag) {
  const fs::path dir = temp_path("7scenes_" + tag);
  fs::remove_all(dir);
  for (const char* seq : {"seq-01", "seq-02"})
    for (const char* f : {"frame-000000", "frame-000001"}) {
      write_file(dir / seq / (std::string(f) + ".color.png"), "x");
      write_file(dir / seq / (std::string(f) + ".depth.png"), "x");
      write_file(dir / seq / (std::string(f) + ".pose.txt"), kPoseText);
    }
  write_file(dir / "TrainSplit.txt", "sequence2\n\nsequence1\n");
  return dir;
}

TEST(SevenScenes, RawSequences) {
  const fs::path dir = write_7scenes("ok");
  const scene::Dataset all = io::read_7scenes_sequences(dir.string());
  ASSERT_EQ(all.frames.size(), 4u);
  EXPECT_EQ(all.frames[0].name, "seq-01/frame-000000.color.png");
  EXPECT_EQ(all.frames[3].name, "seq-02/frame-000001.color.png");
  EXPECT_EQ(all.frames[3].image_path, (dir / "seq-02" / "frame-000001.color.png").string());
  for (const scene::Frame& f : all.frames) {
    EXPECT_EQ(f.K.fx, 525);
    EXPECT_EQ(f.K.fy, 525);
    EXPECT_EQ(f.K.cx, 320);
    EXPECT_EQ(f.K.cy, 240);
    EXPECT_FALSE(f.principal_point_is_centre);
    EXPECT_EQ(f.camera_to_world, pose_of_text());
  }
  const std::vector<std::string> split = io::read_7scenes_split_file((dir / "TrainSplit.txt").string());
  EXPECT_EQ(split, (std::vector<std::string>{"seq-02", "seq-01"}));
  const scene::Dataset two = io::read_7scenes_sequences(dir.string(), {"seq-02"});
  ASSERT_EQ(two.frames.size(), 2u);
  EXPECT_EQ(two.frames[0].name, "seq-02/frame-000000.color.png");
}

TEST(SevenScenes, Errors) {
  const fs::path dir = write_7scenes("bad");
  EXPECT_TRUE(contains(error_of([&] { io::read_7scenes_sequences(dir.string(), {"seq-03"}); }, ErrorCode::Io),
                       (dir / "seq-03").string()));
  fs::remove(dir / "seq-02" / "frame-000001.pose.txt");
  EXPECT_TRUE(contains(error_of([&] { io::read_7scenes_sequences(dir.string()); }),
                       (dir / "seq-02" / "frame-000001.color.png").string()));
  write_file(dir / "seq-01" / "frame-000001.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1 x\n");
  EXPECT_TRUE(contains(error_of([&] { io::read_7scenes_sequences(dir.string(), {"seq-01"}); }),
                       (dir / "seq-01" / "frame-000001.pose.txt").string() + ":4:"));
  write_file(dir / "TestSplit.txt", "sequence1\nseq 2\n");
  EXPECT_TRUE(contains(error_of([&] { io::read_7scenes_split_file((dir / "TestSplit.txt").string()); }),
                       (dir / "TestSplit.txt").string() + ":2:"));
}

// ---- Cambridge Landmarks ----

const char* kCambridgeHeader = "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n";

TEST(Cambridge, ListPosesAndNvmIntrinsics) {
  const fs::path dir = temp_path("cambridge_ok");
  fs::remove_all(dir);
  write_file(dir / "dataset_train.txt", std::string(kCambridgeHeader) +
                                            "seq1/frame00002.png 1 2 3 0.5 0.5 0.5 0.5\n"
                                            "seq1/frame00001.png 10 20 30 1 0 0 0\n");
  const scene::Dataset ds = io::read_cambridge(dir.string());
  ASSERT_EQ(ds.frames.size(), 2u);
  EXPECT_EQ(ds.frames[0].name, "seq1/frame00001.png");
  EXPECT_EQ(ds.frames[0].image_path, (dir / "seq1" / "frame00001.png").string());
  geometry::Pose e0 = geometry::Pose::Identity();
  e0.topRightCorner<3, 1>() = Eigen::Vector3d(10, 20, 30);
  EXPECT_LE((ds.frames[0].camera_to_world - e0).cwiseAbs().maxCoeff(), 1e-12);
  // Hand-computed: q = (0.5, 0.5, 0.5, 0.5) is the world-to-camera rotation
  // R = [0 0 1; 1 0 0; 0 1 0]; camera-to-world is R^T with the centre (1, 2, 3) as translation.
  geometry::Pose e1;
  e1 << 0, 1, 0, 1, 0, 0, 1, 2, 1, 0, 0, 3, 0, 0, 0, 1;
  EXPECT_LE((ds.frames[1].camera_to_world - e1).cwiseAbs().maxCoeff(), 1e-12);
  // The world point 1 m above the centre is on the camera's +x axis: x_cam = R (X - c) = (1, 0, 0).
  const Eigen::Vector4d x = ds.frames[1].camera_to_world * Eigen::Vector4d(1, 0, 0, 1);
  EXPECT_LE((x.head<3>() - Eigen::Vector3d(1, 2, 4)).norm(), 1e-12);
  EXPECT_TRUE(ds.frames[0].principal_point_is_centre);

  // The reconstruction names .jpg where the list names .png; focal lengths come from it.
  const fs::path nvm = dir / "reconstruction.nvm";
  write_file(nvm,
             "NVM_V3\n\n3\n"
             "seq1/frame00001.jpg 1000 1 0 0 0 10 20 30 0 0\n"
             "seq1/frame00002.jpg 1100 0.5 0.5 0.5 0.5 1 2 3 0 0\n"
             "seq9/frame00001.jpg 1200 1 0 0 0 0 0 0 0 0\n"
             "\n0\n\n0\n");
  const scene::SfmModel model = io::read_nvm(nvm.string()).at(0);
  const io::SfmMatch match = io::match_frames_to_sfm(ds, model, 2);
  EXPECT_EQ(match.matched, 2u);
  EXPECT_EQ(match.by_path_stem, 2u);
  EXPECT_EQ(match.model_image_of_frame, (std::vector<int32_t>{0, 1}));
  scene::Dataset with_k = ds;
  io::intrinsics_from_sfm(with_k, model, match, 0.5);
  EXPECT_EQ(with_k.frames[0].K.fx, 500);
  EXPECT_EQ(with_k.frames[1].K.fy, 550);
  EXPECT_TRUE(with_k.frames[1].principal_point_is_centre);
  EXPECT_EQ(with_k.frames[1].intrinsics(960, 540).cx, 480);
  // The NVM pose agrees with the list's.
  EXPECT_LE((model.images[1].camera_to_world - ds.frames[1].camera_to_world).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Cambridge, MalformedListsNameFileAndLine) {
  const fs::path dir = temp_path("cambridge_bad");
  auto expect = [&](const std::string& body, int line, const std::string& words) {
    write_file(dir / "dataset_test.txt", std::string(kCambridgeHeader) + "seq1/a.png 1 2 3 1 0 0 0\n" + body);
    const std::string msg = error_of([&] { io::read_cambridge(dir.string(), "dataset_test.txt"); });
    EXPECT_TRUE(contains(msg, (dir / "dataset_test.txt").string() + ":" + std::to_string(line) + ":")) << msg;
    EXPECT_TRUE(contains(msg, words)) << msg;
  };
  expect("seq1/b.png 1 2 3 1 0 0\n", 5, "expected a quaternion value");
  expect("seq1/b.png 1 2 z 1 0 0 0\n", 5, "'z' is not a number");
  expect("seq1/b.png 1 2 3 1 0 0 0.5\n", 5, "norm");
  expect("seq1/b.png 1 2 3 1 0 0 0 9\n", 5, "after the quaternion");
  expect("\nseq1/a.png 1 2 3 1 0 0 0\n", 6, "listed twice (first on line 4)");
  EXPECT_TRUE(contains(error_of([&] { io::read_cambridge(dir.string(), "nope.txt"); }, ErrorCode::Io), "nope.txt"));
}

// ---- matching ----

scene::Dataset dataset_named(const std::vector<std::string>& names) {
  scene::Dataset ds;
  ds.root = "ds";
  for (const std::string& n : names) ds.frames.push_back(scene::Frame{n, n, geometry::Pose::Identity(), {}, true});
  return ds;
}

scene::SfmModel model_named(const std::vector<std::string>& names) {
  scene::SfmModel m;
  m.path = "model";
  m.cameras.resize(1);
  for (const std::string& n : names) {
    scene::SfmImage im;
    im.name = n;
    im.camera = 0;
    m.images.push_back(im);
  }
  return m;
}

TEST(SfmMatch, PreferenceOrderAndAmbiguousBasenames) {
  const scene::Dataset ds = dataset_named({"a/x.png", "b/x.png", "c/y.png", "d/z.png", "e/w.png", "q.png"});
  const scene::SfmModel m = model_named({"z.jpg", ".\\c\\y.png", "x.png", "other/w.png", "q.png", "r.png"});
  const io::SfmMatch s = io::match_frames_to_sfm(ds, m, 1);
  // x.png is two frames' basename: not matched. c/y.png by exact path ('\' and "./" normalised),
  // q.png exactly, w.png by basename, z by basename without extension.
  EXPECT_EQ(s.model_image_of_frame, (std::vector<int32_t>{-1, -1, 1, 0, 3, 4}));
  EXPECT_EQ(s.matched, 4u);
  EXPECT_EQ(s.by_exact_path, 2u);
  EXPECT_EQ(s.by_path_stem, 0u);
  EXPECT_EQ(s.by_basename, 1u);
  EXPECT_EQ(s.by_basename_stem, 1u);

  const std::string msg = error_of([&] { io::match_frames_to_sfm(ds, m, 5); }, ErrorCode::InvalidArgument);
  EXPECT_TRUE(contains(msg, "matched 4 of 6")) << msg;
  EXPECT_TRUE(contains(msg, "frame 'a/x.png'")) << msg;
  EXPECT_TRUE(contains(msg, "model image 'x.png'")) << msg;

  scene::Dataset copy = ds;
  EXPECT_TRUE(contains(error_of([&] { io::intrinsics_from_sfm(copy, m, s); }, ErrorCode::InvalidArgument), "a/x.png"));
}

}  // namespace
}  // namespace focustune::test
