#pragma once
// Plain C++ forward passes of both backbones, composed from the cpu_reference kernels: the independent
// reference the GPU backbones are tested against.
#include <cstdint>
#include <vector>

#include "io/onnx_model.h"

namespace focustune::test {

// gray: h x w, already normalised as the backbone expects. Returns C x ceil(h/8) x ceil(w/8).
// multiscale: the 1/8, 1/16 and 1/32 maps at 1/8 concatenated (192 channels) instead of fused.
std::vector<float> reference_xfeat(const weights::XFeatWeights& w, const std::vector<float>& gray, uint32_t h, uint32_t wd,
                                   bool multiscale = false);
std::vector<float> reference_ace_encoder(const std::vector<weights::ConvLayer>& layers, const std::vector<float>& gray,
                                         uint32_t h, uint32_t w);

// Random weights of the given architecture, scaled (He initialisation) so activations stay O(1).
weights::XFeatWeights random_xfeat_weights(uint32_t seed);
std::vector<weights::ConvLayer> random_ace_encoder_weights(uint32_t seed);

}  // namespace focustune::test
