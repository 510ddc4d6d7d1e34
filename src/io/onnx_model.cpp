#include "io/onnx_model.h"

#include <onnx/onnx_pb.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <fstream>
#include <iterator>
#include <algorithm>

#include "weights/architecture.h"
#include "common/half.h"

namespace focustune::io {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "ONNX raw_data is little-endian; this reader copies it as is");

const char* onnx_attribute_type_name(OnnxAttribute::Type t) {
  switch (t) {
    case OnnxAttribute::Type::Float: return "FLOAT";
    case OnnxAttribute::Type::Int: return "INT";
    case OnnxAttribute::Type::String: return "STRING";
    case OnnxAttribute::Type::Tensor: return "TENSOR";
    case OnnxAttribute::Type::Floats: return "FLOATS";
    case OnnxAttribute::Type::Ints: return "INTS";
    case OnnxAttribute::Type::Strings: return "STRINGS";
    case OnnxAttribute::Type::Other: return "another type";
  }
  return "unknown";
}

// ---- node attribute access ----

const OnnxAttribute* OnnxNode::find(const std::string& attr) const {
  for (const auto& a : attributes)
    if (a.name == attr) return &a;
  return nullptr;
}

namespace {

const OnnxAttribute* typed(const OnnxNode& node, const std::string& attr, OnnxAttribute::Type want) {
  const OnnxAttribute* a = node.find(attr);
  if (a && a->type != want)
    fail(ErrorCode::Format, "node " + node.name + " (" + node.op_type + "): attribute '" + attr + "' is " +
                                onnx_attribute_type_name(a->type) + ", expected " + onnx_attribute_type_name(want));
  return a;
}

}  // namespace

int64_t OnnxNode::get_int(const std::string& attr, int64_t fallback) const {
  const OnnxAttribute* a = typed(*this, attr, OnnxAttribute::Type::Int);
  return a ? a->i : fallback;
}
float OnnxNode::get_float(const std::string& attr, float fallback) const {
  const OnnxAttribute* a = typed(*this, attr, OnnxAttribute::Type::Float);
  return a ? a->f : fallback;
}
std::string OnnxNode::get_string(const std::string& attr, const std::string& fallback) const {
  const OnnxAttribute* a = typed(*this, attr, OnnxAttribute::Type::String);
  return a ? a->s : fallback;
}
std::vector<int64_t> OnnxNode::get_ints(const std::string& attr, const std::vector<int64_t>& fallback) const {
  const OnnxAttribute* a = typed(*this, attr, OnnxAttribute::Type::Ints);
  return a ? a->ints : fallback;
}

const storage::TensorFile* OnnxModel::find_tensor(const std::string& name) const {
  for (const auto& t : initializers)
    if (t.name == name) return &t;
  auto it = constants.find(name);
  return it == constants.end() ? nullptr : &it->second;
}

// ---- protobuf -> plain structures ----

