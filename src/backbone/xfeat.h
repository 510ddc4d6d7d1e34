#pragma once
#include <memory>

#include "backbone/backbone.h"
#include "io/onnx_model.h"

namespace focustune::backbone {

// XFeat's descriptor path (Potje et al., CVPR 2024) from its ONNX weights.
std::unique_ptr<Backbone> create_xfeat(gpu::Context& ctx, const io::XFeatWeights& weights, nn::DType activations);

}  // namespace focustune::backbone
