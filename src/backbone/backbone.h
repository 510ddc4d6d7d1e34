#pragma once
// A frozen, scene-agnostic backbone: normalised grayscale image -> dense descriptors at 1/8
// resolution (docs/backbones.md). Weights are uploaded once; the forward pass is recorded into
// the caller's Stream and its features stay on the GPU for the next stage (sampling or the head).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gpu/stream.h"
#include "image/gray_conversion.h"
#include "weights/conv_weights.h"
#include "nn/dtype.h"
#include "nn/precision.h"

namespace focustune::backbone {

struct FeatureSize {
  uint32_t height = 0, width = 0;
};

// What forward() writes. TailPatches (XFeat only): the 3x3 patch of every cell of fusion.0's
// output, 576 channels (nn/ops/patches.h), for a head that tunes the backbone's last two layers
// itself (head/head_spec.h's tail, `map --tune-backbone`).
enum class BackboneOutput { Descriptors, TailPatches };

struct BackboneOptions {
  // "xfeat" or "xfeat-multiscale" (XFeat's ONNX weights, backbone/xfeat.h), or "ace" (ACE's
  // encoder .pt)
  std::string name = "xfeat";
  std::string weights;         // where `in_memory` came from (a path, "MAP (embedded backbone)"), for messages
  // Storage of activations and features (nn/precision.h).
  nn::Precision precision = nn::Precision::Fp32;
  // The weights themselves: a map's embedded copy, or what io::load_backbone_weights read from
  // `weights` (the runtime reads no weights file itself).
  std::shared_ptr<const weights::BackboneWeights> in_memory;
  BackboneOutput output = BackboneOutput::Descriptors;
};

// The layers a TailPatches backbone leaves to the head, as the head's tail takes them: the 3x3
// layer's weight [C x 9 C'] (its [out][in][ky][kx] order, the patches' channel order) and the
// 1x1 layer's [C x C], with biases; inputs = 9 C'.
struct TailWeights {
  uint32_t inputs = 0, channels = 0;
  std::vector<float> first, first_bias, second, second_bias;
};
// Error(Unsupported) for a backbone without a tail to tune (ace, xfeat-multiscale).
TailWeights tail_weights(const std::string& name, const weights::BackboneWeights& weights);

class Backbone {
 public:
  virtual ~Backbone() = default;
  virtual const std::string& name() const = 0;
  virtual uint32_t channels() const = 0;
  // How images are turned gray and normalised before forward() (the warp kernel applies it).
  virtual image::GrayConversion gray_conversion() const = 0;
  // ceil(h / 8) x ceil(w / 8) for both backbones.
  FeatureSize feature_size(uint32_t h, uint32_t w) const { return {(h + 7) / 8, (w + 7) / 8}; }
  nn::DType feature_dtype() const { return activations_; }
  // Hash of the weights as loaded (FNV-1a 64 over names, shapes and values): maps record it so a
  // map is never used with other weights.
  uint64_t weights_hash() const { return weights_hash_; }

  // Records the forward pass: `gray` holds h x w fp32 values (already normalised by
  // gray_conversion()); `features` receives channels() x feature_size() values of feature_dtype().
  // Intermediate buffers are owned by the backbone and reused across calls of the same size, so
  // submit the stream before calling forward() again.
  virtual void forward(gpu::Stream& s, gpu::BufferRange gray, uint32_t h, uint32_t w, gpu::BufferRange features) = 0;

 protected:
  nn::DType activations_ = nn::DType::F32;
  uint64_t weights_hash_ = 0;
};

// The backbone's default weights under the shared folder ("weights/xfeat/xfeat.onnx" for both
// XFeat backbones), or empty when it has none (ACE's encoder must be given).
std::string shared_weights_file(const std::string& name);

// The help of every --weights option: where each backbone's weights come from when not given.
const std::string& weights_help();

// What Backbone::weights_hash() reports for these weights, without a GPU.
uint64_t weights_hash(const weights::BackboneWeights& weights);

// Uploads options.in_memory, checked against the architecture first (Error(Format) naming
// options.weights and the layer); Error(InvalidArgument) when it is not set.
// Error(Unsupported) for fp16 precision on a device without 16-bit storage.
std::unique_ptr<Backbone> create_backbone(gpu::Context& ctx, const BackboneOptions& options);

}  // namespace focustune::backbone