namespace {

template <typename Stored, typename Field, typename Convert>
void fill_from(storage::TensorFile& out, const onnx::TensorProto& t, const Field& field, int64_t numel, const std::string& what,
               Convert convert) {
  if (t.has_raw_data()) {
    const std::string& raw = t.raw_data();
    // Compared by division: numel * sizeof(Stored) can wrap around for an absurd shape.
    if (raw.size() % sizeof(Stored) != 0 || raw.size() / sizeof(Stored) != static_cast<size_t>(numel))
      fail(ErrorCode::Format, what + ": raw_data holds " + std::to_string(raw.size()) + " bytes, shape " +
                                  storage::shape_string(out.shape) + " needs " + std::to_string(numel) + " values of " +
                                  std::to_string(sizeof(Stored)) + " bytes");
    out.data.resize(numel);
    for (int64_t i = 0; i < numel; ++i) {
      Stored v;
      std::memcpy(&v, raw.data() + i * sizeof(Stored), sizeof(Stored));
      out.data[i] = convert(v);
    }
    return;
  }
  if (field.size() != numel)
    fail(ErrorCode::Format, what + ": holds " + std::to_string(field.size()) + " values, shape " +
                                storage::shape_string(out.shape) + " needs " + std::to_string(numel));
  out.data.resize(numel);
  for (int64_t i = 0; i < numel; ++i) out.data[i] = convert(static_cast<Stored>(field.Get(static_cast<int>(i))));
}

float bf16_to_float(uint16_t b) {
  const uint32_t x = static_cast<uint32_t>(b) << 16;
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}

storage::TensorFile convert_tensor(const onnx::TensorProto& t, const std::string& what) {
  storage::TensorFile out;
  out.name = t.name();
  out.shape.assign(t.dims().begin(), t.dims().end());
  const int64_t numel = storage::checked_numel(out.shape, what);
  if (t.data_location() == onnx::TensorProto::EXTERNAL)
    fail(ErrorCode::Format, what + ": stored as external data, which this reader does not support");
  if (t.has_segment()) fail(ErrorCode::Format, what + ": stored in segments, which this reader does not support");
  const auto as_float = [](auto v) { return static_cast<float>(v); };
  switch (t.data_type()) {
    case onnx::TensorProto::FLOAT:
      out.dtype = storage::StoredType::F32;
      fill_from<float>(out, t, t.float_data(), numel, what, as_float);
      break;
    case onnx::TensorProto::FLOAT16:
      out.dtype = storage::StoredType::F16;
      fill_from<uint16_t>(out, t, t.int32_data(), numel, what, [](uint16_t h) { return half_to_float(h); });
      break;
    case onnx::TensorProto::BFLOAT16:
      out.dtype = storage::StoredType::BF16;
      fill_from<uint16_t>(out, t, t.int32_data(), numel, what, bf16_to_float);
      break;
    case onnx::TensorProto::DOUBLE:
      out.dtype = storage::StoredType::F64;
      fill_from<double>(out, t, t.double_data(), numel, what, as_float);
      break;
    case onnx::TensorProto::INT64:
    case onnx::TensorProto::INT32: {
      const bool wide = t.data_type() == onnx::TensorProto::INT64;
      out.dtype = wide ? storage::StoredType::I64 : storage::StoredType::I32;
      // Integers are read twice (exact and as float) so shape constants keep values like INT64_MAX.
      // Nothing is reserved from the shape: fill_from checks the stored values against it first.
      const auto keep = [&out](auto v) {
        out.int_data.push_back(static_cast<int64_t>(v));
        return static_cast<float>(v);
      };
      if (wide)
        fill_from<int64_t>(out, t, t.int64_data(), numel, what, keep);
      else
        fill_from<int32_t>(out, t, t.int32_data(), numel, what, keep);
      break;
    }
    default:
      out.dtype = storage::StoredType::Other;
      break;
  }
  return out;
}

OnnxAttribute::Type attribute_type(const onnx::AttributeProto& a) {
  using T = OnnxAttribute::Type;
  switch (a.type()) {
    case onnx::AttributeProto::FLOAT: return T::Float;
    case onnx::AttributeProto::INT: return T::Int;
    case onnx::AttributeProto::STRING: return T::String;
    case onnx::AttributeProto::TENSOR: return T::Tensor;
    case onnx::AttributeProto::FLOATS: return T::Floats;
    case onnx::AttributeProto::INTS: return T::Ints;
    case onnx::AttributeProto::STRINGS: return T::Strings;
    case onnx::AttributeProto::UNDEFINED: break;
    default: return T::Other;
  }
  // Very old exporters leave the type unset; the filled field tells.
  if (a.has_f()) return T::Float;
  if (a.has_i()) return T::Int;
  if (a.has_s()) return T::String;
  if (a.has_t()) return T::Tensor;
  if (a.floats_size()) return T::Floats;
  if (a.ints_size()) return T::Ints;
  if (a.strings_size()) return T::Strings;
  return T::Other;
}

OnnxAttribute convert_attribute(const onnx::AttributeProto& a, const std::string& what) {
  OnnxAttribute out;
  out.name = a.name();
  out.type = attribute_type(a);
  out.f = a.f();
  out.i = a.i();
  out.s = a.s();
  out.floats.assign(a.floats().begin(), a.floats().end());
  out.ints.assign(a.ints().begin(), a.ints().end());
  out.strings.assign(a.strings().begin(), a.strings().end());
  if (out.type == OnnxAttribute::Type::Tensor) out.tensor = convert_tensor(a.t(), what + " attribute '" + a.name() + "'");
  return out;
}

// A Constant node's value in whichever attribute form it uses; false for forms we do not need
// (sparse tensors, strings).
bool constant_value(const OnnxNode& node, storage::TensorFile& value) {
  for (const auto& a : node.attributes) {
    if (a.name == "value" && a.type == OnnxAttribute::Type::Tensor) {
      value = a.tensor;
    } else if (a.name == "value_float") {
      value = storage::TensorFile{"", {}, {a.f}, {}, storage::StoredType::F32};
    } else if (a.name == "value_floats") {
      value = storage::TensorFile{"", {static_cast<int64_t>(a.floats.size())}, a.floats, {}, storage::StoredType::F32};
    } else if (a.name == "value_int") {
      value = storage::TensorFile{"", {}, {static_cast<float>(a.i)}, {a.i}, storage::StoredType::I64};
    } else if (a.name == "value_ints") {
      value = storage::TensorFile{"", {static_cast<int64_t>(a.ints.size())}, {a.ints.begin(), a.ints.end()}, a.ints,
                         storage::StoredType::I64};
    } else {
      continue;
    }
    return true;
  }
  return false;
}

OnnxValueInfo convert_value_info(const onnx::ValueInfoProto& v) {
  OnnxValueInfo out;
  out.name = v.name();
  if (v.type().has_tensor_type()) {
    const auto& tt = v.type().tensor_type();
    out.elem_type = tt.elem_type();
    for (const auto& d : tt.shape().dim()) out.dims.push_back(d.has_dim_value() ? d.dim_value() : -1);
  }
  return out;
}

}  // namespace

