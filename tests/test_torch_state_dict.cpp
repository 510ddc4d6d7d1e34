// The torch.save reader: files from our test-side writer (every layout torch produces), files
// written by real PyTorch in a subprocess, ACE's real head file in shared/, and broken files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "backbone/ace_encoder.h"
#include "common/error.h"
#include "common/half.h"
#include "expect_error.h"
#include "io/torch_state_dict.h"
#include "python_reference.h"
#include "shared_data.h"
#include "test_files.h"
#include "torch_pt_writer.h"
#include "weights/architecture.h"
#include "io/backbone_weights_file.h"

namespace focustune::test {
namespace {

std::vector<float> iota(size_t n, float start = 0.0f, float step = 1.0f) {
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = start + step * static_cast<float>(i);
  return v;
}

TEST(TorchStateDict, ReadsEveryTensorLayoutTheWriterProduces) {
  std::vector<PtTensor> tensors;
  tensors.push_back({"conv.weight", {3, 2, 1, 1}, iota(6, -1.5f, 0.5f)});
  tensors.push_back({"half", {5}, {0.5f, -2.0f, 65504.0f, 1.0f / 1024, 0.0f}, PtType::F16});
  tensors.push_back({"double", {2, 2}, {1.0f, 2.5f, -3.25f, 4.0f}, PtType::F64});
  tensors.push_back({"count", {}, {7.0f}, PtType::I64});
  // A transpose: storage 2x3 row-major, tensor 3x2 with strides (1, 3).
  PtTensor transposed{"transposed", {3, 2}, {}};
  transposed.storage = iota(6);
  transposed.strides = {1, 3};
  tensors.push_back(transposed);
  // Two slices of one storage, the second at an offset.
  PtTensor first{"slice_a", {2}, {}}, second{"slice_b", {3}, {}};
  first.storage = second.storage = iota(8, 10.0f);
  first.strides = second.strides = {1};
  second.storage_offset = 4;
  first.storage_key = second.storage_key = "shared";
  tensors.push_back(first);
  tensors.push_back(second);

  const std::string path = temp_path("layouts.pt");
  write_torch_pt(path, tensors, "my_model");
  const io::StateDict d = io::read_torch_state_dict(path);
  ASSERT_EQ(d.tensors.size(), tensors.size());
  const char* order[] = {"conv.weight", "half", "double", "count", "transposed", "slice_a", "slice_b"};
  for (size_t i = 0; i < d.tensors.size(); ++i) EXPECT_EQ(d.tensors[i].name, order[i]);

  EXPECT_EQ(d.at("conv.weight").shape, (std::vector<int64_t>{3, 2, 1, 1}));
  EXPECT_EQ(d.at("conv.weight").data, iota(6, -1.5f, 0.5f));
  EXPECT_EQ(d.at("conv.weight").dtype, storage::StoredType::F32);
  EXPECT_EQ(d.at("half").dtype, storage::StoredType::F16);
  EXPECT_EQ(d.at("half").data, (std::vector<float>{0.5f, -2.0f, 65504.0f, 1.0f / 1024, 0.0f}));
  EXPECT_EQ(d.at("double").data, (std::vector<float>{1.0f, 2.5f, -3.25f, 4.0f}));
  EXPECT_TRUE(d.at("count").shape.empty());
  EXPECT_EQ(d.at("count").int_data, (std::vector<int64_t>{7}));
  EXPECT_EQ(d.at("transposed").data, (std::vector<float>{0, 3, 1, 4, 2, 5}));
  EXPECT_EQ(d.at("slice_a").data, (std::vector<float>{10, 11}));
  EXPECT_EQ(d.at("slice_b").data, (std::vector<float>{14, 15, 16}));
  std::remove(path.c_str());
}

TEST(TorchStateDict, MismatchNamesMissingExtraAndMisShapedTensors) {
  const std::string path = temp_path("mismatch.pt");
  write_torch_pt(path, {{"a.weight", {2, 3}, iota(6)}, {"b.weight", {4}, iota(4)}, {"extra", {1}, {1.0f}}});
  const io::StateDict d = io::read_torch_state_dict(path);
  EXPECT_EQ(io::state_dict_mismatch(d, {{"a.weight", {2, 3}}, {"b.weight", {4}}, {"extra", {1}}}), "");
  const std::string m = io::state_dict_mismatch(d, {{"a.weight", {3, 2}}, {"b.weight", {4}}, {"c.bias", {2}}});
  EXPECT_NE(m.find("c.bias"), std::string::npos) << m;    // missing
  EXPECT_NE(m.find("extra"), std::string::npos) << m;     // unexpected
  EXPECT_NE(m.find("a.weight"), std::string::npos) << m;  // mis-shaped
  EXPECT_NE(m.find("[2, 3]"), std::string::npos) << m;
  EXPECT_EQ(m.find("b.weight"), std::string::npos) << m;
  const std::string e = error_of([&] { io::require_state_dict(d, {{"a.weight", {2, 3}}}, "a test model"); });
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("a test model"), std::string::npos) << e;
  std::remove(path.c_str());
}

TEST(TorchStateDict, RefusesMissingCorruptAndForeignFiles) {
  EXPECT_NE(error_of([] { io::read_torch_state_dict("/nonexistent/encoder.pt"); }, ErrorCode::Io).find(
                "/nonexistent/encoder.pt"),
            std::string::npos);

  const std::string text = temp_path("text.pt");
  write_bytes(text, "this is not a zip archive");
  EXPECT_NE(error_of([&] { io::read_torch_state_dict(text); }).find(text), std::string::npos);

  // A valid archive cut in half.
  const std::string good = temp_path("good.pt");
  write_torch_pt(good, {{"w", {64}, iota(64)}});
  const std::string bytes = read_bytes(good);
  const std::string cut = temp_path("cut.pt");
  write_bytes(cut, bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(error_of([&] { io::read_torch_state_dict(cut); }).find(cut), std::string::npos);

  // A pickle that would call os.system in Python must be refused, not interpreted.
  const std::string evil = temp_path("evil.pt");
  write_pt_archive(evil, "archive", std::string("\x80\x02") + "cos\nsystem\nX\x02\x00\x00\x00ls\x85R.", {});
  const std::string m = error_of([&] { io::read_torch_state_dict(evil); });
  EXPECT_NE(m.find("os"), std::string::npos) << m;

  // A storage record missing from the archive.
  const std::string no_storage = temp_path("no_storage.pt");
  write_pt_archive(no_storage, "archive", state_dict_pickle({{"w", {4}, iota(4)}}), {});
  EXPECT_NE(error_of([&] { io::read_torch_state_dict(no_storage); }).find("no record"), std::string::npos);

  // A storage shorter than the tensor it backs.
  const std::string short_storage = temp_path("short_storage.pt");
  write_pt_archive(short_storage, "archive", state_dict_pickle({{"w", {4}, iota(4)}}), {{"0", std::string(8, '\0')}});
  const std::string s = error_of([&] { io::read_torch_state_dict(short_storage); });
  EXPECT_NE(s.find("storage"), std::string::npos) << s;

  for (const auto& p : {text, good, cut, evil, no_storage, short_storage}) std::remove(p.c_str());
}

// ACE-encoder-shaped files: names and shapes are checked before anything is uploaded.
std::vector<PtTensor> ace_encoder_tensors() {
  std::vector<PtTensor> t;
  uint32_t seed = 1;
  for (const auto& l : weights::ace_encoder_layer_specs()) {
    const size_t n = size_t(l.out_channels) * l.in_channels * l.kernel * l.kernel;
    std::vector<float> w(n);
    for (auto& x : w) x = static_cast<float>((seed = seed * 1664525u + 1013904223u) >> 8) / 16777216.0f - 0.5f;
    t.push_back({std::string(l.name) + ".weight", {l.out_channels, l.in_channels, l.kernel, l.kernel}, w});
    t.push_back({std::string(l.name) + ".bias", {l.out_channels}, iota(l.out_channels, 0.0f, 1e-3f)});
  }
  return t;
}

TEST(TorchStateDict, AceEncoderWeightsLoadAndBadFilesAreNamed) {
  std::vector<PtTensor> tensors = ace_encoder_tensors();
  const std::string path = temp_path("ace_encoder.pt");
  write_torch_pt(path, tensors);
  const std::vector<weights::ConvLayer> layers = io::load_ace_encoder_weights(path);
  ASSERT_EQ(layers.size(), weights::ace_encoder_layer_specs().size());
  EXPECT_EQ(layers[4].name, "res1_conv1");
  EXPECT_EQ(layers[1].stride, 2);
  EXPECT_EQ(layers[5].pad, 0);  // 1x1
  EXPECT_FALSE(layers.back().relu);
  EXPECT_EQ(layers[3].weight.data, tensors[6].values);

  // fp16 storage (as ACE heads are saved) reads the same values rounded to half.
  for (auto& t : tensors) t.type = PtType::F16;
  write_torch_pt(path, tensors);
  EXPECT_EQ(io::load_ace_encoder_weights(path)[3].weight.data[7], half_to_float(float_to_half(tensors[6].values[7])));

  std::vector<PtTensor> broken = ace_encoder_tensors();
  broken.erase(broken.begin() + 9);                      // res1_conv1.bias missing
  broken[0].shape = {32, 1, 5, 5};                       // conv1.weight mis-shaped
  broken[0].values.resize(32 * 25);
  broken.push_back({"fc1.weight", {2}, {1.0f, 2.0f}});  // a head tensor in an encoder file
  write_torch_pt(path, broken);
  const std::string m = error_of([&] { io::load_ace_encoder_weights(path); });
  EXPECT_NE(m.find(path), std::string::npos) << m;
  EXPECT_NE(m.find("conv1.weight"), std::string::npos) << m;
  EXPECT_NE(m.find(ace_encoder_tensors()[9].name), std::string::npos) << m;
  EXPECT_NE(m.find("fc1.weight"), std::string::npos) << m;
  std::remove(path.c_str());
}

// Real torch.save output, read back and compared value by value with what torch wrote.
TEST(TorchStateDict, ReadsFilesWrittenByPyTorch) {
  FT_REQUIRE_PYTHON(python, "torch");
  const std::string pt = temp_path("torch_written.pt"), txt = temp_path("torch_written.txt");
  const char* script = R"PY(
import sys, torch
g = torch.Generator().manual_seed(3)
d = {}
d["conv.weight"] = torch.randn(8, 3, 3, 3, generator=g)
d["head.weight"] = torch.randn(5, 7, generator=g).half()
d["transposed"] = torch.randn(4, 6, generator=g).t()
big = torch.randn(100, generator=g)
d["slice"] = big[10:30]
d["also_big"] = big
d["mean"] = torch.tensor([[[[1.5]], [[-2.0]], [[0.25]]]])
torch.save(d, sys.argv[1])
with open(sys.argv[2], "w") as f:
    for k, v in d.items():
        f.write(k + " " + " ".join(str(s) for s in v.shape) + "\n")
        f.write(" ".join(repr(float(x)) for x in v.float().flatten().tolist()) + "\n")
)PY";
  ASSERT_EQ(run_python(python, script, shell_quote(pt) + " " + shell_quote(txt)), 0);
  const io::StateDict d = io::read_torch_state_dict(pt);
  std::ifstream f(txt);
  std::string header, values;
  size_t count = 0;
  while (std::getline(f, header) && std::getline(f, values)) {
    std::istringstream hs(header), vs(values);
    std::string name;
    hs >> name;
    std::vector<int64_t> shape;
    for (int64_t s; hs >> s;) shape.push_back(s);
    const storage::TensorFile& t = d.at(name);
    EXPECT_EQ(t.shape, shape) << name;
    std::vector<float> expected;
    for (double v; vs >> v;) expected.push_back(static_cast<float>(v));
    EXPECT_EQ(t.data, expected) << name;
    ++count;
  }
  EXPECT_EQ(count, 6u);
  EXPECT_EQ(d.at("head.weight").dtype, storage::StoredType::F16);
  std::remove(pt.c_str());
  std::remove(txt.c_str());
}

// The other direction: torch.load accepts what the test-side writer produces, views included, so
// the files the other tests feed the reader are real torch files.
TEST(TorchStateDict, PyTorchReadsTheWritersFiles) {
  FT_REQUIRE_PYTHON(python, "torch");
  PtTensor transposed{"transposed", {3, 2}, {}};
  transposed.storage = iota(6);
  transposed.strides = {1, 3};
  PtTensor sliced{"sliced", {3}, {}};
  sliced.storage = iota(8, 10.0f);
  sliced.strides = {2};
  sliced.storage_offset = 1;
  const std::string path = temp_path("for_torch.pt");
  write_torch_pt(path, {{"w", {2, 3}, iota(6, -1.0f, 0.5f)}, {"h", {2}, {0.5f, -4.0f}, PtType::F16}, transposed, sliced,
                        {"n", {}, {9.0f}, PtType::I64}});
  const char* script = R"PY(
import sys, torch
d = torch.load(sys.argv[1])
assert list(d.keys()) == ["w", "h", "transposed", "sliced", "n"], list(d.keys())
assert torch.equal(d["w"], torch.arange(6, dtype=torch.float32).reshape(2, 3) * 0.5 - 1)
assert d["h"].dtype == torch.float16 and d["h"].tolist() == [0.5, -4.0]
assert torch.equal(d["transposed"], torch.arange(6, dtype=torch.float32).reshape(2, 3).t())
assert d["sliced"].tolist() == [11.0, 13.0, 15.0]
assert d["n"].dtype == torch.int64 and int(d["n"]) == 9
)PY";
  EXPECT_EQ(run_python(python, script, shell_quote(path)), 0);
  std::remove(path.c_str());
}

