#include "map/embedded_backbone.h"

#include <cmath>
#include <cstring>

#include "common/error.h"
#include "common/half.h"
#include "common/word_list.h"

namespace focustune::map {

namespace {

// Far above any backbone we run (XFeat's widest layer is 128 channels, ACE's 512), far below
// what would let a damaged header ask for more than the section holds before the check.
constexpr uint32_t kMaxChannels = 1u << 16, kMaxKernel = 64, kMaxLayers = 4096;

void put_values(storage::ByteWriter& w, const storage::TensorFile& t, bool fp16, const std::string& what) {
  for (float x : t.data) {
    if (!std::isfinite(x)) fail(ErrorCode::InvalidArgument, "map: embedded backbone " + what + " holds a non-finite value");
    if (fp16) {
      const uint16_t h = float_to_half(x);
      w.raw(&h, 2);
    } else {
      w.raw(&x, 4);
    }
  }
}

storage::TensorFile get_values(ByteReader& r, std::vector<int64_t> shape, bool fp16, const std::string& name) {
  storage::TensorFile t;
  t.name = name;
  t.shape = std::move(shape);
  t.dtype = fp16 ? storage::StoredType::F16 : storage::StoredType::F32;
  const size_t n = size_t(t.numel()), bytes = fp16 ? 2 : 4;
  const char* p = r.take(n * bytes, ("the values of " + name).c_str());
  t.data.resize(n);
  for (size_t i = 0; i < n; ++i) {
    if (fp16) {
      uint16_t h;
      std::memcpy(&h, p + 2 * i, 2);
      t.data[i] = half_to_float(h);
    } else {
      std::memcpy(&t.data[i], p + 4 * i, 4);
    }
    if (!std::isfinite(t.data[i])) r.bad(name + " holds a non-finite value");
  }
  return t;
}

}  // namespace

const std::vector<std::pair<std::string, BackboneEmbedding>>& backbone_embedding_words() {
  static const std::vector<std::pair<std::string, BackboneEmbedding>> words = {{"auto", BackboneEmbedding::Auto},
                                                                              {"fp16", BackboneEmbedding::Fp16},
                                                                              {"fp32", BackboneEmbedding::Fp32},
                                                                              {"off", BackboneEmbedding::Off}};
  return words;
}

const char* backbone_embedding_help() {
  static const std::string help = [] {
    std::vector<std::string> words;
    for (const auto& [w, e] : backbone_embedding_words()) words.push_back(w);
    return "Store the backbone's weights in the map, so it is the one file to ship: " + or_list(words) +
           " (auto: fp16 when the features were stored in fp16, else fp32; off: the map needs the weights file)";
  }();
  return help.c_str();
}

std::string encode_backbone_section(const EmbeddedBackbone& b) {
  if (!b.weights || b.weights->layers.empty()) fail(ErrorCode::InvalidArgument, "map: no backbone weights to embed");
  storage::ByteWriter w;
  w.u32(b.fp16 ? 1 : 0);
  w.f64(b.weights->instance_norm_epsilon);
  w.u32(uint32_t(b.weights->layers.size()));
  for (const weights::ConvLayer& l : b.weights->layers) {
    const std::vector<int64_t>& s = l.weight.shape;
    if (s.size() != 4 || l.bias.shape != std::vector<int64_t>{s[0]} || l.weight.data.size() != size_t(l.weight.numel()) ||
        l.bias.data.size() != size_t(s[0]))
      fail(ErrorCode::InvalidArgument, "map: embedded backbone layer " + l.name + " is not a 4-D kernel with a bias");
    w.str(l.name);
    w.u32(uint32_t(l.stride));
    w.u32(uint32_t(l.pad));
    w.u32(l.relu ? 1 : 0);
    for (int64_t d : s) w.u32(uint32_t(d));
    put_values(w, l.weight, b.fp16, "layer " + l.name);
    put_values(w, l.bias, b.fp16, "layer " + l.name);
  }
  return std::move(w.bytes());
}

EmbeddedBackbone decode_backbone_section(ByteReader& r) {
  EmbeddedBackbone b;
  const uint32_t storage = r.u32();
  if (storage > 1) r.bad("unknown storage " + std::to_string(storage) + " of the embedded backbone");
  b.fp16 = storage == 1;
  auto w = std::make_shared<weights::BackboneWeights>();
  const double eps = r.f64();
  if (!(eps > 0 && eps < 1)) r.bad("implausible instance-norm epsilon of the embedded backbone");
  w->instance_norm_epsilon = float(eps);
  const uint32_t n = r.u32();
  if (n == 0 || n > kMaxLayers) r.bad("implausible layer count " + std::to_string(n) + " of the embedded backbone");
  for (uint32_t i = 0; i < n; ++i) {
    weights::ConvLayer l;
    l.name = r.str();
    l.stride = int(r.u32());
    l.pad = int(r.u32());
    l.relu = r.u32() != 0;
    std::vector<int64_t> shape(4);
    for (int64_t& d : shape) d = r.u32();
    if (shape[0] == 0 || shape[1] == 0 || shape[0] > kMaxChannels || shape[1] > kMaxChannels || shape[2] == 0 ||
        shape[3] == 0 || shape[2] > kMaxKernel || shape[3] > kMaxKernel || l.stride < 1 || l.stride > int(kMaxKernel) ||
        l.pad < 0 || l.pad > int(kMaxKernel))
      r.bad("implausible shape of embedded backbone layer " + l.name);
    l.weight = get_values(r, shape, b.fp16, l.name + ".weight");
    l.bias = get_values(r, {shape[0]}, b.fp16, l.name + ".bias");
    w->layers.push_back(std::move(l));
  }
  if (!r.done()) r.bad("trailing bytes in the embedded backbone section");
  b.weights = std::move(w);
  return b;
}

}  // namespace focustune::map