OnnxModel parse_onnx_model(const void* data, size_t size, const std::string& name) {
  if (size > static_cast<size_t>(INT_MAX))
    fail(ErrorCode::Format, name + ": " + std::to_string(size) + " bytes is more than protobuf can parse (2 GiB)");
  onnx::ModelProto proto;
  if (!proto.ParseFromArray(data, static_cast<int>(size)))
    fail(ErrorCode::Format, name + ": not a valid ONNX model (protobuf parsing failed; truncated or another format?)");
  // Protobuf accepts many byte strings (even empty ones) as a message with no fields, so check
  // that the parts every exported model has are there.
  if (proto.ir_version() <= 0 || !proto.has_graph())
    fail(ErrorCode::Format, name + ": not an ONNX model (no IR version or no graph)");

  OnnxModel m;
  m.path = name;
  m.ir_version = proto.ir_version();
  m.producer = proto.producer_name() + (proto.producer_version().empty() ? "" : " " + proto.producer_version());
  for (const auto& op : proto.opset_import())
    if (op.domain().empty() || op.domain() == "ai.onnx") m.opset = op.version();
  if (m.opset <= 0)
    fail(ErrorCode::Format, name + ": no opset for the default ONNX domain (truncated file, or not an ONNX model?)");

  const onnx::GraphProto& g = proto.graph();
  if (g.node_size() == 0) fail(ErrorCode::Format, name + ": the graph has no nodes");
  for (const auto& t : g.initializer())
    m.initializers.push_back(convert_tensor(t, name + ": initializer '" + t.name() + "'"));

  m.nodes.reserve(g.node_size());
  for (const auto& n : g.node()) {
    OnnxNode node;
    node.op_type = n.op_type();
    node.name = n.name();
    node.domain = n.domain();
    node.inputs.assign(n.input().begin(), n.input().end());
    node.outputs.assign(n.output().begin(), n.output().end());
    const std::string what = name + ": node '" + n.name() + "' (" + n.op_type() + ")";
    for (const auto& a : n.attribute()) node.attributes.push_back(convert_attribute(a, what));
    if (node.op_type == "Constant" && (node.domain.empty() || node.domain == "ai.onnx")) {
      if (node.outputs.size() != 1) fail(ErrorCode::Format, what + ": a Constant needs exactly one output");
      storage::TensorFile value;
      if (constant_value(node, value)) {
        value.name = node.outputs[0];
        m.constants[value.name] = std::move(value);
      }
    }
    m.nodes.push_back(std::move(node));
  }

  for (const auto& v : g.input()) {
    // IR < 4 lists initialisers among the inputs as well; only the others are fed by the caller.
    bool is_init = false;
    for (const auto& t : m.initializers) is_init = is_init || t.name == v.name();
    if (!is_init) m.inputs.push_back(convert_value_info(v));
  }
  for (const auto& v : g.output()) m.outputs.push_back(convert_value_info(v));
  return m;
}

