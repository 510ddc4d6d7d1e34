#include "backbone/ace_encoder.h"
#include "backbone/backbone.h"
#include "backbone/xfeat.h"
#include "common/error.h"
#include "common/word_list.h"

namespace focustune::backbone {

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

std::unique_ptr<Backbone> create_backbone(gpu::Context& ctx, const BackboneOptions& o) {
  if (o.weights.empty()) fail(ErrorCode::InvalidArgument, "backbone '" + o.name + "': no weights file given");
  const nn::DType activations = nn::storage_type(o.precision, ctx);
  if (is_xfeat(o.name))
    return create_xfeat(ctx, io::load_xfeat_onnx(o.weights), activations, o.name == "xfeat-multiscale");
  if (o.name == "ace") return create_ace_encoder(ctx, load_ace_encoder_weights(o.weights), activations);
  fail(ErrorCode::InvalidArgument, "unknown backbone '" + o.name + "' (expected " + or_list(backbone_names()) + ")");
}

}  // namespace focustune::backbone
