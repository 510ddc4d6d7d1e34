#pragma once
// The backbones' weights files: XFeat's ONNX model and ACE's encoder state_dict (.pt), read and
// checked against weights/architecture.h. The runtime never reads them: it builds backbones from
// weights in memory (a map's embedded copy, or what these return).
#include <memory>
#include <string>
#include <vector>

#include "weights/conv_weights.h"

namespace focustune::io {

// Reads `path` as the named backbone's file (weights/architecture.h names them): Error(Io/Format)
// naming the file and what differs from the architecture; Error(InvalidArgument) for no file or
// an unknown backbone.
std::shared_ptr<const weights::BackboneWeights> load_backbone_weights(const std::string& backbone_name,
                                                                      const std::string& path);

// The layers in ace_encoder_layer_specs() order from a state_dict file; Error(Format) naming the
// missing, extra or mis-shaped tensors.
std::vector<weights::ConvLayer> load_ace_encoder_weights(const std::string& path);

}  // namespace focustune::io