OnnxModel read_onnx_model(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
  std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) fail(ErrorCode::Io, path + ": read error: " + std::strerror(errno));
  return parse_onnx_model(bytes.data(), bytes.size(), path);
}

// ---- XFeat: the expected architecture and the graph walk that checks it ----

namespace {

// A tensor on the descriptor path and what it is, for messages ("block3's output").
struct PathTensor {
  std::string name, label;
};

std::string join_ints(const std::vector<int64_t>& v, const char* sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + std::to_string(v[i]);
  return s;
}

bool all_equal(const std::vector<int64_t>& v, int64_t x) {
  for (int64_t e : v)
    if (e != x) return false;
  return true;
}

class XFeatMatcher {
 public:
  explicit XFeatMatcher(const OnnxModel& m) : m_(m) {
    for (size_t i = 0; i < m.nodes.size(); ++i)
      for (const auto& in : m.nodes[i].inputs)
        if (!in.empty()) consumers_[in].push_back(i);
  }

  weights::XFeatWeights run() {
    weights::XFeatWeights w;
    const PathTensor image = graph_input();
    const PathTensor gray = channel_mean(image);
    const PathTensor norm = instance_norm(gray, w.instance_norm_epsilon);

    const PathTensor b1 = convs("block1", norm, w);
    const PathTensor s1 = convs("skip1", avgpool4(norm), w);
    const PathTensor x2 = convs("block2", sum({b1, s1}, "block2's input"), w);
    const PathTensor x3 = convs("block3", x2, w);
    const PathTensor x4 = convs("block4", x3, w);
    const PathTensor x5 = convs("block5", x4, w);
    const PathTensor fused = sum({x3, upsample(x4), upsample(x5)}, "fusion's input");
    const PathTensor out = convs("fusion", fused, w);

    bool is_output = false;
    for (const auto& o : m_.outputs) is_output = is_output || o.name == out.name;
    if (!is_output) refuse("the descriptors (" + out.label + ", tensor '" + out.name + "') are not a graph output");
    w.descriptor_output = out.name;
    return w;
  }

 private:
  [[noreturn]] void refuse(const std::string& msg) const { fail(ErrorCode::Format, m_.path + ": " + msg); }

  static std::string node_desc(const OnnxNode& n) { return n.op_type + " " + (n.name.empty() ? "(unnamed)" : n.name); }

  std::string readers(const std::string& tensor) const {
    auto it = consumers_.find(tensor);
    if (it == consumers_.end()) return "nothing";
    std::string s;
    for (size_t i : it->second) s += (s.empty() ? "" : ", ") + node_desc(m_.nodes[i]);
    return s;
  }

  // The one node of type `op` that reads `t` as its first input; off-path readers of other
  // types (the heads) are ignored.
  const OnnxNode& reader(const PathTensor& t, const std::string& op, const std::string& what) const {
    const OnnxNode* found = nullptr;
    auto it = consumers_.find(t.name);
    if (it != consumers_.end()) {
      for (size_t i : it->second) {
        const OnnxNode& n = m_.nodes[i];
        if (n.op_type != op || n.inputs.empty() || n.inputs[0] != t.name) continue;
        if (found) refuse(what + ": expected one " + op + " reading " + t.label + ", found several (" + readers(t.name) + ")");
        found = &n;
      }
    }
    if (!found) refuse(what + ": expected a " + op + " reading " + t.label + ", found it read by " + readers(t.name));
    return *found;
  }

