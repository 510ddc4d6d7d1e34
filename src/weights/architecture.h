#pragma once
// The backbones by name and the architectures they are built for, as tables (docs/backbones.md),
// so that weights
// from any source (XFeat's ONNX file, ACE's .pt, a map's embedded copy) are checked against the
// same rows before they reach the GPU.
#include <string>
#include <vector>

#include "weights/conv_weights.h"

namespace focustune::weights {

// Every backbone name: "xfeat", "xfeat-multiscale" (XFeat's weights), "ace" (ACE's encoder).
const std::vector<std::string>& backbone_names();
// True for the backbones built from XFeat's weights.
bool is_xfeat(const std::string& name);

// One convolution of an architecture (pad = kernel / 2 throughout).
struct LayerSpec {
  const char* name;  // XFeat: its module names, block_fusion shortened to fusion; ACE: the state_dict prefix
  int in_channels, out_channels, kernel, stride;
  bool relu;  // a ReLU follows the convolution
};

// block1.0-3, skip1, block2.0-1, block3.0-2, block4.0-2, block5.0-3, fusion.0-2, in that order.
const std::vector<LayerSpec>& xfeat_layer_specs();
// conv1-4, res1_conv1-3, res2_conv1-3, res2_skip.
const std::vector<LayerSpec>& ace_encoder_layer_specs();
// The table of a backbone name ("xfeat", "xfeat-multiscale", "ace"); Error(InvalidArgument) otherwise.
const std::vector<LayerSpec>& layer_specs(const std::string& backbone_name);

// "conv 24->64 3x3 stride 2 + relu"
std::string describe_layer(int in_channels, int out_channels, int kernel, int stride, bool relu);

// Error(Format) "<origin>: layer 3 should be block1.3, conv 8->24 3x3 stride 2 + relu; found ..."
// unless `weights` hold exactly the named backbone's layers in order.
void check_architecture(const std::string& backbone_name, const BackboneWeights& weights,
                        const std::string& origin);

}  // namespace focustune::weights
