// Maps made by ACE's own code: a head .pt on ACE's encoder .pt (issue 5: `eval` and `localize`
// take both), here with random weights of the real architectures written the way torch.save
// writes them. The two commands must agree on the pose, and a head on the wrong backbone is
// refused with a message.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "backbone/ace_encoder.h"
#include "cli_runner.h"
#include "common/numeric.h"
#include "head/head_spec.h"
#include "shared_data.h"
#include "torch_pt_writer.h"
#include "weights/architecture.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> first_line_fields(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::istringstream ss(line);
  std::vector<std::string> f;
  for (std::string t; ss >> t;) f.push_back(t);
  return f;
}

TEST(AceMaps, EvalAndLocalizeTakeAnAceHeadOnAceEncoder) {
  const std::string split = shared_root() + "/data/7scenes_redkitchen/test";
  if (shared_path("data/7scenes_redkitchen/test/rgb/frame-000100.color.jpg").empty())
    GTEST_SKIP() << "SHARED DATA MISSING: data/7scenes_redkitchen/test under " << shared_root();
  const fs::path dir = fs::temp_directory_path() / ("focustune_ace_maps_" + std::to_string(::getpid()));
  fs::create_directories(dir);

  std::vector<PtTensor> encoder;
  uint32_t seed = 11;
  for (const auto& l : weights::ace_encoder_layer_specs()) {
    const float s = 1.0f / std::sqrt(float(l.in_channels * l.kernel * l.kernel));
    encoder.push_back({std::string(l.name) + ".weight", {l.out_channels, l.in_channels, l.kernel, l.kernel},
                       random_vector(size_t(l.out_channels) * l.in_channels * l.kernel * l.kernel, seed++, -s, s)});
    encoder.push_back({std::string(l.name) + ".bias", {l.out_channels}, random_vector(l.out_channels, seed++, -s, s)});
  }
  const std::string enc = (dir / "ace_encoder.pt").string();
  write_torch_pt(enc, encoder);

  head::HeadSpec spec;
  spec.in_channels = 512;
  spec.width = 64;  // ACE's heads are 512 wide; the file format does not care, and 64 keeps this quick
  const head::HeadParams h = head::init_head(spec, 3);
  std::vector<PtTensor> head_tensors;
  for (const head::Layer& l : h.layers) {
    head_tensors.push_back({l.name + ".weight", {l.out, l.in, 1, 1}, l.weight, PtType::F16});
    head_tensors.push_back({l.name + ".bias", {l.out}, l.bias, PtType::F16});
  }
  head_tensors.push_back({"mean", {1, 3, 1, 1}, {0.1f, -0.2f, 0.5f}});
  head_tensors.push_back({"max_scale", {1}, {4.0f}});
  head_tensors.push_back({"min_scale", {1}, {0.01f}});
  head_tensors.push_back({"max_inv_scale", {1}, {0.25f}});
  head_tensors.push_back({"min_inv_scale", {1}, {100.0f}});
  head_tensors.push_back({"h_beta", {1}, {float(std::log(2.0) / 0.75)}});
  const std::string head_pt = (dir / "head.pt").string();
  write_torch_pt(head_pt, head_tensors);

  const std::string src = " --ace-head " + head_pt + " --backbone ace --weights " + enc + " --height 120 ";
  const std::string ev = (dir / "eval.txt").string(), lo = (dir / "localize.txt").string();
  CliRun r = run_cli("eval" + src + split + " --limit 1 --out " + ev);
  ASSERT_EQ(r.code, 0) << r.output;
  r = run_cli("localize" + src + split + "/rgb/frame-000100.color.jpg --intrinsics " + split +
              "/calibration/frame-000100.calibration.txt --out " + lo);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto e = first_line_fields(ev), l = first_line_fields(lo);
  ASSERT_EQ(e.size(), 11u);
  ASSERT_EQ(l.size(), 9u);
  EXPECT_EQ(l[0], "frame-000100.color.jpg");
  for (size_t k = 0; k < 8; ++k) EXPECT_EQ(l[k], e[k]) << "field " << k;
  EXPECT_EQ(l[8], e[10]);

  // The 512-d head on XFeat's 64-d features: refused, naming both sizes.
  if (!shared_path("weights/xfeat/xfeat.onnx").empty()) {
    r = run_cli("eval --ace-head " + head_pt + " " + split + " --limit 1 --shared " + shared_root());
    EXPECT_EQ(r.code, 3) << r.output;
    EXPECT_NE(r.output.find("512-d"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("64"), std::string::npos) << r.output;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace focustune::test