  const storage::TensorFile& tensor_input(const OnnxNode& n, size_t i, const std::string& what) const {
    const storage::TensorFile* t = i < n.inputs.size() && !n.inputs[i].empty() ? m_.find_tensor(n.inputs[i]) : nullptr;
    if (!t) refuse(what + " (node " + n.name + "): input " + std::to_string(i) + " is not a constant tensor");
    if (t->dtype == storage::StoredType::Other)
      refuse(what + " (node " + n.name + "): tensor '" + t->name + "' has an unsupported element type");
    return *t;
  }

  PathTensor graph_input() const {
    if (m_.inputs.size() != 1) refuse("expected one graph input (the RGB image), found " + std::to_string(m_.inputs.size()));
    const OnnxValueInfo& in = m_.inputs[0];
    if (in.dims.size() != 4 || (in.dims[1] != 3 && in.dims[1] != -1) || in.elem_type != onnx::TensorProto::FLOAT)
      refuse("graph input '" + in.name + "': expected a float32 N x 3 x H x W image, found " +
             std::to_string(in.dims.size()) + "-D [" + join_ints(in.dims, ", ") + "] of element type " +
             std::to_string(in.elem_type));
    return {in.name, "the input image"};
  }

  PathTensor channel_mean(const PathTensor& image) const {
    const std::string what = "grayscale conversion";
    const OnnxNode& n = reader(image, "ReduceMean", what);
    std::vector<int64_t> axes = n.get_ints("axes", {});
    if (!n.find("axes") && n.inputs.size() > 1) axes = tensor_input(n, 1, what).int_data;  // opset 18 form
    if (axes.size() != 1 || (axes[0] != 1 && axes[0] != -3) || n.get_int("keepdims", 1) != 1)
      refuse(what + " (node " + n.name + "): expected a mean over axis 1 keeping dims, found axes [" +
             join_ints(axes, ", ") + "] keepdims " + std::to_string(n.get_int("keepdims", 1)));
    return {n.outputs.at(0), "the grayscale image"};
  }

  PathTensor instance_norm(const PathTensor& gray, float& epsilon) const {
    const std::string what = "instance normalisation";
    const OnnxNode& n = reader(gray, "InstanceNormalization", what);
    const storage::TensorFile& scale = tensor_input(n, 1, what);
    const storage::TensorFile& bias = tensor_input(n, 2, what);
    if (scale.data != std::vector<float>{1.0f} || bias.data != std::vector<float>{0.0f})
      refuse(what + " (node " + n.name + "): expected no affine part (one channel, scale 1, bias 0), found scale " +
             scale.shape_str() + " bias " + bias.shape_str() +
             (scale.data.size() == 1 && bias.data.size() == 1
                  ? " = " + std::to_string(scale.data[0]) + ", " + std::to_string(bias.data[0])
                  : std::string()));
    epsilon = n.get_float("epsilon", 1e-5f);
    if (!(epsilon > 0.0f)) refuse(what + " (node " + n.name + "): epsilon must be positive");
    return {n.outputs.at(0), "the normalised image"};
  }

  // skip1's pooling; PyTorch's exporter puts a Pad of zeros in front of it.
  PathTensor avgpool4(const PathTensor& norm) const {
    const std::string what = "skip1 pooling";
    PathTensor src = norm;
    if (has_reader(norm, "Pad")) {
      const OnnxNode& pad = reader(norm, "Pad", what);
      std::vector<int64_t> pads = pad.get_ints("pads", {});
      if (!pad.find("pads")) pads = tensor_input(pad, 1, what).int_data;
      if (pad.get_string("mode", "constant") != "constant" || pads.empty() || !all_equal(pads, 0))
        refuse(what + " (node " + pad.name + "): expected a Pad of zero width, found mode " +
               pad.get_string("mode", "constant") + " pads [" + join_ints(pads, ", ") + "]");
      src = {pad.outputs.at(0), "the normalised image (zero padding)"};
    }
    const OnnxNode& n = reader(src, "AveragePool", what);
    const auto kernel = n.get_ints("kernel_shape", {});
    const auto strides = n.get_ints("strides", {1, 1});
    const auto pads = n.get_ints("pads", {0, 0, 0, 0});
    const bool ok = kernel == std::vector<int64_t>{4, 4} && strides == std::vector<int64_t>{4, 4} && all_equal(pads, 0) &&
                    n.get_int("ceil_mode", 0) == 0 && n.get_string("auto_pad", "NOTSET") == "NOTSET" &&
                    all_equal(n.get_ints("dilations", {}), 1);
    if (!ok)
      refuse(what + " (node " + n.name + "): expected average pool 4x4 stride 4 pad 0, found kernel [" +
             join_ints(kernel, "x") + "] stride [" + join_ints(strides, ", ") + "] pads [" + join_ints(pads, ", ") +
             "] ceil_mode " + std::to_string(n.get_int("ceil_mode", 0)));
    return {n.outputs.at(0), "the pooled image"};
  }

