#pragma once
// A backbone's weights as plain data: what its ONNX or .pt file gives (io/backbone_weights_file.h)
// and what a map embeds (map/embedded_backbone.h), so that the backbone
// is built the same way from either.
#include <cstdint>
#include <string>
#include <vector>

#include "storage/tensor_file.h"

namespace focustune::weights {

struct ConvLayer {
  std::string name;
  storage::TensorFile weight;  // [out, in, kernel, kernel]
  storage::TensorFile bias;    // [out]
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

// XFeat's weights (docs/backbones.md#xfeat): `layers` in weights::xfeat_layer_specs() order, with
// the descriptor path computed as
//   g = mean over RGB; n = InstanceNorm(g, epsilon), no affine
//   x1 = block1(n) + skip1(avgpool4x4(n)); x2 = block2(x1)
//   x3 = block3(x2); x4 = block4(x3); x5 = block5(x4)
//   out = fusion(x3 + up(x4) + up(x5)), up = bilinear, align_corners = false, to x3's size
struct XFeatWeights : BackboneWeights {
  std::string descriptor_output;  // the ONNX graph output the fusion block writes ("" from a map)

  const ConvLayer& layer(const std::string& name) const;  // Error(InvalidArgument) if unknown
  int64_t parameter_count() const;
};

}  // namespace focustune::weights
