#include "backbone/xfeat.h"

#include "backbone/conv_stack.h"
#include "common/error.h"
#include "nn/ops/copy_window.h"
#include "nn/ops/normalize.h"
#include "nn/ops/patches.h"
#include "nn/ops/pool.h"
#include "nn/ops/resize.h"

namespace focustune::backbone {

namespace {

class XFeat final : public Backbone {
 public:
  XFeat(gpu::Context& ctx, const weights::BackboneWeights& w, nn::DType activations, bool multiscale, bool patches)
      : name_(multiscale ? "xfeat-multiscale" : "xfeat"),
        multiscale_(multiscale),
        patches_(patches),
        stack_(ctx, w.layers, activations),
        eps_(w.instance_norm_epsilon) {
    activations_ = activations;
    weights_hash_ = stack_.hash();
  }
  const std::string& name() const override { return name_; }
  uint32_t channels() const override { return multiscale_ ? 192 : patches_ ? 64 * 9 : 64; }
  image::GrayConversion gray_conversion() const override { return {image::GrayMode::MeanRgb, 0.0f, 1.0f}; }

  void forward(gpu::Stream& s, gpu::BufferRange gray, uint32_t h, uint32_t w, gpu::BufferRange features) override {
    if (h == 0 || w == 0) fail(ErrorCode::InvalidArgument, "xfeat: empty image");
    gpu::Context& ctx = stack_.context();
    const nn::DType t = stack_.dtype();

    // Per-image standardisation on the unpadded image, then edge-replicate to multiples of 32
    // (XFeat's strides need it), as the reference implementation does.
    const Activation normalised = stack_.activation("normalised", 1, h, w, nn::DType::F32);
    const VkDeviceSize scratch_bytes = nn::instance_norm_scratch_bytes(ctx, 1, h * w);
    if (!scratch_.valid() || scratch_.size() < scratch_bytes) scratch_ = ctx.create_buffer(scratch_bytes, "xfeat scratch");
    nn::instance_norm(s, gray, normalised.range(), {&scratch_}, 1, 1, h, w, nn::DType::F32, nn::DType::F32, eps_);
    const uint32_t hp = (h + 31) / 32 * 32, wp = (w + 31) / 32 * 32;
    const Activation x = stack_.activation("padded", 1, hp, wp);
    nn::copy_window(s, {1, h, w, hp, wp, 0, 0, nn::DType::F32, t, normalised.range(), x.range()});

    Activation b1 = stack_.conv(s, "block1.0", x);
    b1 = stack_.conv(s, "block1.1", b1);
    b1 = stack_.conv(s, "block1.2", b1);
    b1 = stack_.conv(s, "block1.3", b1);
    const Activation pooled = stack_.activation("skip1.pool", 1, hp / 4, wp / 4);
    nn::avg_pool2d(s, x.range(), pooled.range(), 1, 1, hp, wp, 4, 4, t, t);
    const Activation skip = stack_.conv(s, "skip1", pooled);
    Activation x2 = stack_.add(s, "block2.in", b1, skip);
    x2 = stack_.conv(s, "block2.0", x2);
    x2 = stack_.conv(s, "block2.1", x2);
    Activation x3 = stack_.conv(s, "block3.0", x2);
    x3 = stack_.conv(s, "block3.1", x3);
    x3 = stack_.conv(s, "block3.2", x3);
    Activation x4 = stack_.conv(s, "block4.0", x3);
    x4 = stack_.conv(s, "block4.1", x4);
    x4 = stack_.conv(s, "block4.2", x4);
    Activation x5 = stack_.conv(s, "block5.0", x4);
    x5 = stack_.conv(s, "block5.1", x5);
    x5 = stack_.conv(s, "block5.2", x5);
    x5 = stack_.conv(s, "block5.3", x5);

    const Activation up4 = stack_.activation("up4", 64, x3.height, x3.width);
    nn::resize_bilinear(s, x4.range(), up4.range(), 1, 64, x4.height, x4.width, x3.height, x3.width, t, t);
    const Activation up5 = stack_.activation("up5", 64, x3.height, x3.width);
    nn::resize_bilinear(s, x5.range(), up5.range(), 1, 64, x5.height, x5.width, x3.height, x3.width, t, t);
    const FeatureSize out = feature_size(h, w);
    if (multiscale_) {
      // Planes are channel-major, so concatenation is three crops into consecutive channel blocks.
      const VkDeviceSize block = VkDeviceSize(64) * out.height * out.width * nn::dtype_bytes(t);
      const Activation* maps[3] = {&x3, &up4, &up5};
      for (uint32_t i = 0; i < 3; ++i) {
        const gpu::BufferRange dst{features.buffer, features.offset + i * block, block};
        nn::copy_window(s, {64, x3.height, x3.width, out.height, out.width, 0, 0, t, t, maps[i]->range(), dst});
      }
      return;
    }
    Activation f = stack_.add(s, "fusion.in", stack_.add(s, "fusion.sum", x3, up4), up5);
    f = stack_.conv(s, "fusion.0", f);
    if (patches_) {
      // The patches come from the whole padded map, so cells at the crop's edge see the padded
      // image's cells beyond it, as fusion.1 does; zeros only beyond the padded map.
      nn::patches(s, {64, f.height, f.width, out.height, out.width, 3, t, f.range(), features});
      return;
    }
    f = stack_.conv(s, "fusion.1", f);

    if (out.height == f.height && out.width == f.width) {
      stack_.conv_into(s, "fusion.2", f, features);
    } else {
      const Activation full = stack_.conv(s, "fusion.2", f);
      nn::copy_window(s, {64, full.height, full.width, out.height, out.width, 0, 0, t, t, full.range(), features});
    }
  }

 private:
  std::string name_;
  bool multiscale_, patches_;
  ConvStack stack_;
  float eps_;
  gpu::Buffer scratch_;
};

}  // namespace

std::unique_ptr<Backbone> create_xfeat(gpu::Context& ctx, const weights::BackboneWeights& weights, nn::DType activations,
                                       bool multiscale, BackboneOutput output) {
  if (multiscale && output == BackboneOutput::TailPatches)
    fail(ErrorCode::Unsupported, "xfeat-multiscale has no tail to tune");
  return std::make_unique<XFeat>(ctx, weights, activations, multiscale, output == BackboneOutput::TailPatches);
}

}  // namespace focustune::backbone
