#include <memory>

#include "backbone/ace_encoder.h"
#include "backbone/backbone.h"
#include "backbone/conv_stack.h"
#include "backbone/xfeat.h"
#include "common/error.h"
#include "common/word_list.h"
#include "weights/architecture.h"

namespace focustune::backbone {

std::string shared_weights_file(const std::string& name) { return weights::is_xfeat(name) ? "weights/xfeat/xfeat.onnx" : ""; }

const std::string& weights_help() {
  static const std::string help = "Backbone weights (xfeat: <shared>/" + shared_weights_file("xfeat") +
                                  " unless given; ace: ACE's ace_encoder_pretrained.pt, required)";
  return help;
}

uint64_t weights_hash(const weights::BackboneWeights& w) { return layers_hash(w.layers); }

namespace {

void refuse_without_tail(const std::string& name) {
  if (name != "xfeat")
    fail(ErrorCode::Unsupported, "backbone '" + name + "' has no tail to tune (only xfeat: its fusion.1 and fusion.2)");
}

}  // namespace

std::unique_ptr<Backbone> create_backbone(gpu::Context& ctx, const BackboneOptions& o) {
  if (!weights::is_xfeat(o.name) && o.name != "ace")
    fail(ErrorCode::InvalidArgument, "unknown backbone '" + o.name + "' (expected " + or_list(weights::backbone_names()) + ")");
  const std::shared_ptr<const weights::BackboneWeights>& w = o.in_memory;
  if (!w)
    fail(ErrorCode::InvalidArgument, "backbone '" + o.name + "': no weights in memory (" +
                                         (o.weights.empty() ? std::string("none named") : o.weights + " not read") + ")");
  weights::check_architecture(o.name, *w, o.weights);
  const nn::DType activations = nn::storage_type(o.precision, ctx);
  if (o.output == BackboneOutput::TailPatches) {
    refuse_without_tail(o.name);
    return create_xfeat(ctx, *w, activations, false, BackboneOutput::TailPatches);
  }
  if (weights::is_xfeat(o.name)) return create_xfeat(ctx, *w, activations, o.name == "xfeat-multiscale");
  return create_ace_encoder(ctx, w->layers, activations);
}

TailWeights tail_weights(const std::string& name, const weights::BackboneWeights& w) {
  refuse_without_tail(name);
  const weights::ConvLayer* first = nullptr;
  const weights::ConvLayer* second = nullptr;
  for (const weights::ConvLayer& l : w.layers) {
    if (l.name == "fusion.1") first = &l;
    if (l.name == "fusion.2") second = &l;
  }
  if (!first || !second) fail(ErrorCode::InvalidArgument, "xfeat: the weights lack fusion.1 or fusion.2");
  TailWeights t;
  t.channels = uint32_t(first->out_channels());
  t.inputs = uint32_t(first->in_channels() * first->kernel() * first->kernel());
  t.first = first->weight.data;
  t.first_bias = first->bias.data;
  t.second = second->weight.data;
  t.second_bias = second->bias.data;
  return t;
}

}  // namespace focustune::backbone
