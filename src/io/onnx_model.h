#pragma once
// Reading ONNX models (the XFeat backbone ships as one) into plain C++ structures, and checking
// that a graph is exactly the XFeat architecture (docs/backbones.md#xfeat) before its weights are
// used. The protobuf types stay inside onnx_model.cpp.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "weights/conv_weights.h"
#include "storage/tensor_file.h"

namespace focustune::io {

struct OnnxAttribute {
  enum class Type { Float, Int, String, Tensor, Floats, Ints, Strings, Other };
  std::string name;
  Type type = Type::Other;
  float f = 0.0f;
  int64_t i = 0;
  std::string s;
  std::vector<float> floats;
  std::vector<int64_t> ints;
  std::vector<std::string> strings;
  storage::TensorFile tensor;  // Type::Tensor only
};

const char* onnx_attribute_type_name(OnnxAttribute::Type t);

struct OnnxNode {
  std::string op_type, name, domain;
  std::vector<std::string> inputs, outputs;  // an omitted optional input is ""
  std::vector<OnnxAttribute> attributes;

  const OnnxAttribute* find(const std::string& attr) const;
  // The attribute's value, or `fallback` when absent; an attribute of another type is an
  // Error(Format) naming the node.
  int64_t get_int(const std::string& attr, int64_t fallback) const;
  float get_float(const std::string& attr, float fallback) const;
  std::string get_string(const std::string& attr, const std::string& fallback) const;
  std::vector<int64_t> get_ints(const std::string& attr, const std::vector<int64_t>& fallback) const;
};

struct OnnxValueInfo {
  std::string name;
  int32_t elem_type = 0;       // onnx::TensorProto::DataType (1 = float)
  std::vector<int64_t> dims;   // -1 where the dimension is symbolic or unknown
};

struct OnnxModel {
  std::string path;  // for messages
  int64_t ir_version = 0;
  int64_t opset = 0;  // of the default ("" / "ai.onnx") domain
  std::string producer;
  std::vector<OnnxNode> nodes;              // in graph order
  std::vector<storage::TensorFile> initializers;     // in file order
  std::map<std::string, storage::TensorFile> constants;  // Constant nodes' values, by output name
  std::vector<OnnxValueInfo> inputs;        // graph inputs that are not initialisers
  std::vector<OnnxValueInfo> outputs;

  // An initialiser or a Constant node's value by tensor name; nullptr when neither.
  const storage::TensorFile* find_tensor(const std::string& name) const;
};

// Error(Io) when the file cannot be read, Error(Format) when it is not a well-formed ONNX model
// (messages name the file). Initialisers of float32, float16, float64, int64 and int32 are
// converted; other element types are kept with dtype Other and no data.
OnnxModel read_onnx_model(const std::string& path);
// The same from bytes in memory; `name` stands for the file in messages.
OnnxModel parse_onnx_model(const void* data, size_t size, const std::string& name);

// ---- XFeat ----

// Walks the graph from its input along the descriptor path and checks every node against the
// table; the first difference is an Error(Format) like
//   "xfeat.onnx: layer block3.0 (node Conv_21): expected conv 24->64 3x3 stride 2 pad 1, found conv 24->32 3x3 stride 2 pad 1".
// Nodes off the path (the keypoint and heatmap heads) are ignored.
weights::XFeatWeights extract_xfeat_weights(const OnnxModel& model);
inline weights::XFeatWeights load_xfeat_onnx(const std::string& path) { return extract_xfeat_weights(read_onnx_model(path)); }

}  // namespace focustune::io
