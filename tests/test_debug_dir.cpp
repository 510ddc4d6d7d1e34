// `--debug-dir` on map and eval (src/debug): the writers on hand-made inputs, then a small
// mapping of the synthetic room (tests/synthetic_scene.h) whose pictures are checked against
// what the run reports and against the room's geometry, and the same through the command.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_runner.h"
#include "common/error.h"
#include "debug/eval_pictures.h"
#include "debug/map_pictures.h"
#include "debug/ply_writer.h"
#include "debug/point_cloud.h"
#include "debug/svg_plot.h"
#include "gpu_test.h"
#include "image/augment.h"
#include "io/ace_dataset.h"
#include "io/image_file.h"
#include "storage/npy.h"
#include "jobs/map_job.h"
#include "jobs/map_point_cloud.h"
#include "map/map_file.h"
#include "jobs/evaluate.h"
#include "mapping/map_scene.h"
#include "mapping/permutation.h"
#include "shared_data.h"
#include "synthetic_scene.h"
#include "test_files.h"
#include "train/schedule.h"
#include "jobs/head_sources.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// The "x,y" pairs of each <polyline points="...">.
std::vector<size_t> polyline_lengths(const std::string& svg) {
  std::vector<size_t> lengths;
  const std::string key = "<polyline";
  for (size_t at = svg.find(key); at != std::string::npos; at = svg.find(key, at + 1)) {
    const size_t p = svg.find("points=\"", at) + 8;
    const std::string points = svg.substr(p, svg.find('"', p) - p);
    lengths.push_back(points.empty() ? 0 : count_of(points, " ") + 1);
  }
  return lengths;
}

bool is_svg_document(const std::string& s) {
  return s.rfind("<svg ", 0) == 0 && s.size() > 7 && s.compare(s.size() - 7, 7, "</svg>\n") == 0 &&
         count_of(s, "<g>") == count_of(s, "</g>");
}

struct Ply {
  size_t vertices = 0;
  std::vector<debug::ColouredPoint> points;
  bool ok = false;
};

// Reads back what write_ply writes, by the PLY rules: header lines up to end_header, then 15
// bytes per vertex (3 little-endian floats, 3 bytes).
Ply read_ply(const std::string& bytes) {
  Ply out;
  const std::string end = "end_header\n";
  const size_t body = bytes.find(end);
  if (bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0) != 0 || body == std::string::npos) return out;
  const std::string header = bytes.substr(0, body);
  const size_t v = header.find("element vertex ");
  if (v == std::string::npos) return out;
  out.vertices = std::stoul(header.substr(v + 15));
  const std::string expect_props =
      "property float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  const size_t first = body + end.size();
  if (header.find(expect_props) == std::string::npos || bytes.size() - first != out.vertices * 15) return out;
  for (size_t i = 0; i < out.vertices; ++i) {
    const unsigned char* p = reinterpret_cast<const unsigned char*>(bytes.data() + first + 15 * i);
    float xyz[3];
    for (int k = 0; k < 3; ++k) {
      const uint32_t bits = uint32_t(p[4 * k]) | uint32_t(p[4 * k + 1]) << 8 | uint32_t(p[4 * k + 2]) << 16 |
                            uint32_t(p[4 * k + 3]) << 24;
      std::memcpy(&xyz[k], &bits, 4);
    }
    out.points.push_back({xyz[0], xyz[1], xyz[2], p[12], p[13], p[14]});
  }
  out.ok = true;
  return out;
}

// ---- the writers on their own ----

