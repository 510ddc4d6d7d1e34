// `focustune features` against an independent PyTorch evaluation of the same weights
// (tools/reference/features.py, run in a subprocess), on real redkitchen frames; and its errors.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "cli_runner.h"
#include "common/numeric.h"
#include "storage/npy.h"
#include "python_reference.h"
#include "shared_data.h"
#include "test_files.h"

namespace focustune::test {
namespace {

const std::string kFrame = "data/7scenes_redkitchen/test/rgb/frame-000100.color.jpg";

std::string features_script() { return std::string(FOCUSTUNE_SOURCE_DIR) + "/tools/reference/features.py"; }

// max |ours - ref| over the map relative to max |ref| (the issue's "1e-3 relative, max over the map").
double map_relative_error(const storage::NpyArray& ours, const storage::NpyArray& ref) {
  EXPECT_EQ(ours.shape, ref.shape);
  return max_error_relative_to_scale(ours.data, ref.data);  // infinite on a size mismatch
}

int run_reference(const std::string& python, const std::string& args) {
  const std::string cmd = shell_quote(python) + " " + shell_quote(features_script()) + " " + args;
  return std::system(cmd.c_str()) == 0 ? 0 : 1;
}

#define FT_REQUIRE_SHARED(var, relative)                                                                \
  const std::string var = shared_path(relative);                                                        \
  if (var.empty()) GTEST_SKIP() << "SHARED DATA MISSING: " << (relative) << " not found under " << shared_root()

TEST(FeaturesCli, XFeatMatchesPyTorchOnARedkitchenFrame) {
  FT_REQUIRE_SHARED(frame, kFrame);
  FT_REQUIRE_SHARED(weights, "weights/xfeat/xfeat.onnx");
  FT_REQUIRE_PYTHON(python, "torch onnx numpy PIL");
  const std::string ours = temp_path("xfeat_ours.npy"), ref = temp_path("xfeat_ref.npy"),
                    normalized = temp_path("xfeat_norm.npy");
  const CliRun r = run_cli("features " + shell_quote(frame) + " --weights " + shell_quote(weights) + " --out " + ours);
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_EQ(run_reference(python, shell_quote(frame) + " " + ref + " --backbone xfeat --weights " + shell_quote(weights)),
            0);
  const storage::NpyArray a = storage::read_npy(ours), b = storage::read_npy(ref);
  EXPECT_EQ(a.shape, (std::vector<int64_t>{64, 60, 80}));
  EXPECT_LE(map_relative_error(a, b), 1e-3);

  // --normalize: the same descriptors scaled to unit length.
  ASSERT_EQ(run_cli("features " + shell_quote(frame) + " --normalize --out " + normalized).code, 0);
  const storage::NpyArray n = storage::read_npy(normalized);
  ASSERT_EQ(n.data.size(), b.data.size());
  const size_t cells = 60 * 80;
  double worst = 0;
  for (size_t i = 0; i < cells; i += 37) {
    double norm = 0;
    for (size_t c = 0; c < 64; ++c) norm += double(b.data[c * cells + i]) * b.data[c * cells + i];
    norm = std::sqrt(norm);
    for (size_t c = 0; c < 64; ++c)
      worst = std::max(worst, std::fabs(n.data[c * cells + i] - b.data[c * cells + i] / norm));
  }
  EXPECT_LE(worst, 1e-3);
  for (const auto& p : {ours, ref, normalized}) std::remove(p.c_str());
}

// Any weights in ACE's .pt format: random ones saved by torch itself. A reduced height keeps the
// 50-GFLOP encoder quick on a CPU driver and exercises the antialiased resize as well.
TEST(FeaturesCli, AceEncoderMatchesPyTorchOnARedkitchenFrame) {
  FT_REQUIRE_SHARED(frame, kFrame);
  FT_REQUIRE_PYTHON(python, "torch numpy PIL");
  const std::string pt = temp_path("ace_random.pt"), ours = temp_path("ace_ours.npy"), ref = temp_path("ace_ref.npy");
  const char* make_weights = R"PY(
import sys, torch
g = torch.Generator().manual_seed(7)
layers = [("conv1", 1, 32, 3), ("conv2", 32, 64, 3), ("conv3", 64, 128, 3), ("conv4", 128, 256, 3),
          ("res1_conv1", 256, 256, 3), ("res1_conv2", 256, 256, 1), ("res1_conv3", 256, 256, 3),
          ("res2_conv1", 256, 512, 3), ("res2_conv2", 512, 512, 1), ("res2_conv3", 512, 512, 3),
          ("res2_skip", 256, 512, 1)]
d = {}
for name, cin, cout, k in layers:
    d[name + ".weight"] = torch.randn(cout, cin, k, k, generator=g) * (2.0 / (cin * k * k)) ** 0.5
    d[name + ".bias"] = torch.randn(cout, generator=g) * 0.1
torch.save(d, sys.argv[1])
)PY";
  ASSERT_EQ(run_python(python, make_weights, shell_quote(pt)), 0);
  const CliRun r = run_cli("features " + shell_quote(frame) + " --backbone ace --weights " + pt + " --height 120 --out " + ours);
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_EQ(run_reference(python, shell_quote(frame) + " " + ref + " --backbone ace --height 120 --weights " + pt), 0);
  const storage::NpyArray a = storage::read_npy(ours), b = storage::read_npy(ref);
  EXPECT_EQ(a.shape, (std::vector<int64_t>{512, 15, 20}));
  EXPECT_LE(map_relative_error(a, b), 1e-3);
  for (const auto& p : {pt, ours, ref}) std::remove(p.c_str());
}

TEST(FeaturesCli, BadInputsAreNamedAndLeaveOutputsAlone) {
  const std::string out = temp_path("keep.npy");
  write_bytes(out, "previous result");

  CliRun r = run_cli("features /nonexistent/frame.png --out " + out);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/frame.png"), std::string::npos) << r.output;

  const std::string corrupt = temp_path("corrupt.jpg");
  write_bytes(corrupt, std::string("\xff\xd8\xff\xe0 not really a jpeg", 24));
  r = run_cli("features " + corrupt + " --out " + out);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find(corrupt), std::string::npos) << r.output;

  const std::string pgm = temp_path("small.pgm");  // a valid 16x16 gray image
  write_bytes(pgm, "P5\n16 16\n255\n" + std::string(256, '\x80'));
  const std::string bad_weights = temp_path("bad.onnx");
  write_bytes(bad_weights, "not a model");
  r = run_cli("features " + pgm + " --weights " + bad_weights + " --out " + out);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find(bad_weights), std::string::npos) << r.output;

  r = run_cli("features " + pgm + " --backbone ace --out " + out);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("--weights"), std::string::npos) << r.output;

  r = run_cli("features " + pgm + " --backbone resnet --out " + out);
  EXPECT_EQ(r.code, 2) << r.output;

  if (!shared_path("weights/xfeat/xfeat.onnx").empty()) {
    r = run_cli("features " + pgm + " --out /nonexistent/dir/f.npy");
    EXPECT_EQ(r.code, 3) << r.output;
    EXPECT_NE(r.output.find("/nonexistent/dir/f.npy"), std::string::npos) << r.output;
    // And a good run over the old file replaces it whole.
    r = run_cli("features " + pgm + " --height 16 --out " + out);
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(storage::read_npy(out).shape, (std::vector<int64_t>{64, 2, 2}));
  } else {
    EXPECT_EQ(read_bytes(out), "previous result");
  }
  for (const auto& p : {out, corrupt, pgm, bad_weights}) std::remove(p.c_str());
}

}  // namespace
}  // namespace focustune::test
