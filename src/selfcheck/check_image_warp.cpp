#include "common/numeric.h"
#include "cpu_reference/image_warp.h"
#include "image/augment.h"
#include "nn/ops/image_warp.h"
#include "nn/tensor_io.h"
#include "selfcheck/checks.h"

namespace focustune::selfcheck {

// The preprocessing warp on a synthetic RGB image: a plain antialiased resize, and a mapping-time
// augmentation (scale, rotation with reflection padding, brightness/contrast) against the CPU warp.
void check_image_warp(gpu::Context& ctx, Results& out) {
  const uint32_t w = 97, h = 61;
  std::vector<uint8_t> px(size_t(w) * h * 3);
  const auto noise = random_vector(px.size(), 81, 0.0f, 255.0f);
  for (size_t i = 0; i < px.size(); ++i) px[i] = static_cast<uint8_t>(noise[i]);
  const image::RgbaImage img = image::image_from_pixels(px.data(), w, h, 3, size_t(w) * 3);
  const geometry::Intrinsics k{80, 82, 48.5, 30.5};
  struct Case {
    image::Augmentation aug;
    uint32_t height;
    image::GrayConversion conv;
    const char* shape;
  };
  const Case cases[] = {
      {{}, 23, {image::GrayMode::MeanRgb, 0, 1}, "97x61 -> 36x23"},
      {image::sample_augmentation({}, 5, 3, 1), 40, {image::GrayMode::Luma, 0.4f, 4.0f}, "97x61 -> h40 augmented"},
  };
  const gpu::Buffer rgba = nn::upload_image(ctx, img);
  for (const Case& c : cases) {
    const image::WarpPlan plan = image::plan_warp(w, h, k, c.height, c.aug);
    const size_t n = size_t(plan.width) * plan.height;
    gpu::Buffer gray = ctx.create_buffer(n * 4, "warp gray"), mask = ctx.create_buffer(n * 4, "warp mask");
    gpu::Stream s(ctx);
    nn::warp_to_gray(s, rgba, plan, c.conv, img.mean_gray, {&gray}, {&mask});
    s.submit();
    const cpu_reference::WarpResult want = cpu_reference::warp_to_gray(img, plan, c.conv);
    // Absolute error in normalised gray units: fp32 filter sums of up to ~20 taps.
    CheckResult r{"image_warp", c.shape, 0, 1e-4, false, {}};
    r.error = std::max(max_abs_error(nn::download_floats(ctx, gray, n, nn::DType::F32), want.gray),
                       max_abs_error(nn::download_floats(ctx, mask, n, nn::DType::F32), want.mask));
    r.passed = r.error <= r.tolerance;
    out.push_back(r);
  }
}

}  // namespace focustune::selfcheck