TEST(DebugSvg, TicksAndThinning) {
  const std::vector<double> unit = debug::nice_ticks(0, 1, 5);
  ASSERT_EQ(unit.size(), 6u);
  for (size_t i = 0; i < unit.size(); ++i) EXPECT_NEAR(unit[i], 0.2 * double(i), 1e-12);
  EXPECT_EQ(debug::nice_ticks(3, 97, 5), (std::vector<double>{20, 40, 60, 80}));
  EXPECT_EQ(debug::nice_ticks(-7, 7, 3), (std::vector<double>{-5, 0, 5}));
  EXPECT_EQ(debug::thin_indices(4, 2000), (std::vector<size_t>{0, 1, 2, 3}));
  const std::vector<size_t> t = debug::thin_indices(5001, 2000);
  ASSERT_EQ(t.size(), 2000u);
  EXPECT_EQ(t.front(), 0u);
  EXPECT_EQ(t.back(), 5000u);
  for (size_t i = 1; i < t.size(); ++i) ASSERT_GT(t[i], t[i - 1]);

  const std::string path = temp_path("training.svg");
  debug::write_training_curve(path, std::vector<records::TrainingRow>(4500, {0, 0, 1e-3, 2.0, 0.5}));
  const std::string svg = read_bytes(path);
  EXPECT_TRUE(is_svg_document(svg));
  EXPECT_EQ(polyline_lengths(svg), (std::vector<size_t>{2000, 2000}));
  EXPECT_NE(svg.find(">loss</text>"), std::string::npos);
  EXPECT_NE(svg.find(">valid share</text>"), std::string::npos);
  fs::remove(path);
}

TEST(DebugPly, HeaderCountAndBodyReadBack) {
  const std::vector<debug::ColouredPoint> pts = {{1.5f, -2.25f, 3.0f, 10, 20, 30}, {0.f, 0.f, -1e-3f, 255, 0, 7}};
  const std::string path = temp_path("points.ply");
  debug::write_ply(path, pts);
  const Ply ply = read_ply(read_bytes(path));
  ASSERT_TRUE(ply.ok);
  ASSERT_EQ(ply.vertices, 2u);
  EXPECT_EQ(ply.points[0].x, 1.5f);
  EXPECT_EQ(ply.points[0].y, -2.25f);
  EXPECT_EQ(ply.points[1].z, -1e-3f);
  EXPECT_EQ(ply.points[1].r, 255);
  EXPECT_EQ(ply.points[1].b, 7);
  EXPECT_EQ(ply.points[0].g, 20);
  fs::remove(path);
}

// A localization made by hand: a 64x48 source resized to 24 rows (half size), 4 x 3 cells, each
// cell's coordinate on its pixel ray at depth 2 under a camera at (1, 2, 3); some cells pushed
// off their ray, one behind the camera, one not finite.
TEST(DebugPointCloud, KeepsTheCellsThatReprojectUnderTheTruePose) {
  image::RgbaImage img;
  img.width = 64;
  img.height = 48;
  for (uint32_t y = 0; y < 48; ++y)
    for (uint32_t x = 0; x < 64; ++x) img.pixels.push_back(x | y << 8 | 7u << 16 | 255u << 24);
  const geometry::Intrinsics K{50, 60, 32, 24};
  geometry::Pose truth = geometry::Pose::Identity();
  truth.topRightCorner<3, 1>() = Eigen::Vector3d(1, 2, 3);
  debug::PredictedCells loc;
  loc.height = 24;
  loc.cells_x = 4;
  loc.cells_y = 3;
  loc.intrinsics = {25, 30, 16, 12};  // K halved
  std::set<size_t> expected;
  for (uint32_t c = 0; c < 12; ++c) {
    const double u = 8.0 * (c % 4) + 4, v = 8.0 * (c / 4) + 4;
    Eigen::Vector3d X = Eigen::Vector3d((u - 16) / 25 * 2, (v - 12) / 30 * 2, 2) + Eigen::Vector3d(1, 2, 3);
    if (c % 3 == 1) X.x() += 9 * 2 / 25.0;   // 9 px off at depth 2 (fx 25): kept
    if (c % 3 == 2) X.x() += 11 * 2 / 25.0;  // 11 px off: dropped
    if (c == 3) X.z() = 3 - 2;                     // behind the camera
    if (c == 6) X.y() = std::numeric_limits<double>::quiet_NaN();
    for (double w : {X.x(), X.y(), X.z()}) loc.scene_coordinates.push_back(w);
    if (c % 3 != 2 && c != 3 && c != 6) expected.insert(c);
  }
  const std::vector<debug::ColouredPoint> kept = debug::frame_points(loc, img, K, truth, 10);
  ASSERT_EQ(kept.size(), expected.size());
  size_t k = 0;
  for (size_t c : expected) {
    const debug::ColouredPoint& p = kept[k++];
    EXPECT_NEAR(p.z, 5.0, 1e-6) << c;
    // The resize halves, so cell centre (8x + 4, 8y + 4) is source pixel (16x + 8, 16y + 8).
    EXPECT_EQ(p.r, 16 * (c % 4) + 8) << c;
    EXPECT_EQ(p.g, 16 * (c / 4) + 8) << c;
    EXPECT_EQ(p.b, 7) << c;
  }
  EXPECT_EQ(jobs::spaced_frames(100, 30).size(), 30u);
  EXPECT_EQ(jobs::spaced_frames(100, 30)[1], 3u);
  EXPECT_EQ(jobs::spaced_frames(5, 30), (std::vector<size_t>{0, 1, 2, 3, 4}));
}

