#pragma once
#include <memory>

#include "backbone/backbone.h"
#include "weights/conv_weights.h"

namespace focustune::backbone {

// XFeat's descriptor path (Potje et al., CVPR 2024) from its ONNX weights: "xfeat", the 64-d fused
// descriptors. With `multiscale`, "xfeat-multiscale": the three maps XFeat fuses (1/8, and 1/16
// and 1/32 bilinearly upsampled to 1/8, 64 channels each) concatenated into 192 channels instead
// of fused, for the head to weigh (issue 6's lever; the fusion layers are skipped). With
// BackboneOutput::TailPatches (not with multiscale): fusion.0's 3x3 patches, 576 channels, for a
// head that tunes fusion.1 and fusion.2 (backbone.h's tail_weights()).
std::unique_ptr<Backbone> create_xfeat(gpu::Context& ctx, const weights::BackboneWeights& weights, nn::DType activations,
                                       bool multiscale = false, BackboneOutput output = BackboneOutput::Descriptors);

}  // namespace focustune::backbone
