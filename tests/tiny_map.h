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

inline mapping::MapOptions tiny_map_options(const SyntheticScene& scene, const std::string& weights,
                                            gpu::Context& ctx) {
  mapping::MapOptions o;
  o.scene = scene.train();
  o.sfm = scene.sfm();
  o.out = scene.root + "/tiny.map";
  o.weights = weights;
  o.activations = ctx.info().storage_16bit ? nn::DType::F16 : nn::DType::F32;
  o.height = 48;
  o.buffer = 2000;
  o.samples_per_image = 64;
  o.epochs = 2;
  o.batch = 256;
  o.head_width = 16;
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