  bool has_reader(const PathTensor& t, const std::string& op) const {
    auto it = consumers_.find(t.name);
    if (it == consumers_.end()) return false;
    for (size_t i : it->second)
      if (m_.nodes[i].op_type == op) return true;
    return false;
  }

  PathTensor upsample(const PathTensor& x) const {
    const std::string what = "fusion upsampling of " + x.label;
    if (m_.opset < 11) refuse(what + ": opset " + std::to_string(m_.opset) + " Resize has no half-pixel mode");
    const OnnxNode& n = reader(x, "Resize", what);
    const std::string mode = n.get_string("mode", "nearest");
    const std::string coords = n.get_string("coordinate_transformation_mode", "half_pixel");
    // The target size is a shape computation fixed at export time (1/8 of 640); the engine
    // resizes to x3's size, which is what that computation means.
    if (mode != "linear" || (coords != "half_pixel" && coords != "pytorch_half_pixel") || n.get_int("antialias", 0) != 0)
      refuse(what + " (node " + n.name + "): expected bilinear resize with align_corners = false (mode linear, "
             "half_pixel coordinates), found mode " + mode + ", coordinates " + coords);
    return {n.outputs.at(0), "upsampled " + x.label};
  }

  // The tensor that adds up all `terms`, in whatever order the graph associates them.
  PathTensor sum(std::vector<PathTensor> terms, const std::string& what) const {
    while (terms.size() > 1) {
      bool merged = false;
      for (size_t a = 0; a < terms.size() && !merged; ++a) {
        auto it = consumers_.find(terms[a].name);
        if (it == consumers_.end()) continue;
        for (size_t ni : it->second) {
          const OnnxNode& n = m_.nodes[ni];
          if (n.op_type != "Add" || n.inputs.size() != 2) continue;
          const std::string& other = n.inputs[0] == terms[a].name ? n.inputs[1] : n.inputs[0];
          for (size_t b = 0; b < terms.size(); ++b) {
            if (b == a || terms[b].name != other) continue;
            PathTensor s{n.outputs.at(0), terms[a].label + " + " + terms[b].label};
            terms.erase(terms.begin() + static_cast<std::ptrdiff_t>(std::max(a, b)));
            terms.erase(terms.begin() + static_cast<std::ptrdiff_t>(std::min(a, b)));
            terms.push_back(s);
            merged = true;
            break;
          }
          if (merged) break;
        }
      }
      if (!merged) {
        std::string list;
        for (const auto& t : terms) list += (list.empty() ? "" : "; ") + t.label + " (read by " + readers(t.name) + ")";
        refuse(what + ": expected Add nodes summing " + list + ", but no Add adds two of them");
      }
    }
    return terms[0];
  }

  static std::string conv_text(int64_t in, int64_t out, int64_t kh, int64_t kw, const std::vector<int64_t>& strides,
                               const std::vector<int64_t>& pads) {
    std::string s = "conv " + std::to_string(in) + "->" + std::to_string(out) + " " + std::to_string(kh) + "x" +
                    std::to_string(kw) + " stride ";
    s += all_equal(strides, strides.empty() ? 0 : strides[0]) && !strides.empty() ? std::to_string(strides[0])
                                                                                   : "[" + join_ints(strides, ", ") + "]";
    s += " pad ";
    s += all_equal(pads, pads.empty() ? 0 : pads[0]) && !pads.empty() ? std::to_string(pads[0])
                                                                       : "[" + join_ints(pads, ", ") + "]";
    return s;
  }

