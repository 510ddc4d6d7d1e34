#pragma once
// A seconds-long mapping budget on tests/synthetic_scene.h's tiny_scene_options() scene, and the
// fixture that renders that scene for each test (test_map_synthetic.cpp, test_map_checkpoint.cpp).
#include <filesystem>
#include <string>

#include "gpu_test.h"
#include "mapping/map_scene.h"
#include "shared_data.h"
#include "synthetic_scene.h"
#include "test_files.h"

namespace focustune::test {

inline mapping::MapOptions tiny_map_options(const SyntheticScene& scene, const std::string& weights) {
  mapping::MapOptions o;
  o.input.scene = scene.train();
  o.input.sfm = scene.sfm();
  o.out = scene.root + "/tiny.map";
  o.backbone.weights = weights;
  o.fill.height = 48;
  o.fill.buffer = 2000;
  o.sampling.samples_per_image = 64;
  o.training.epochs = 2;
  o.training.batch = 256;
  o.training.head_width = 16;
  return o;
}

class TinyMapTest : public GpuTest {
 protected:
  void SetUp() override {
    GpuTest::SetUp();
    weights_ = shared_path("weights/xfeat/xfeat.onnx");
    if (weights_.empty()) GTEST_SKIP() << "SHARED DATA MISSING: weights/xfeat/xfeat.onnx under " << shared_root();
    scene_ = write_synthetic_scene(temp_path("tiny_map"), tiny_scene_options());
  }
  void TearDown() override {
    if (!scene_.root.empty()) std::filesystem::remove_all(scene_.root);
    GpuTest::TearDown();
  }
  std::string weights_;
  SyntheticScene scene_;
};

}  // namespace focustune::test
