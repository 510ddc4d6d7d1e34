#include <memory>

#include "backbone/ace_encoder.h"
#include "backbone/backbone.h"
#include "backbone/conv_stack.h"
#include "backbone/xfeat.h"
#include "common/error.h"
#include "common/word_list.h"
#include "io/onnx_model.h"

namespace focustune::backbone {

namespace {

// One layer of an architecture, whichever table it comes from.
struct ExpectedLayer {
  const char* name;
  int in_channels, out_channels, kernel, stride;
  bool relu;
};

std::vector<ExpectedLayer> expected_layers(const std::string& name) {
  std::vector<ExpectedLayer> out;
  if (is_xfeat(name))
    for (const io::XFeatLayerSpec& l : io::xfeat_layer_specs())
      out.push_back({l.name, l.in_channels, l.out_channels, l.kernel, l.stride, l.relu});
  else
    for (const AceLayerSpec& l : ace_encoder_layer_specs())
      out.push_back({l.name, l.in_channels, l.out_channels, l.kernel, l.stride, l.relu});
  return out;
}

std::string describe(int in, int out, int kernel, int stride, bool relu) {
  return "conv " + std::to_string(in) + "->" + std::to_string(out) + " " + std::to_string(kernel) + "x" +
         std::to_string(kernel) + " stride " + std::to_string(stride) + (relu ? " + relu" : "");
}

// Weights that did not come through a file reader's own checks (a map's embedded copy) must still
// be exactly the architecture before they reach the GPU.
void check_architecture(const std::string& name, const io::BackboneWeights& w, const std::string& origin) {
  const std::vector<ExpectedLayer> expected = expected_layers(name);
  if (w.layers.size() != expected.size())
    fail(ErrorCode::Format, origin + ": " + std::to_string(w.layers.size()) + " layers, the " + name + " backbone has " +
                                std::to_string(expected.size()));
  for (size_t i = 0; i < expected.size(); ++i) {
    const ExpectedLayer& e = expected[i];
    const io::ConvLayer& l = w.layers[i];
    const std::vector<int64_t> shape = {e.out_channels, e.in_channels, e.kernel, e.kernel};
    if (l.name != e.name || l.weight.shape != shape || l.bias.shape != std::vector<int64_t>{e.out_channels} ||
        l.stride != e.stride || l.pad != e.kernel / 2 || l.relu != e.relu)
      fail(ErrorCode::Format, origin + ": layer " + std::to_string(i) + " should be " + e.name + ", " +
                                  describe(e.in_channels, e.out_channels, e.kernel, e.stride, e.relu) + "; found " +
                                  l.name + ", weight " + l.weight.shape_str() + " stride " + std::to_string(l.stride) +
                                  (l.relu ? " + relu" : ""));
  }
}

}  // namespace

const std::vector<std::string>& backbone_names() {
  static const std::vector<std::string> names = {"xfeat", "xfeat-multiscale", "ace"};
  return names;
}

bool is_xfeat(const std::string& name) { return name == "xfeat" || name == "xfeat-multiscale"; }

std::string shared_weights_file(const std::string& name) { return is_xfeat(name) ? "weights/xfeat/xfeat.onnx" : ""; }

const std::string& weights_help() {
  static const std::string help = "Backbone weights (xfeat: <shared>/" + shared_weights_file("xfeat") +
                                  " unless given; ace: ACE's ace_encoder_pretrained.pt, required)";
  return help;
}

uint64_t weights_hash(const io::BackboneWeights& w) { return layers_hash(w.layers); }

std::shared_ptr<const io::BackboneWeights> load_backbone_weights(const BackboneOptions& o) {
  if (o.weights.empty()) fail(ErrorCode::InvalidArgument, "backbone '" + o.name + "': no weights file given");
  if (is_xfeat(o.name)) return std::make_shared<io::XFeatWeights>(io::load_xfeat_onnx(o.weights));
  if (o.name == "ace") {
    auto w = std::make_shared<io::BackboneWeights>();
    w->layers = load_ace_encoder_weights(o.weights);
    return w;
  }
  fail(ErrorCode::InvalidArgument, "unknown backbone '" + o.name + "' (expected " + or_list(backbone_names()) + ")");
}

std::unique_ptr<Backbone> create_backbone(gpu::Context& ctx, const BackboneOptions& o) {
  if (!is_xfeat(o.name) && o.name != "ace")
    fail(ErrorCode::InvalidArgument, "unknown backbone '" + o.name + "' (expected " + or_list(backbone_names()) + ")");
  std::shared_ptr<const io::BackboneWeights> w = o.in_memory;
  if (w)
    check_architecture(o.name, *w, o.weights);
  else
    w = load_backbone_weights(o);
  const nn::DType activations = nn::storage_type(o.precision, ctx);
  if (is_xfeat(o.name)) return create_xfeat(ctx, *w, activations, o.name == "xfeat-multiscale");
  return create_ace_encoder(ctx, w->layers, activations);
}

}  // namespace focustune::backbone
