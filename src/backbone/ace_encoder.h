#pragma once
// ACE's scene-agnostic encoder (Brachmann et al., CVPR 2023): 512-d features at 1/8 resolution
// (io/backbone_weights_file.h reads ace_encoder_pretrained.pt). docs/backbones.md has the layers.
#include <memory>
#include <vector>

#include "backbone/backbone.h"
#include "weights/conv_weights.h"

namespace focustune::backbone {

// `layers` in ace_encoder_layer_specs() order (backbone/architecture.h).
std::unique_ptr<Backbone> create_ace_encoder(gpu::Context& ctx, const std::vector<weights::ConvLayer>& layers,
                                             nn::DType activations);

}  // namespace focustune::backbone