  weights::ConvLayer conv(const weights::LayerSpec& spec, PathTensor& x) const {
    const std::string what = std::string("layer ") + spec.name;
    const OnnxNode& n = reader(x, "Conv", what);
    const std::string at = what + " (node " + n.name + ")";
    const storage::TensorFile& weight = tensor_input(n, 1, what);
    if (weight.shape.size() != 4) refuse(at + ": expected a 4-D weight, found " + weight.shape_str());
    const int64_t group = n.get_int("group", 1);
    const auto kernel = n.get_ints("kernel_shape", {weight.shape[2], weight.shape[3]});
    const auto strides = n.get_ints("strides", {1, 1});
    const auto pads = n.get_ints("pads", {0, 0, 0, 0});
    const auto dilations = n.get_ints("dilations", {1, 1});
    const std::string auto_pad = n.get_string("auto_pad", "NOTSET");

    const int k = spec.kernel, pad = spec.kernel / 2;
    const std::string expected =
        conv_text(spec.in_channels, spec.out_channels, k, k, {spec.stride, spec.stride}, {pad, pad, pad, pad});
    std::string found = conv_text(weight.shape[1] * group, weight.shape[0], weight.shape[2], weight.shape[3], strides, pads);
    if (group != 1) found += " group " + std::to_string(group);
    if (!all_equal(dilations, 1)) found += " dilation [" + join_ints(dilations, ", ") + "]";
    if (auto_pad != "NOTSET") found += " auto_pad " + auto_pad;
    if (kernel != std::vector<int64_t>{weight.shape[2], weight.shape[3]})
      found += " (kernel_shape [" + join_ints(kernel, ", ") + "] disagrees with the weight " + weight.shape_str() + ")";
    if (found != expected) refuse(at + ": expected " + expected + ", found " + found);

    if (n.inputs.size() < 3 || n.inputs[2].empty()) refuse(at + ": expected a bias, found none");
    const storage::TensorFile& bias = tensor_input(n, 2, what);
    if (bias.shape != std::vector<int64_t>{spec.out_channels})
      refuse(at + ": expected a bias of shape [" + std::to_string(spec.out_channels) + "], found " + bias.shape_str());
    if (storage::is_integer_type(weight.dtype) || storage::is_integer_type(bias.dtype))
      refuse(at + ": expected floating-point weights, found " + storage::stored_type_name(weight.dtype));

    std::string out = n.outputs.at(0);
    if (spec.relu) {
      auto it = consumers_.find(out);
      const bool one_relu = it != consumers_.end() && it->second.size() == 1 && m_.nodes[it->second[0]].op_type == "Relu";
      if (!one_relu) refuse(at + ": expected a ReLU after the conv (and nothing else reading it), found its output read by " + readers(out));
      out = m_.nodes[it->second[0]].outputs.at(0);
    } else if (has_reader({out, ""}, "Relu")) {
      refuse(at + ": expected no ReLU after the conv, found its output read by " + readers(out));
    }
    x = {out, std::string(spec.name) + "'s output"};
    return weights::ConvLayer{spec.name, weight, bias, spec.stride, pad, spec.relu};
  }

  // All table rows of `block` ("block3" matches block3.0, block3.1, ...; "skip1" matches itself),
  // chained from `x`; returns the block's output.
  PathTensor convs(const std::string& block, PathTensor x, weights::XFeatWeights& w) const {
    bool any = false;
    for (const auto& spec : weights::xfeat_layer_specs()) {
      const std::string name = spec.name;
      if (name != block && name.rfind(block + ".", 0) != 0) continue;
      w.layers.push_back(conv(spec, x));
      any = true;
    }
    if (!any) fail(ErrorCode::Internal, "XFeat table has no block " + block);
    x.label = block + "'s output";
    return x;
  }

  const OnnxModel& m_;
  std::map<std::string, std::vector<size_t>> consumers_;
};

}  // namespace

weights::XFeatWeights extract_xfeat_weights(const OnnxModel& model) {
  try {
    return XFeatMatcher(model).run();
  } catch (const Error& e) {
    // Attribute accessors do not know the file; everything else already names it.
    const std::string msg = e.what();
    if (msg.rfind(model.path + ": ", 0) == 0) throw;
    fail(e.code(), model.path + ": " + msg);
  }
}

}  // namespace focustune::io
