#pragma once
// ACE's scene-agnostic encoder (Brachmann et al., CVPR 2023): 512-d features at 1/8 resolution
// from a PyTorch state_dict (ace_encoder_pretrained.pt). docs/backbones.md has the layers.
#include <memory>
#include <vector>

#include "backbone/backbone.h"
#include "io/conv_weights.h"

namespace focustune::backbone {

struct AceLayerSpec {
  const char* name;  // state_dict prefix: "<name>.weight", "<name>.bias"
  int in_channels, out_channels, kernel, stride;
  bool relu;
};
const std::vector<AceLayerSpec>& ace_encoder_layer_specs();

// The layers in ace_encoder_layer_specs() order from a state_dict file; Error(Format) naming the
// missing, extra or mis-shaped tensors.
std::vector<io::ConvLayer> load_ace_encoder_weights(const std::string& path);

std::unique_ptr<Backbone> create_ace_encoder(gpu::Context& ctx, const std::vector<io::ConvLayer>& layers,
                                             nn::DType activations);

}  // namespace focustune::backbone
