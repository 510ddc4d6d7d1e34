// The ONNX reader and the XFeat architecture check, on the shared xfeat.onnx and on models the
// tests derive from it through the protobuf API.
//
// The test target does not get onnx_proto's compile definitions (it links the library, which
// links onnx_proto privately); the library is built with ONNX_ML=1, so use the same message set.
#ifndef ONNX_ML
#define ONNX_ML 1
#endif
#include <onnx/onnx_pb.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <numeric>

#include <unistd.h>

#include "expect_error.h"
#include "io/onnx_model.h"
#include "shared_data.h"
#include "test_files.h"
#include "weights/architecture.h"

namespace focustune::test {
namespace {

using io::OnnxModel;
using weights::XFeatWeights;

std::string xfeat_path() { return shared_path("weights/xfeat/xfeat.onnx"); }

#define REQUIRE_XFEAT(path)                                                                                   \
  const std::string path = xfeat_path();                                                                      \
  if (path.empty())                                                                                           \
    GTEST_SKIP() << "SHARED DATA MISSING: weights/xfeat/xfeat.onnx not found under " << shared_root()        \
                 << " (set FOCUSTUNE_SHARED); skipping the XFeat ONNX test"

double sum(const std::vector<float>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

// Values printed from the shared file with /usr/bin/python3, onnx 1.12 + numpy 1.24:
//   onnx.numpy_helper.to_array(init) per conv, w.ravel()[0], w.ravel()[-1], b[0],
//   w.astype(float64).sum(), b.astype(float64).sum()
struct Expected {
  const char* name;
  std::vector<int64_t> shape;
  float w_first, w_last, b_first;
  double w_sum, b_sum;
};
const std::vector<Expected> kPython = {
    {"block1.0", {4, 1, 3, 3}, 0.302880526f, -0.4626939f, -0.00469783321f, -0.148864582, -0.0092975311},
    {"block1.3", {24, 8, 3, 3}, -0.340428472f, -0.0544624738f, 0.19391419f, -8.16307309, 2.40037873},
    {"skip1", {24, 1, 1, 1}, 0.041039113f, -0.386767209f, 0.923408091f, -3.09231902, 11.4889964},
    {"block3.0", {64, 24, 3, 3}, 0.157948196f, 0.0448562726f, -0.125632286f, -81.952331, 25.4124336},
    {"block5.3", {64, 128, 1, 1}, 0.0408636555f, 0.207939029f, 0.879044473f, -46.7360349, 15.7467254},
    {"fusion.2", {64, 64, 1, 1}, 0.199841574f, -0.829690933f, 1.83552849f, 4.25416906, 2.71220301},
};

TEST(OnnxModel, ReadsXFeatNodesAndInitializers) {
  REQUIRE_XFEAT(path);
  const OnnxModel m = io::read_onnx_model(path);
  // Counts from python: len(graph.node), len(graph.initializer), opset_import.
  EXPECT_EQ(m.nodes.size(), 1044u);
  EXPECT_EQ(m.initializers.size(), 58u);
  EXPECT_EQ(m.opset, 12);
  EXPECT_EQ(m.constants.size(), 493u);  // one per Constant node
  ASSERT_EQ(m.inputs.size(), 1u);
  EXPECT_EQ(m.inputs[0].name, "input");
  EXPECT_EQ(m.inputs[0].dims, (std::vector<int64_t>{1, 3, 640, 640}));
  ASSERT_EQ(m.outputs.size(), 3u);
  EXPECT_EQ(m.outputs[0].name, "output");

  EXPECT_EQ(m.nodes[0].op_type, "ReduceMean");
  EXPECT_EQ(m.nodes[0].get_ints("axes", {}), std::vector<int64_t>{1});
  const io::OnnxNode& conv = m.nodes[6];  // Conv_6: block1.1
  EXPECT_EQ(conv.name, "Conv_6");
  EXPECT_EQ(conv.get_ints("strides", {}), (std::vector<int64_t>{2, 2}));
  EXPECT_EQ(conv.get_ints("pads", {}), (std::vector<int64_t>{1, 1, 1, 1}));
  EXPECT_EQ(conv.get_int("group", 0), 1);
  EXPECT_EQ(m.nodes[49].get_string("mode", ""), "linear");
  EXPECT_FLOAT_EQ(m.nodes[3].get_float("epsilon", 0.0f), 9.999999747378752e-06f);
  EXPECT_THROW(conv.get_int("strides", 0), Error);  // INTS read as INT

  const storage::TensorFile* w = m.find_tensor("1271");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->shape, (std::vector<int64_t>{8, 4, 3, 3}));
  EXPECT_EQ(w->dtype, storage::StoredType::F32);
  EXPECT_FLOAT_EQ(w->data[0], -0.00256012217f);  // python: block1.1 w.ravel()[0]
  // Constant nodes: Constant_12 holds the int64 pads of Pad_13; Constant_1 the norm scale.
  const storage::TensorFile* pads = m.find_tensor("147");
  ASSERT_NE(pads, nullptr);
  EXPECT_EQ(pads->dtype, storage::StoredType::I64);
  EXPECT_EQ(pads->int_data, std::vector<int64_t>(8, 0));
  EXPECT_EQ(m.find_tensor("124")->data, std::vector<float>{1.0f});
  EXPECT_EQ(m.find_tensor("no such tensor"), nullptr);
}

TEST(OnnxModel, ExtractsXFeatDescriptorPath) {
  REQUIRE_XFEAT(path);
  const XFeatWeights w = io::load_xfeat_onnx(path);
  const auto& specs = weights::xfeat_layer_specs();
  ASSERT_EQ(w.layers.size(), specs.size());
  ASSERT_EQ(w.layers.size(), 20u);
  for (size_t i = 0; i < specs.size(); ++i) {
    const weights::ConvLayer& l = w.layers[i];
    EXPECT_EQ(l.name, specs[i].name);
    EXPECT_EQ(l.weight.shape, (std::vector<int64_t>{specs[i].out_channels, specs[i].in_channels, specs[i].kernel,
                                                    specs[i].kernel}))
        << l.name;
    EXPECT_EQ(l.bias.shape, std::vector<int64_t>{specs[i].out_channels}) << l.name;
    EXPECT_EQ(l.stride, specs[i].stride) << l.name;
    EXPECT_EQ(l.pad, specs[i].kernel / 2) << l.name;
    EXPECT_EQ(l.relu, specs[i].relu) << l.name;
  }
  // python: sum of the sizes of the 20 convs' weights and biases (the heads hold the rest of
  // the file's 659,282 float parameters).
  EXPECT_EQ(w.parameter_count(), 634192);
  EXPECT_FLOAT_EQ(w.instance_norm_epsilon, 1e-5f);
  EXPECT_EQ(w.descriptor_output, "output");

  for (const Expected& e : kPython) {
    const weights::ConvLayer& l = w.layer(e.name);
    EXPECT_EQ(l.weight.shape, e.shape) << e.name;
    // Exact: the file's float32 values, copied.
    EXPECT_EQ(l.weight.data.front(), e.w_first) << e.name;
    EXPECT_EQ(l.weight.data.back(), e.w_last) << e.name;
    EXPECT_EQ(l.bias.data.front(), e.b_first) << e.name;
    // Sums in double of float32 values: only the printed 9 significant digits differ.
    EXPECT_NEAR(sum(l.weight.data), e.w_sum, 1e-6 * std::max(1.0, std::abs(e.w_sum))) << e.name;
    EXPECT_NEAR(sum(l.bias.data), e.b_sum, 1e-6 * std::max(1.0, std::abs(e.b_sum))) << e.name;
  }
  EXPECT_THROW(w.layer("block6.0"), Error);
}

TEST(OnnxModel, RefusesMissingTruncatedAndForeignFiles) {
  try {
    io::read_onnx_model("/nonexistent/dir/model.onnx");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/model.onnx"), std::string::npos) << e.what();
  }

  const std::string text = temp_path("text.onnx");
  write_bytes(text, "this is a plain text file, not a protobuf message\n");
  std::string msg = error_of([&] { io::read_onnx_model(text); });
  EXPECT_NE(msg.find(text), std::string::npos) << msg;
  std::remove(text.c_str());

  const std::string empty = temp_path("empty.onnx");
  write_bytes(empty, "");
  msg = error_of([&] { io::read_onnx_model(empty); });
  EXPECT_NE(msg.find("not an ONNX model"), std::string::npos) << msg;
  std::remove(empty.c_str());

  REQUIRE_XFEAT(path);
  const std::string bytes = read_bytes(path);
  for (size_t keep : {bytes.size() / 2, bytes.size() - 1, size_t{100}}) {
    msg = error_of([&] { io::parse_onnx_model(bytes.data(), keep, "cut.onnx"); });
    EXPECT_NE(msg.find("cut.onnx"), std::string::npos) << "kept " << keep << ": " << msg;
  }
}

// ---- modified graphs, written through the protobuf API ----

class ModifiedXFeat : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = xfeat_path();
    if (path_.empty())
      GTEST_SKIP() << "SHARED DATA MISSING: weights/xfeat/xfeat.onnx not found under " << shared_root()
                   << " (set FOCUSTUNE_SHARED); skipping the modified-graph tests";
    const std::string bytes = read_bytes(path_);
    ASSERT_TRUE(proto_.ParseFromString(bytes));
  }

