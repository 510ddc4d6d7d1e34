#include "backbone/ace_encoder.h"

#include "backbone/conv_stack.h"
#include "common/error.h"

namespace focustune::backbone {

namespace {

class AceEncoder final : public Backbone {
 public:
  AceEncoder(gpu::Context& ctx, const std::vector<weights::ConvLayer>& layers, nn::DType activations)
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

std::unique_ptr<Backbone> create_ace_encoder(gpu::Context& ctx, const std::vector<weights::ConvLayer>& layers,
                                             nn::DType activations) {
  return std::make_unique<AceEncoder>(ctx, layers, activations);
}

}  // namespace focustune::backbone
