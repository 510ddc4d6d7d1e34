#pragma once
// A backbone's weights as plain data: what its ONNX or .pt file gives (io/onnx_model.h,
// backbone/ace_encoder.h) and what a map embeds (map/embedded_backbone.h), so that the backbone
// is built the same way from either.
#include <cstdint>
#include <string>
#include <vector>

#include "io/tensor_file.h"

namespace focustune::io {

struct ConvLayer {
  std::string name;
  TensorFile weight;  // [out, in, kernel, kernel]
  TensorFile bias;    // [out]
  int stride = 1, pad = 0;
  bool relu = false;

  int64_t out_channels() const { return weight.shape[0]; }
  int64_t in_channels() const { return weight.shape[1]; }
  int64_t kernel() const { return weight.shape[2]; }
};

struct BackboneWeights {
  std::vector<ConvLayer> layers;        // in the backbone's own order
  float instance_norm_epsilon = 1e-5f;  // XFeat's input standardisation; ACE's encoder has none
};

}  // namespace focustune::io