  onnx::NodeProto& node(const std::string& name) {
    for (auto& n : *proto_.mutable_graph()->mutable_node())
      if (n.name() == name) return n;
    throw std::runtime_error("test bug: no node " + name);
  }
  onnx::AttributeProto& attr(const std::string& node_name, const std::string& attr_name) {
    for (auto& a : *node(node_name).mutable_attribute())
      if (a.name() == attr_name) return a;
    throw std::runtime_error("test bug: no attribute " + attr_name);
  }
  void drop_node(const std::string& name) {
    auto* nodes = proto_.mutable_graph()->mutable_node();
    for (int i = 0; i < nodes->size(); ++i)
      if (nodes->Get(i).name() == name) {
        nodes->DeleteSubrange(i, 1);
        return;
      }
    throw std::runtime_error("test bug: no node " + name);
  }

  // The message the check gives for the modified model, written to a file and read back.
  std::string check_error() {
    const std::string file = temp_path("modified.onnx");
    {
      std::ofstream f(file, std::ios::binary);
      EXPECT_TRUE(proto_.SerializeToOstream(&f));
    }
    std::string msg = error_of([&] { io::load_xfeat_onnx(file); });
    EXPECT_NE(msg.find(file), std::string::npos) << msg;
    std::remove(file.c_str());
    return msg;
  }