TEST(DebugEvalPictures, FirstFramesAndFailuresUpToTheCap) {
  const eval::PoseError good{1.0, 0.02}, bad_t{1.0, 0.10}, bad_r{5.0, 0.01};
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<eval::PoseError> errors = {good, good, good, good, good, good, bad_t, good, bad_r, {inf, inf}};
  auto chosen = [&](size_t cap) {
    std::vector<size_t> out;
    for (size_t i = 0; i < errors.size(); ++i)
      if (debug::wants_query_picture(i, errors[i], out.size(), cap)) out.push_back(i);
    return out;
  };
  EXPECT_EQ(chosen(20), (std::vector<size_t>{0, 1, 2, 3, 4, 6, 8, 9}));
  EXPECT_EQ(chosen(6), (std::vector<size_t>{0, 1, 2, 3, 4, 6}));
  EXPECT_EQ(chosen(0), std::vector<size_t>{});
  EXPECT_EQ(debug::query_picture_path("D", "seq-01/frame-000012.color.png"), "D/queries/seq-01_frame-000012.png");
  EXPECT_EQ(debug::mask_picture_path("D", 3, "frame-000012.color.png"), "D/masks/visit0003_frame-000012.png");
}

// ---- end to end on the synthetic room ----

// Distance to the nearest face of the room (each a rectangle origin + a u + b v, a, b in [0, 1]).
double distance_to_room(const SyntheticRoom& room, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const SyntheticRoom::Face& f : room.faces()) {
    const double a = std::clamp((p - f.origin).dot(f.u_dual), 0.0, 1.0);
    const double b = std::clamp((p - f.origin).dot(f.v_dual), 0.0, 1.0);
    best = std::min(best, (p - (f.origin + a * f.u + b * f.v)).norm());
  }
  return best;
}

