#pragma once
// Scene-coordinate prediction with a trained head (head/head_spec.h) at query time: the backbone's
// channel-major descriptor map in, one scene coordinate per feature cell out. Same GEMM layout as
// the trainer (rows are cells), but only the forward pass, with fp32 weights uploaded once and
// activations reused across frames.
#include <cstdint>
#include <vector>

#include "gpu/context.h"
#include "gpu/stream.h"
#include "head/head_spec.h"
#include "nn/dtype.h"

namespace focustune::localize {

class HeadInference {
 public:
  // Uploads the weights. Error(InvalidArgument) when the layers do not match
  // head_layer_shapes(head.spec).
  HeadInference(gpu::Context& ctx, const head::HeadParams& head);

  // Records the forward pass over `cells` cells: `features` holds input_channels() x cells values of
  // `feature_type`, channel-major (the backbone's layout). The raw fc3 outputs (cells x outputs())
  // stay in an internal buffer that the next forward() overwrites; submit, then call
  // download_scene_coordinates().
  void forward(gpu::Stream& s, gpu::BufferRange features, nn::DType feature_type, uint32_t cells);

  // After the stream was submitted: cells x 3 world coordinates (dehomogenised, plus the mean).
  std::vector<double> download_scene_coordinates() const;
  // The raw fc3 outputs of the last forward(), cells x outputs() (for tests).
  std::vector<float> download_raw() const;

  const head::HeadParams& head() const { return head_; }

 private:
  struct DeviceLayer {
    gpu::Buffer weight, bias;  // [out x in] and [out], fp32
  };
  void ensure_capacity(uint32_t cells);
  void linear(gpu::Stream& s, const std::string& name, gpu::BufferRange in, uint32_t cells, gpu::BufferRange out,
              bool accumulate);

  gpu::Context& ctx_;
  head::HeadParams head_;
  std::vector<DeviceLayer> layers_;  // head_.layers order
  gpu::Buffer identity_;             // in_channels x in_channels: turns the features row-major via a TN GEMM
                                     // (without a tail: tail.0 does that)
  uint32_t capacity_ = 0, last_cells_ = 0;
  gpu::Buffer rows_, res_, t0_, t1_, raw_, tail_;
};

}  // namespace focustune::localize