  std::string path_;
  onnx::ModelProto proto_;
};

TEST_F(ModifiedXFeat, UnmodifiedCopyPasses) {
  const std::string bytes = proto_.SerializeAsString();
  EXPECT_EQ(io::extract_xfeat_weights(io::parse_onnx_model(bytes.data(), bytes.size(), "copy.onnx")).layers.size(), 20u);
}

TEST_F(ModifiedXFeat, RefusesChangedStride) {
  auto& strides = attr("Conv_21", "strides");  // block3.0
  strides.set_ints(0, 1);
  strides.set_ints(1, 1);
  const std::string msg = check_error();
  EXPECT_NE(msg.find("layer block3.0 (node Conv_21): expected conv 24->64 3x3 stride 2 pad 1, found conv 24->64 3x3 "
                     "stride 1 pad 1"),
            std::string::npos)
      << msg;
}

TEST_F(ModifiedXFeat, RefusesChangedChannelCount) {
  // block3.0's weight 1286 cut to 32 output channels.
  for (auto& t : *proto_.mutable_graph()->mutable_initializer())
    if (t.name() == "1286") {
      t.set_dims(0, 32);
      t.mutable_raw_data()->resize(32 * 24 * 9 * 4);
    }
  const std::string msg = check_error();
  EXPECT_NE(msg.find("layer block3.0 (node Conv_21): expected conv 24->64 3x3 stride 2 pad 1, found conv 24->32"),
            std::string::npos)
      << msg;
}

TEST_F(ModifiedXFeat, RefusesDroppedRelu) {
  drop_node("Relu_22");  // after block3.0
  const std::string msg = check_error();
  EXPECT_NE(msg.find("layer block3.0 (node Conv_21): expected a ReLU after the conv"), std::string::npos) << msg;
}

TEST_F(ModifiedXFeat, RefusesDroppedResize) {
  drop_node("Resize_49");  // up(x4)
  const std::string msg = check_error();
  EXPECT_NE(msg.find("fusion upsampling of block4's output: expected a Resize reading block4's output"), std::string::npos)
      << msg;
}

TEST_F(ModifiedXFeat, RefusesAlignCornersResize) {
  attr("Resize_58", "coordinate_transformation_mode").set_s("align_corners");
  const std::string msg = check_error();
  EXPECT_NE(msg.find("fusion upsampling of block5's output (node Resize_58): expected bilinear resize"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("coordinates align_corners"), std::string::npos) << msg;
}

TEST_F(ModifiedXFeat, RefusesMissingSkipAdd) {
  // block2 reading block1's output directly: the skip connection is gone.
  node("Conv_17").set_input(0, "146");
  drop_node("Add_16");
  const std::string msg = check_error();
  EXPECT_NE(msg.find("block2's input: expected Add nodes summing block1's output (read by Conv Conv_17); skip1's "
                     "output (read by nothing), but no Add adds two of them"),
            std::string::npos)
      << msg;
}

TEST_F(ModifiedXFeat, RefusesWrongPooling) {
  auto& k = attr("AveragePool_14", "kernel_shape");
  k.set_ints(0, 2);
  k.set_ints(1, 2);
  const std::string msg = check_error();
  EXPECT_NE(msg.find("skip1 pooling (node AveragePool_14): expected average pool 4x4 stride 4 pad 0, found kernel [2x2]"),
            std::string::npos)
      << msg;
}

TEST_F(ModifiedXFeat, RefusesAffineInstanceNorm) {
  for (auto& n : *proto_.mutable_graph()->mutable_node())
    if (n.name() == "Constant_1") {  // the scale input of InstanceNormalization_3
      auto* t = n.mutable_attribute(0)->mutable_t();
      const float two = 2.0f;
      t->set_raw_data(std::string(reinterpret_cast<const char*>(&two), 4));
    }
  const std::string msg = check_error();
  EXPECT_NE(msg.find("instance normalisation (node InstanceNormalization_3): expected no affine part"),
            std::string::npos)
      << msg;
}

TEST_F(ModifiedXFeat, RefusesFusionOutputThatIsNotAGraphOutput) {
  proto_.mutable_graph()->mutable_output(0)->set_name("renamed");
  const std::string msg = check_error();
  EXPECT_NE(msg.find("are not a graph output"), std::string::npos) << msg;
}

}  // namespace
}  // namespace focustune::test
