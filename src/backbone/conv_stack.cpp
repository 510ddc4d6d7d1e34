#include "backbone/conv_stack.h"

#include <cstring>

#include "common/error.h"
#include "storage/binary_writer.h"
#include "nn/ops/conv2d.h"
#include "nn/ops/copy_window.h"
#include "nn/ops/elementwise.h"
#include "nn/tensor_io.h"

namespace focustune::backbone {

ConvStack::ConvStack(gpu::Context& ctx, const std::vector<weights::ConvLayer>& layers, nn::DType activations)
    : ctx_(ctx), dtype_(activations) {
  if (dtype_ == nn::DType::F16 && !ctx.info().storage_16bit)
    fail(ErrorCode::Unsupported, "fp16 activations need 16-bit storage, which " + ctx.info().name + " lacks");
  hash_ = layers_hash(layers);
  for (const weights::ConvLayer& l : layers) {
    Layer gl;
    gl.spec.name = l.name;
    gl.spec.weight.shape = l.weight.shape;
    gl.spec.stride = l.stride;
    gl.spec.pad = l.pad;
    gl.spec.relu = l.relu;
    gl.weight = nn::upload_floats(ctx, l.weight.data, nn::DType::F32, l.name + ".weight");
    gl.bias = nn::upload_floats(ctx, l.bias.data, nn::DType::F32, l.name + ".bias");
    layers_.emplace(l.name, std::move(gl));
  }
}

uint64_t layers_hash(const std::vector<weights::ConvLayer>& layers) {
  uint64_t h = storage::fnv1a64(nullptr, 0);
  for (const weights::ConvLayer& l : layers) {
    h = storage::fnv1a64(l.name.data(), l.name.size(), h);
    h = storage::fnv1a64(l.weight.shape.data(), l.weight.shape.size() * sizeof(int64_t), h);
    h = storage::fnv1a64(l.weight.data.data(), l.weight.data.size() * sizeof(float), h);
    h = storage::fnv1a64(l.bias.data.data(), l.bias.data.size() * sizeof(float), h);
  }
  return h;
}

const ConvStack::Layer& ConvStack::layer(const std::string& name) const {
  auto it = layers_.find(name);
  if (it == layers_.end()) fail(ErrorCode::Internal, "backbone: no layer named '" + name + "'");
  return it->second;
}

Activation ConvStack::activation(const std::string& name, uint32_t c, uint32_t h, uint32_t w, nn::DType dtype) {
  Slot& slot = slots_[name];
  if (!slot.buffer.valid() || slot.c != c || slot.h != h || slot.w != w || slot.dtype != dtype) {
    slot.buffer = ctx_.create_buffer(uint64_t(c) * h * w * nn::dtype_bytes(dtype), "activation " + name);
    slot.c = c;
    slot.h = h;
    slot.w = w;
    slot.dtype = dtype;
  }
  return {{&slot.buffer, 0, VK_WHOLE_SIZE}, c, h, w};
}

static nn::Conv2dArgs conv_args(const weights::ConvLayer& spec, const Activation& in, nn::DType dtype) {
  nn::Conv2dArgs a;
  a.in_channels = in.channels;
  a.height = in.height;
  a.width = in.width;
  a.out_channels = uint32_t(spec.out_channels());
  a.kernel_h = a.kernel_w = uint32_t(spec.kernel());
  a.stride_h = a.stride_w = uint32_t(spec.stride);
  a.pad_h = a.pad_w = uint32_t(spec.pad);
  a.relu = spec.relu;
  a.dtype = dtype;
  if (uint32_t(spec.in_channels()) != in.channels)
    fail(ErrorCode::Internal, "backbone layer " + spec.name + " expects " + std::to_string(spec.in_channels()) +
                                  " input channels, got " + std::to_string(in.channels));
  return a;
}

Activation ConvStack::conv(gpu::Stream& s, const std::string& name, const Activation& in) {
  const Layer& l = layer(name);
  nn::Conv2dArgs a = conv_args(l.spec, in, dtype_);
  Activation out = activation(name, a.out_channels, a.out_height(), a.out_width());
  a.input = in.range();
  a.weights = {&l.weight};
  a.bias = {&l.bias};
  a.output = out.range();
  nn::conv2d(s, a);
  return out;
}

void ConvStack::conv_into(gpu::Stream& s, const std::string& name, const Activation& in, gpu::BufferRange out) {
  const Layer& l = layer(name);
  nn::Conv2dArgs a = conv_args(l.spec, in, dtype_);
  a.input = in.range();
  a.weights = {&l.weight};
  a.bias = {&l.bias};
  a.output = out;
  nn::conv2d(s, a);
}

Activation ConvStack::add(gpu::Stream& s, const std::string& name, const Activation& a, const Activation& b,
                          bool relu) {
  if (a.channels != b.channels || a.height != b.height || a.width != b.width)
    fail(ErrorCode::Internal, "backbone: adding activations of different shapes at " + name);
  Activation out = activation(name, a.channels, a.height, a.width);
  nn::add(s, a.range(), b.range(), out.range(), a.channels * a.height * a.width, dtype_, relu);
  return out;
}

void ConvStack::add_into(gpu::Stream& s, const Activation& a, const Activation& b, gpu::BufferRange out) {
  if (a.channels != b.channels || a.height != b.height || a.width != b.width)
    fail(ErrorCode::Internal, "backbone: adding activations of different shapes");
  nn::add(s, a.range(), b.range(), out, a.channels * a.height * a.width, dtype_, false);
}

void ConvStack::convert(gpu::Stream& s, gpu::BufferRange from, const Activation& to) {
  nn::copy_window(s, {to.channels, to.height, to.width, to.height, to.width, 0, 0, nn::DType::F32, dtype_, from,
                      to.range()});
}

}  // namespace focustune::backbone
