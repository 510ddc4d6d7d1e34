#include "backbone/ace_encoder.h"

#include "backbone/conv_stack.h"
#include "common/error.h"
#include "io/torch_state_dict.h"

namespace focustune::backbone {

const std::vector<AceLayerSpec>& ace_encoder_layer_specs() {
  static const std::vector<AceLayerSpec> specs = {
      {"conv1", 1, 32, 3, 1, true},           {"conv2", 32, 64, 3, 2, true},
      {"conv3", 64, 128, 3, 2, true},         {"conv4", 128, 256, 3, 2, true},
      {"res1_conv1", 256, 256, 3, 1, true},   {"res1_conv2", 256, 256, 1, 1, true},
      {"res1_conv3", 256, 256, 3, 1, true},   {"res2_conv1", 256, 512, 3, 1, true},
      {"res2_conv2", 512, 512, 1, 1, true},   {"res2_conv3", 512, 512, 3, 1, true},
      {"res2_skip", 256, 512, 1, 1, false},
  };
  return specs;
}

std::vector<io::ConvLayer> load_ace_encoder_weights(const std::string& path) {
  const io::StateDict dict = io::read_torch_state_dict(path);
  std::vector<io::ExpectedTensor> expected;
  for (const AceLayerSpec& l : ace_encoder_layer_specs()) {
    expected.push_back({std::string(l.name) + ".weight", {l.out_channels, l.in_channels, l.kernel, l.kernel}});
    expected.push_back({std::string(l.name) + ".bias", {l.out_channels}});
  }
  io::require_state_dict(dict, expected, "an ACE encoder state_dict");
  std::vector<io::ConvLayer> layers;
  for (const AceLayerSpec& l : ace_encoder_layer_specs()) {
    io::ConvLayer c;
    c.name = l.name;
    c.weight = dict.at(c.name + ".weight");
    c.bias = dict.at(c.name + ".bias");
    c.stride = l.stride;
    c.pad = l.kernel / 2;
    c.relu = l.relu;
    layers.push_back(std::move(c));
  }
  return layers;
}

namespace {

class AceEncoder final : public Backbone {
 public:
  AceEncoder(gpu::Context& ctx, const std::vector<io::ConvLayer>& layers, nn::DType activations)
      : stack_(ctx, layers, activations) {
    activations_ = activations;
    weights_hash_ = stack_.hash();
  }
  const std::string& name() const override { return name_; }
  uint32_t channels() const override { return 512; }
  // ACE's loader: luma grayscale, then (g - 0.4) / 0.25.
  image::GrayConversion gray_conversion() const override { return {image::GrayMode::Luma, 0.4f, 4.0f}; }

  void forward(gpu::Stream& s, gpu::BufferRange gray, uint32_t h, uint32_t w, gpu::BufferRange features) override {
    if (h == 0 || w == 0) fail(ErrorCode::InvalidArgument, "ace encoder: empty image");
    // The input must be in the activation dtype; for fp32 the caller's range is used directly.
    Activation x{gray, 1, h, w};
    if (stack_.dtype() != nn::DType::F32) {
      x = stack_.activation("input", 1, h, w);
      stack_.convert(s, gray, x);
    }
    Activation r = stack_.conv(s, "conv1", x);
    r = stack_.conv(s, "conv2", r);
    r = stack_.conv(s, "conv3", r);
    r = stack_.conv(s, "conv4", r);
    Activation y = stack_.conv(s, "res1_conv1", r);
    y = stack_.conv(s, "res1_conv2", y);
    y = stack_.conv(s, "res1_conv3", y);
    r = stack_.add(s, "res1.out", r, y);
    y = stack_.conv(s, "res2_conv1", r);
    y = stack_.conv(s, "res2_conv2", y);
    y = stack_.conv(s, "res2_conv3", y);
    const Activation skip = stack_.conv(s, "res2_skip", r);
    stack_.add_into(s, skip, y, features);
  }

 private:
  std::string name_ = "ace";
  ConvStack stack_;
};

}  // namespace

std::unique_ptr<Backbone> create_ace_encoder(gpu::Context& ctx, const std::vector<io::ConvLayer>& layers,
                                             nn::DType activations) {
  return std::make_unique<AceEncoder>(ctx, layers, activations);
}

}  // namespace focustune::backbone
