#include "io/backbone_weights_file.h"

#include "weights/architecture.h"
#include "common/error.h"
#include "common/word_list.h"
#include "io/onnx_model.h"
#include "io/torch_state_dict.h"

namespace focustune::io {

std::shared_ptr<const weights::BackboneWeights> load_backbone_weights(const std::string& name, const std::string& path) {
  if (path.empty()) fail(ErrorCode::InvalidArgument, "backbone '" + name + "': no weights file given");
  if (weights::is_xfeat(name)) return std::make_shared<weights::XFeatWeights>(load_xfeat_onnx(path));
  if (name == "ace") {
    auto w = std::make_shared<weights::BackboneWeights>();
    w->layers = load_ace_encoder_weights(path);
    return w;
  }
  fail(ErrorCode::InvalidArgument, "unknown backbone '" + name + "' (expected " + or_list(weights::backbone_names()) + ")");
}

std::vector<weights::ConvLayer> load_ace_encoder_weights(const std::string& path) {
  const StateDict dict = read_torch_state_dict(path);
  std::vector<ExpectedTensor> expected;
  for (const weights::LayerSpec& l : weights::ace_encoder_layer_specs()) {
    expected.push_back({std::string(l.name) + ".weight", {l.out_channels, l.in_channels, l.kernel, l.kernel}});
    expected.push_back({std::string(l.name) + ".bias", {l.out_channels}});
  }
  require_state_dict(dict, expected, "an ACE encoder state_dict");
  std::vector<weights::ConvLayer> layers;
  for (const weights::LayerSpec& l : weights::ace_encoder_layer_specs()) {
    weights::ConvLayer c;
    c.name = l.name;
    c.weight = dict.at(c.name + ".weight");
    c.bias = dict.at(c.name + ".bias");
    c.stride = l.stride;
    c.pad = l.kernel / 2;
    c.relu = l.relu;
    layers.push_back(std::move(c));
  }
  return layers;
}

}  // namespace focustune::io