class DebugDirTest : public GpuTest {
 protected:
  static void SetUpTestSuite() {
    root_ = temp_path("debug_dir_scene");
    SyntheticSceneOptions so;
    so.mapping_frames = 12;
    so.test_frames = 10;
    so.points = 4000;
    so.supersample = 1;
    scene_ = write_synthetic_scene(root_, so);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  void SetUp() override {
    GpuTest::SetUp();
    weights_ = shared_path("weights/xfeat/xfeat.onnx");
    if (weights_.empty()) GTEST_SKIP() << "SHARED DATA MISSING: weights/xfeat/xfeat.onnx under " << shared_root();
  }

  // Two passes over the 12 frames at 64 cells per visit fill the buffer exactly; 6 epochs of
  // 256 are 36 iterations of a 64-wide head (seconds on lavapipe).
  mapping::MapOptions options(const std::string& dir) {
    mapping::MapOptions o;
    o.input.scene = scene_.train();
    o.input.sfm = scene_.sfm();
    o.out = root_ + "/debug.map";
    o.backbone.weights = weights_;
    o.backbone.precision = nn::Precision::Auto;
    o.fill.height = 120;
    o.fill.buffer = 12 * 64 * 2;
    o.sampling.samples_per_image = 64;
    o.training.epochs = 6;
    o.training.batch = 256;
    o.training.head_width = 64;
    o.debug.dir = dir;
    o.debug.visits = 1000;  // every visit
    o.debug.buffer = true;
    return o;
  }

  static std::string root_;
  static SyntheticScene scene_;
  std::string weights_;
};
std::string DebugDirTest::root_;
SyntheticScene DebugDirTest::scene_;

TEST_F(DebugDirTest, MapAndEvalPicturesShowWhatTheRunDid) {
  const std::string dir = root_ + "/debug_map";
  // A warm-up share other than ACE's, so the curve below checks that the schedule asked for is
  // the one trained with.
  mapping::MapOptions o = options(dir);
  o.training.warmup = 0.1;
  const jobs::MapJobStats job = jobs::map_scene(ctx(), o);
  const mapping::MapStats& st = job.mapping;
  std::printf("[ map     ] %llu visits, allowed %.3f, %llu iterations, %llu points\n", (unsigned long long)st.visits,
              st.allowed_cell_fraction, (unsigned long long)st.iterations, (unsigned long long)job.debug_points);
  ASSERT_EQ(st.instances, o.fill.buffer);
  // The pictures change nothing: the same map without them, byte for byte.
  mapping::MapOptions plain = o;
  plain.debug.dir.clear();
  plain.out = root_ + "/plain.map";
  jobs::map_scene(ctx(), plain).mapping;
  EXPECT_EQ(read_bytes(plain.out), read_bytes(o.out));
  // ... and the warm-up reaches the trainer: ACE's 0.3 trains other weights.
  mapping::MapOptions ace_warmup = plain;
  ace_warmup.training.warmup = 0.3;
  ace_warmup.out = root_ + "/ace_warmup.map";
  jobs::map_scene(ctx(), ace_warmup);
  const map::Map ours = map::read_map(o.out), ace = map::read_map(ace_warmup.out);
  EXPECT_EQ(ours.metadata.at("warmup"), "0.1");
  EXPECT_EQ(ace.metadata.count("warmup"), 0u);
  ASSERT_EQ(ours.clusters.size(), 1u);
  ASSERT_EQ(ace.clusters.size(), 1u);
  EXPECT_NE(ours.clusters[0].layers[0].weight, ace.clusters[0].layers[0].weight);

  // buffer0_*.npy: every instance a cell centre of its visit, each visit's cells the ones its
  // picture below marks (the pictures come from the sampler's own output, not the buffer).
  const storage::NpyArray features = storage::read_npy(dir + "/buffer0_features.npy");
  const storage::NpyArray bpixels = storage::read_npy(dir + "/buffer0_pixels.npy");
  const storage::NpyArray bvisits = storage::read_npy(dir + "/buffer0_visits.npy");
  const storage::NpyArray table = storage::read_npy(dir + "/buffer0_visit_table.npy");
  ASSERT_EQ(features.shape, (std::vector<int64_t>{int64_t(o.fill.buffer), 64}));
  ASSERT_EQ(bpixels.shape, (std::vector<int64_t>{int64_t(o.fill.buffer), 2}));
  ASSERT_EQ(bvisits.shape, (std::vector<int64_t>{int64_t(o.fill.buffer)}));
  ASSERT_EQ(table.shape, (std::vector<int64_t>{int64_t(st.visits), 16}));
  for (float v : features.data) ASSERT_TRUE(std::isfinite(v));
  std::vector<std::set<std::pair<int, int>>> buffer_cells(st.visits);
  for (size_t i = 0; i < o.fill.buffer; ++i) {
    const float v = bvisits.data[i], x = bpixels.data[2 * i], y = bpixels.data[2 * i + 1];
    ASSERT_TRUE(v >= 0 && v < float(st.visits) && v == std::floor(v)) << i;
    if (i > 0) {
      ASSERT_GE(v, bvisits.data[i - 1]) << "instances are stored in fill order";
    }
    ASSERT_EQ(std::fmod(x, 8.0f), 4.0f) << i;
    ASSERT_EQ(std::fmod(y, 8.0f), 4.0f) << i;
    buffer_cells[size_t(v)].insert({int(x) / 8, int(y) / 8});
  }
  for (int64_t r = 0; r < table.shape[0]; ++r) {
    const float* row = &table.data[size_t(r) * 16];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        double dot = 0;
        for (int k = 0; k < 3; ++k) dot += double(row[4 * a + k]) * row[4 * b + k];
        EXPECT_NEAR(dot, a == b ? 1.0 : 0.0, 1e-5) << "visit " << r;
      }
    EXPECT_GT(row[12], 0);
    EXPECT_GT(row[13], 0);
  }

