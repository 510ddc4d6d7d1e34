// Mapping a scene end to end (mapping/map_scene.h) at a tiny budget: the first frames of the
// shared 7-Scenes kitchen, its COLMAP model, XFeat, a narrow head.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "backbone/backbone.h"
#include "common/stopwatch.h"
#include "expect_error.h"
#include "gpu_test.h"
#include "io/ace_dataset.h"
#include "map/map_file.h"
#include "mapping/clusters.h"
#include "mapping/map_scene.h"
#include "mapping/map_settings.h"
#include "shared_data.h"
#include "jobs/map_job.h"
#include "io/backbone_weights_file.h"

namespace focustune::test {

namespace fs = std::filesystem;

class MapSceneTest : public GpuTest {
 protected:
  void SetUp() override {
    GpuTest::SetUp();
    weights_ = shared_path("weights/xfeat/xfeat.onnx");
    const std::string probe = shared_path("data/7scenes_redkitchen/sfm/images.bin");
    const std::string pose = shared_path("data/7scenes_redkitchen/train/poses/frame-000000.pose.txt");
    if (weights_.empty() || probe.empty() || pose.empty())
      GTEST_SKIP() << "SHARED DATA MISSING: weights/xfeat/xfeat.onnx or data/7scenes_redkitchen under "
                   << shared_root();
    sfm_ = fs::path(probe).parent_path().string();
    scene_ = fs::path(pose).parent_path().parent_path().string();
    dir_ = fs::temp_directory_path() / ("focustune_map_scene_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
    GpuTest::TearDown();
  }

  mapping::MapOptions options(const std::string& name) const {
    mapping::MapOptions o;
    o.input.scene = scene_;
    o.input.sfm = sfm_;
    o.out = (dir_ / name).string();
    o.backbone.weights = weights_;
    o.backbone.precision = nn::Precision::Auto;
    o.input.max_frames = 20;
    o.fill.height = 120;
    o.fill.buffer = 20000;
    o.sampling.samples_per_image = 256;
    o.training.epochs = 2;
    o.training.batch = 1024;
    o.training.head_width = 64;
    // The radius is in pixels of the mapping images: at a quarter of 480 rows, 5 px at 480 is
    // 1.25 px, the same disc around each cell centre in scene terms.
    o.sampling.radius = 1.25;
    return o;
  }

  static std::string bytes_of(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }

  static mapping::MapStats timed(gpu::Context& ctx, const mapping::MapOptions& o) {
    const auto t0 = std::chrono::steady_clock::now();
    const mapping::MapStats st = jobs::map_scene(ctx, o).mapping;
    std::printf("[ map     ] %s: %llu images, %llu visits, %llu instances, allowed %.3f, %llu iterations, loss %.3f -> "
                "%.3f, valid %.3f, fill %.1f s, train %.1f s, total %.1f s, %llu bytes\n",
                mapping::setting_text(o, "sampling").c_str(), (unsigned long long)st.images, (unsigned long long)st.visits,
                (unsigned long long)st.instances, st.allowed_cell_fraction, (unsigned long long)st.iterations,
                st.first_loss, st.final_loss, st.valid_fraction, st.fill_seconds, st.train_seconds,
                seconds_since(t0),
                (unsigned long long)st.map_bytes);
    return st;
  }

  std::string weights_, sfm_, scene_;
  fs::path dir_;
};

TEST_F(MapSceneTest, FocusMapIsWrittenSensibleAndDeterministic) {
  mapping::MapOptions o = options("focus.map");
  uint64_t fill_calls = 0, train_calls = 0;
  o.progress = [&](const mapping::MapProgress& p) {
    (p.phase == mapping::MapProgress::Phase::Fill ? fill_calls : train_calls)++;
  };
  const mapping::MapStats st = timed(ctx(), o);
  EXPECT_EQ(st.images, 20u);
  EXPECT_GT(st.visits, 0u);
  EXPECT_EQ(fill_calls, st.visits);
  EXPECT_EQ(st.instances, o.fill.buffer);  // 20 frames x several passes fill 20k instances
  EXPECT_GT(st.allowed_cell_fraction, 0.05);
  EXPECT_LT(st.allowed_cell_fraction, 0.4);
  EXPECT_EQ(st.iterations, uint64_t(o.training.epochs) * (o.fill.buffer / o.training.batch));
  EXPECT_EQ(train_calls, st.iterations);
  EXPECT_TRUE(std::isfinite(st.final_loss));
  EXPECT_TRUE(std::isfinite(st.first_loss));
  EXPECT_LT(st.final_loss, st.first_loss);
  EXPECT_GE(st.valid_fraction, 0.0);
  EXPECT_LE(st.valid_fraction, 1.0);
  ASSERT_TRUE(fs::exists(o.out));
  EXPECT_EQ(st.map_bytes, fs::file_size(o.out));

  const map::Map m = map::read_map(o.out);
  auto net = backbone::create_backbone(ctx(), {"xfeat", weights_, nn::Precision::Fp32, io::load_backbone_weights("xfeat", weights_)});
  EXPECT_EQ(m.backbone, "xfeat");
  EXPECT_EQ(m.backbone_hash, net->weights_hash());
  EXPECT_EQ(m.gray_mode, "mean");
  EXPECT_EQ(m.image_height, 120u);
  ASSERT_EQ(m.clusters.size(), 1u);
  EXPECT_EQ(m.clusters[0].spec.width, 64u);
  EXPECT_EQ(m.clusters[0].spec.in_channels, net->channels());
  EXPECT_EQ(m.metadata.at("sampling"), "focus");
  EXPECT_EQ(m.metadata.at("epochs"), "2");
  EXPECT_TRUE(m.clusters[0].mean.allFinite());
  EXPECT_GT(m.clusters[0].mean.norm(), 0.0);

  // The same seed again: a bit-identical file.
  mapping::MapOptions again = options("focus_again.map");
  const mapping::MapStats st2 = timed(ctx(), again);
  EXPECT_EQ(st2.final_loss, st.final_loss);
  EXPECT_TRUE(bytes_of(o.out) == bytes_of(again.out)) << "the same seed gave a different map file";
}

// Two clusters: one shared fill into two buffers, two heads, each with its cluster's mean centre.
TEST_F(MapSceneTest, ClustersTrainOneHeadEachOnTheirOwnFrames) {
  mapping::MapOptions o = options("clusters.map");
  o.clusters = 2;
  o.fill.buffer = 8192;
  o.training.epochs = 1;
  const mapping::MapStats st = timed(ctx(), o);
  ASSERT_EQ(st.clusters.size(), 2u);
  EXPECT_EQ(st.clusters[0].images + st.clusters[1].images, 20u);
  EXPECT_EQ(st.instances, 2 * o.fill.buffer);
  for (const mapping::ClusterStats& c : st.clusters) {
    EXPECT_GT(c.images, 0u);
    EXPECT_EQ(c.instances, o.fill.buffer);
    EXPECT_EQ(c.iterations, o.fill.buffer / o.training.batch);
    EXPECT_TRUE(std::isfinite(c.final_loss));
  }
  EXPECT_EQ(st.iterations, st.clusters[0].iterations + st.clusters[1].iterations);

  // The heads' means are the clusters' mean camera centres, computed here independently.
  const scene::Dataset scene = io::read_ace_split(scene_);
  std::vector<Eigen::Vector3d> centres;
  for (size_t i = 0; i < 20; ++i) centres.push_back(scene.frames[i].camera_to_world.topRightCorner<3, 1>());
  const mapping::Clustering cl = mapping::cluster_cameras(centres, 2, o.seed);
  const map::Map m = map::read_map(o.out);
  ASSERT_EQ(m.clusters.size(), 2u);
  EXPECT_EQ(m.metadata.at("clusters"), "2");
  for (uint32_t c = 0; c < 2; ++c) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    uint32_t n = 0;
    for (size_t i = 0; i < 20; ++i)
      if (cl.cluster_of[i] == c) mean += centres[i], ++n;
    EXPECT_EQ(n, st.clusters[c].images);
    EXPECT_LT((m.clusters[c].mean - mean / n).norm(), 1e-9) << "cluster " << c;
  }
  EXPECT_GT((m.clusters[0].mean - m.clusters[1].mean).norm(), 1e-3);  // 20 frames span a few cm
  // Different buffers and initialisations: different weights.
  EXPECT_NE(m.clusters[0].layers[0].weight, m.clusters[1].layers[0].weight);
}

TEST_F(MapSceneTest, UniformSamplingAllowsEveryValidCell) {
  mapping::MapOptions o = options("uniform.map");
  o.sampling.mode = mapping::SamplingMode::Uniform;
  o.input.sfm.clear();  // not needed without the focus mask
  o.training.epochs = 1;
  // Without rotation or zoom-out every cell is valid, so every cell must be allowed (with the
  // default augmentation about 10% of the cells fall outside the rotated frame).
  o.fill.augmentation.angle_max_deg = 0;
  o.fill.augmentation.scale_min = o.fill.augmentation.scale_max = 1;
  const mapping::MapStats st = timed(ctx(), o);
  EXPECT_GT(st.allowed_cell_fraction, 0.9);
  EXPECT_EQ(st.instances, o.fill.buffer);
  EXPECT_TRUE(std::isfinite(st.final_loss));
  EXPECT_EQ(map::read_map(o.out).metadata.at("sampling"), "uniform");
}

TEST_F(MapSceneTest, MissingInputsAreNamed) {
  mapping::MapOptions no_model = options("no_model.map");
  no_model.input.sfm = (dir_ / "no_such_model").string();
  std::string msg = error_of([&] { jobs::map_scene(ctx(), no_model).mapping; }, ErrorCode::Io);
  EXPECT_NE(msg.find("no_such_model"), std::string::npos) << msg;

  mapping::MapOptions no_scene = options("no_scene.map");
  no_scene.input.scene = (dir_ / "no_such_scene").string();
  msg = error_of([&] { jobs::map_scene(ctx(), no_scene).mapping; }, ErrorCode::Io);
  EXPECT_NE(msg.find("no_such_scene"), std::string::npos) << msg;

  mapping::MapOptions focus_without_model = options("focus_without_model.map");
  focus_without_model.input.sfm.clear();
  msg = error_of([&] { jobs::map_scene(ctx(), focus_without_model).mapping; }, ErrorCode::InvalidArgument);
  EXPECT_NE(msg.find("--sfm"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(no_model.out));
  EXPECT_FALSE(fs::exists(no_scene.out));
}

}  // namespace focustune::test