// ACE's own head file (shared/reference): the names and shapes ACE saves, fp16.
TEST(TorchStateDict, ReadsTheReferenceAceHead) {
  const std::string path = shared_path("reference/ace-xfeat-uniform/head.pt");
  if (path.empty()) GTEST_SKIP() << "SHARED DATA MISSING: reference/ace-xfeat-uniform/head.pt under " << shared_root();
  const io::StateDict d = io::read_torch_state_dict(path);
  EXPECT_EQ(d.at("head_skip.weight").shape, (std::vector<int64_t>{512, 64, 1, 1}));
  EXPECT_EQ(d.at("res3_conv1.weight").shape, (std::vector<int64_t>{512, 64, 1, 1}));
  EXPECT_EQ(d.at("0c0.weight").shape, (std::vector<int64_t>{512, 512, 1, 1}));
  EXPECT_EQ(d.at("fc3.weight").shape, (std::vector<int64_t>{4, 512, 1, 1}));
  EXPECT_EQ(d.at("mean").shape, (std::vector<int64_t>{1, 3, 1, 1}));
  EXPECT_EQ(d.at("fc1.weight").dtype, storage::StoredType::F16);
  for (const auto& t : d.tensors)
    for (float v : t.data) ASSERT_TRUE(std::isfinite(v)) << t.name;

  // Value by value against torch.load where PyTorch is available.
  const std::string python = python_with("torch");
  if (python.empty()) {
    std::fprintf(stderr, "PYTHON REFERENCE MISSING: head.pt values not compared with torch.load\n");
    return;
  }
  const std::string txt = temp_path("head_sums.txt");
  const char* script = R"PY(
import sys, torch
d = torch.load(sys.argv[1], map_location="cpu")
with open(sys.argv[2], "w") as f:
    for k, v in d.items():
        v = v.double().flatten()
        f.write("%s %d %.17g %.17g\n" % (k, v.numel(), float(v.sum()), float(v.abs().max()) if v.numel() else 0.0))
)PY";
  ASSERT_EQ(run_python(python, script, shell_quote(path) + " " + shell_quote(txt)), 0);
  std::ifstream f(txt);
  std::string name;
  int64_t n = 0;
  double sum = 0, maxabs = 0;
  size_t count = 0;
  while (f >> name >> n >> sum >> maxabs) {
    const storage::TensorFile& t = d.at(name);
    ASSERT_EQ(t.numel(), n) << name;
    double s = 0, m = 0;
    for (float v : t.data) s += v, m = std::max(m, double(std::fabs(v)));
    EXPECT_NEAR(s, sum, 1e-9 * std::max(1.0, std::fabs(sum)) + 1e-6) << name;
    EXPECT_EQ(m, maxabs) << name;
    ++count;
  }
  EXPECT_EQ(count, d.tensors.size());
  std::remove(txt.c_str());
}

}  // namespace
}  // namespace focustune::test
