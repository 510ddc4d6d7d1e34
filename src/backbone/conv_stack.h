#pragma once
// The building block both backbones share: conv layers with their weights on the GPU, and the
// activation buffers of one input size, created on first use and kept for the next image.
#include <map>
#include <string>
#include <vector>

#include "gpu/context.h"
#include "gpu/stream.h"
#include "weights/conv_weights.h"
#include "nn/dtype.h"

namespace focustune::backbone {

// A [C][H][W] activation (batch 1): usually a backbone-owned buffer, or the caller's input.
struct Activation {
  gpu::BufferRange where;
  uint32_t channels = 0, height = 0, width = 0;
  gpu::BufferRange range() const { return where; }
};

// FNV-1a 64 over every layer's name, shape and values.
uint64_t layers_hash(const std::vector<weights::ConvLayer>& layers);

class ConvStack {
 public:
  ConvStack(gpu::Context& ctx, const std::vector<weights::ConvLayer>& layers, nn::DType activations);

  // FNV-1a 64 over every layer's name, shape and values.
  uint64_t hash() const { return hash_; }
  nn::DType dtype() const { return dtype_; }
  gpu::Context& context() { return ctx_; }

  // A named activation buffer of this shape: the same buffer every time for the same name and
  // shape, a new one when the shape changes.
  Activation activation(const std::string& name, uint32_t channels, uint32_t height, uint32_t width,
                        nn::DType dtype);
  Activation activation(const std::string& name, uint32_t channels, uint32_t height, uint32_t width) {
    return activation(name, channels, height, width, dtype_);
  }
  // Runs layer `name` on `in` into a new activation named after the layer.
  Activation conv(gpu::Stream& s, const std::string& name, const Activation& in);
  // Same, into a given output range (the backbone's final features).
  void conv_into(gpu::Stream& s, const std::string& name, const Activation& in, gpu::BufferRange out);
  Activation add(gpu::Stream& s, const std::string& name, const Activation& a, const Activation& b, bool relu = false);
  void add_into(gpu::Stream& s, const Activation& a, const Activation& b, gpu::BufferRange out);
  // fp32 [C][H][W] -> `to` in the stack's dtype.
  void convert(gpu::Stream& s, gpu::BufferRange from, const Activation& to);

 private:
  struct Layer {
    weights::ConvLayer spec;  // weights kept on the host only for hashing at load
    gpu::Buffer weight, bias;
  };
  const Layer& layer(const std::string& name) const;

  gpu::Context& ctx_;
  nn::DType dtype_;
  std::map<std::string, Layer> layers_;
  struct Slot {
    gpu::Buffer buffer;
    uint32_t c = 0, h = 0, w = 0;
    nn::DType dtype = nn::DType::F32;
  };
  std::map<std::string, Slot> slots_;
  uint64_t hash_ = 0;
};

}  // namespace focustune::backbone