  // masks/: one picture per visit in the fill's order, at the warped size of that visit.
  const scene::Dataset train = io::read_ace_split(o.input.scene);
  size_t pictures = 0, tinted_pixels = 0, pixels = 0, allowed_cells = 0, cells = 0;
  for (uint32_t pass = 0; pictures < st.visits; ++pass)
    for (uint32_t fi : mapping::permutation(12, o.seed, mapping::kFrameOrderStream, pass)) {
      if (pictures == st.visits) break;
      const scene::Frame& f = train.frames[fi];
      const image::Augmentation aug = image::sample_augmentation(o.fill.augmentation, o.seed, fi, pass);
      const image::WarpPlan plan =
          image::plan_warp(scene_.width, scene_.height, f.intrinsics(scene_.width, scene_.height), o.fill.height, aug);
      const std::string path = debug::mask_picture_path(dir, pictures++, f.name);
      const cv::Mat png = cv::imread(path, cv::IMREAD_COLOR);
      ASSERT_FALSE(png.empty()) << path;
      ASSERT_EQ(png.cols, int(plan.width)) << path;
      ASSERT_EQ(png.rows, int(plan.height)) << path;
      std::set<std::pair<int, int>> dotted;
      for (int y = 4; y < png.rows; y += 8)
        for (int x = 4; x < png.cols; x += 8)
          if (png.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 0, 255)) dotted.insert({x / 8, y / 8});
      EXPECT_EQ(dotted, buffer_cells[pictures - 1]) << path;
      const float* row = &table.data[(pictures - 1) * 16];
      EXPECT_TRUE(row[14] > 0 && row[14] < float(plan.width)) << path << ": principal point of the warped visit";
      EXPECT_TRUE(row[15] > 0 && row[15] < float(plan.height)) << path;
      // Tinted: not gray, and a cell is tinted as a whole (judged by its centre pixel). Dots: pure
      // red, one blob per sampled cell.
      auto tinted_at = [&](int x, int y) {
        const cv::Vec3b p = png.at<cv::Vec3b>(y, x);
        return p[0] != p[1] || p[1] != p[2];
      };
      cv::Mat red(png.size(), CV_8U, cv::Scalar(0));
      size_t allowed = 0, tinted = 0, tinted_cell_pixels = 0;
      for (int y = 0; y < png.rows; ++y)
        for (int x = 0; x < png.cols; ++x) {
          tinted += tinted_at(x, y);
          tinted_cell_pixels += tinted_at(std::min(x / 8 * 8 + 4, png.cols - 1), std::min(y / 8 * 8 + 4, png.rows - 1));
          red.at<uchar>(y, x) = png.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 0, 255) ? 255 : 0;
          if (x % 8 == 4 && y % 8 == 4) allowed += tinted_at(x, y);
        }
      EXPECT_EQ(tinted, tinted_cell_pixels) << path;
      tinted_pixels += tinted;
      pixels += size_t(png.rows) * png.cols;
      allowed_cells += allowed;
      cells += size_t((png.cols + 7) / 8) * ((png.rows + 7) / 8);
      cv::Mat labels;
      const int dots = cv::connectedComponents(red, labels, 8) - 1;
      if (allowed >= o.sampling.samples_per_image)
        EXPECT_EQ(dots, int(o.sampling.samples_per_image)) << path;  // drawn without replacement
      else
        EXPECT_TRUE(dots > 0 && dots <= int(allowed)) << path << ": " << dots << " dots";
    }
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir + "/masks")) files += e.path().extension() == ".png";
  EXPECT_EQ(files, st.visits);
  // Every visit is pictured, so the tinted cells are the ones the GPU counted (a cell whose
  // centre lies outside the image is never allowed). The pixel share only approximates it:
  // cells at the border are cut.
  const double share = double(tinted_pixels) / double(pixels);
  std::printf("[ masks   ] %zu pictures, %zu of %zu cells tinted, tinted pixels %.4f, allowed cells %.4f\n", pictures,
              allowed_cells, cells, share, st.allowed_cell_fraction);
  EXPECT_NEAR(double(allowed_cells) / double(cells), st.allowed_cell_fraction, 1e-9);
  EXPECT_NEAR(share, st.allowed_cell_fraction, 0.1 * st.allowed_cell_fraction);

  // training.svg: both curves with a point per iteration.
  const std::string svg = read_bytes(dir + "/training.svg");
  EXPECT_TRUE(is_svg_document(svg));
  EXPECT_EQ(polyline_lengths(svg), (std::vector<size_t>{st.iterations, st.iterations}));

  // training.tsv: a row per iteration that agrees with the stats (first loss, the final loss as
  // the mean of the last 10) and with the one-cycle schedule.
  {
    std::istringstream tsv(read_bytes(dir + "/training.tsv"));
    std::string line;
    ASSERT_TRUE(std::getline(tsv, line));
    EXPECT_EQ(line, "head\titeration\tlr\tloss\tvalid");
    std::vector<double> loss;
    while (std::getline(tsv, line)) {
      std::istringstream row(line);
      uint32_t head = 9;
      uint64_t it = 0;
      double lr = 0, l = 0, valid = -1;
      ASSERT_TRUE(row >> head >> it >> lr >> l >> valid) << line;
      EXPECT_EQ(head, 0u);
      EXPECT_EQ(it, loss.size());
      EXPECT_NEAR(lr, train::one_cycle_lr(it, st.iterations, o.training.schedule()), 1e-5 * lr) << line;
      EXPECT_TRUE(valid >= 0 && valid <= 1) << line;
      loss.push_back(l);
    }
    ASSERT_EQ(loss.size(), st.iterations);
    EXPECT_NEAR(loss.front(), st.first_loss, 1e-6 * st.first_loss);
    double last10 = 0;
    for (size_t i = loss.size() - 10; i < loss.size(); ++i) last10 += loss[i] / 10;
    EXPECT_NEAR(last10, st.final_loss, 1e-6 * st.final_loss);
  }

  // points.ply: what write_point_cloud counted. This small budget leaves the head's depths
  // poor (most points float between the cameras and the walls), so the check is what the
  // filter promises whatever the head: every point lies in front of some mapping view, within
  // 10 px of a cell centre whose source pixel has exactly the point's colour, and inside the room.
  const Ply ply = read_ply(read_bytes(dir + "/points.ply"));
  ASSERT_TRUE(ply.ok);
  EXPECT_EQ(ply.vertices, job.debug_points);
  ASSERT_GT(ply.vertices, 100u);
  struct View {
    image::RgbaImage img;
    image::WarpPlan plan;
    geometry::Pose pose;
  };
  std::vector<View> views;
  for (const scene::Frame& f : train.frames) {
    View v{io::load_image(f.image_path), {}, f.camera_to_world};
    v.plan = image::plan_warp(v.img.width, v.img.height, f.intrinsics(v.img.width, v.img.height), o.fill.height, {});
    views.push_back(std::move(v));
  }
  auto explained = [&](const debug::ColouredPoint& p) {
    const Eigen::Vector3d X(p.x, p.y, p.z);
    for (const View& v : views) {
      const Eigen::Vector3d xc = v.pose.topLeftCorner<3, 3>().transpose() * (X - v.pose.topRightCorner<3, 1>());
      if (xc.z() <= 0) continue;
      const geometry::Intrinsics& K = v.plan.intrinsics;
      const Eigen::Vector2d uv(K.fx * xc.x() / xc.z() + K.cx, K.fy * xc.y() / xc.z() + K.cy);
      for (uint32_t cy = 0; cy < (v.plan.height + 7) / 8; ++cy)
        for (uint32_t cx = 0; cx < (v.plan.width + 7) / 8; ++cx) {
          const Eigen::Vector2d centre(8.0 * cx + 4, 8.0 * cy + 4);
          if ((uv - centre).norm() > 10.01) continue;
          const Eigen::Vector2d src = v.plan.inverse_linear * centre + v.plan.inverse_offset;
          const uint32_t px = v.img.pixels[size_t(src.y()) * v.img.width + size_t(src.x())];
          if ((px & 0xffffff) == (uint32_t(p.r) | uint32_t(p.g) << 8 | uint32_t(p.b) << 16)) return true;
        }
    }
    return false;
  };
  size_t matched = 0, inside = 0;
  std::set<uint32_t> colours;
  std::vector<double> dist;
  const SyntheticRoom room(SyntheticSceneOptions{}.seed);
  for (const debug::ColouredPoint& p : ply.points) {
    matched += explained(p);
    inside += std::abs(p.x) < 2.05 && std::abs(p.y) < 1.55 && std::abs(p.z) < 2.05;
    colours.insert(uint32_t(p.r) | uint32_t(p.g) << 8 | uint32_t(p.b) << 16);
    dist.push_back(distance_to_room(room, Eigen::Vector3d(p.x, p.y, p.z)));
  }
  std::sort(dist.begin(), dist.end());
  std::printf("[ points  ] %zu points, %zu explained by a view, %zu inside the room, %zu colours, median distance "
              "to the walls %.2f m\n", ply.points.size(), matched, inside, colours.size(), dist[dist.size() / 2]);
  EXPECT_EQ(matched, ply.points.size());
  EXPECT_GE(inside, ply.points.size() * 95 / 100);
  EXPECT_GT(colours.size(), ply.vertices / 4);  // the texture, not one colour

  // eval: the error curves and the query pictures of the first frames and the failures.
  const std::string edir = root_ + "/debug_eval";
  localize::HeadSource source = localize::head_source_from_map(o.out);
  jobs::choose_backbone_weights(source, "", [&] { return weights_; });
  source.backbone.precision = o.backbone.precision;
  jobs::EvaluateOptions eo;
  eo.debug_dir = edir;
  const scene::Dataset test = io::read_ace_split(scene_.test());
  const jobs::EvaluationResult res = jobs::evaluate(ctx(), source, test, eo);
  std::set<std::string> expected, written;
  for (size_t i = 0; i < res.frames.size(); ++i) {
    const eval::PoseError& e = res.frames[i].error;
    if (i < 5 || e.translation_m >= 0.10 || e.rotation_deg >= 5) expected.insert(test.frames[i].name);
  }
  for (const scene::Frame& f : test.frames) {
    const cv::Mat png = cv::imread(debug::query_picture_path(edir, f.name), cv::IMREAD_COLOR);
    if (png.empty()) continue;
    written.insert(f.name);
    EXPECT_EQ(png.cols, int(scene_.width));
    EXPECT_EQ(png.rows, int(scene_.height));
  }
  size_t files_q = 0;
  for (const auto& e : fs::directory_iterator(edir + "/queries")) files_q += e.path().extension() == ".png";
  EXPECT_EQ(files_q, written.size());
  EXPECT_EQ(written, expected);
  std::printf("[ eval    ] %zu of %zu frames pictured, median %.2f deg, %.2f cm\n", written.size(), res.frames.size(),
              res.accuracy.median_rotation_deg, res.accuracy.median_translation_cm);
  const std::string curves = read_bytes(edir + "/error_curves.svg");
  EXPECT_TRUE(is_svg_document(curves));
  EXPECT_EQ(polyline_lengths(curves).size(), 2u);
  char median[64];
  std::snprintf(median, sizeof median, "median %.2f deg", res.accuracy.median_rotation_deg);
  EXPECT_NE(curves.find(median), std::string::npos) << median;
}

// SIGINT after the map is written, during the point cloud: stopped at the next frame, the map kept,
// no PLY.
TEST_F(DebugDirTest, AnInterruptDuringThePointCloudKeepsTheMapAndWritesNoPly) {
  const std::string dir = root_ + "/debug_interrupted";
  mapping::MapOptions o = options(dir);
  o.out = root_ + "/interrupted.map";
  o.debug.visits = 1;
  fs::remove(o.out);
  o.stop_requested = [&] { return fs::exists(o.out); };
  try {
    jobs::map_scene(ctx(), o);
    ADD_FAILURE() << "not interrupted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Interrupted);
    EXPECT_NE(std::string(e.what()).find("the map " + o.out + " was written"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(o.out));
  EXPECT_FALSE(fs::exists(dir + "/points.ply"));
}

TEST_F(DebugDirTest, CommandsWriteThePictures) {
  const std::string dir = root_ + "/cli_map", edir = root_ + "/cli_eval", map = root_ + "/cli.map";
  CliRun r = run_cli("map " + scene_.train() + " " + map + " --sfm " + scene_.sfm() + " --weights " + weights_ +
                     " --height 120 --buffer 1536 --samples-per-image 64 --epochs 2 --batch 256 --head-width 64"
                     " --debug-dir " + dir);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("debug pictures in " + dir), std::string::npos) << r.output;
  size_t masks = 0;
  for (const auto& e : fs::directory_iterator(dir + "/masks")) masks += e.path().extension() == ".png";
  EXPECT_EQ(masks, 8u);  // the first 8 of 24 visits
  EXPECT_TRUE(is_svg_document(read_bytes(dir + "/training.svg")));
  EXPECT_TRUE(read_ply(read_bytes(dir + "/points.ply")).ok);
  r = run_cli("-q map " + scene_.train() + " " + map + " --sfm " + scene_.sfm() + " --weights " + weights_ +
              " --height 120 --buffer 1536 --samples-per-image 64 --epochs 1 --batch 256 --head-width 64"
              " --debug-visits 3 --debug-dir " + dir + "3");
  ASSERT_EQ(r.code, 0) << r.output;
  masks = 0;
  for (const auto& e : fs::directory_iterator(dir + "3/masks")) masks += e.path().extension() == ".png";
  EXPECT_EQ(masks, 3u);

  r = run_cli("eval " + map + " " + scene_.test() + " --weights " + weights_ + " --debug-dir " + edir +
              " --debug-queries 3");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(is_svg_document(read_bytes(edir + "/error_curves.svg")));
  std::set<std::string> queries;
  for (const auto& e : fs::directory_iterator(edir + "/queries")) queries.insert(e.path().filename().string());
  // The cap takes the first frames.
  EXPECT_EQ(queries, (std::set<std::string>{"frame-000000.png", "frame-000001.png", "frame-000002.png"}));
}

}  // namespace
}  // namespace focustune::test
