#include "nn/ops/image_warp.h"

#include <algorithm>

#include "common/error.h"
#include "gpu/context.h"
#include "push_constants/image_warp.h"

namespace focustune::nn {

gpu::Buffer upload_image(gpu::Context& ctx, const image::RgbaImage& img) {
  if (img.pixels.size() != size_t(img.width) * img.height)
    fail(ErrorCode::InvalidArgument, "image: pixel count does not match its size");
  gpu::Buffer b = ctx.create_buffer(img.pixels.size() * 4, "image rgba");
  ctx.upload(b, img.pixels.data(), img.pixels.size() * 4);
  return b;
}

void warp_to_gray(gpu::Stream& s, const gpu::Buffer& rgba, const image::WarpPlan& plan,
                  const image::GrayConversion& conv, double mean_gray, gpu::BufferRange gray,
                  gpu::BufferRange mask) {
  using Push = push_constants::ImageWarpPush;
  const uint64_t src_bytes = uint64_t(plan.src_width) * plan.src_height * 4;
  if (rgba.size() < src_bytes) fail(ErrorCode::InvalidArgument, "warp: the image buffer is smaller than the plan's source");
  const uint64_t out_bytes = uint64_t(plan.width) * plan.height * 4;
  gray.size = mask.size = out_bytes;
  Push p{plan.src_width,
         plan.src_height,
         plan.width,
         plan.height,
         float(plan.inverse_linear(0, 0)),
         float(plan.inverse_linear(0, 1)),
         float(plan.inverse_linear(1, 0)),
         float(plan.inverse_linear(1, 1)),
         float(plan.inverse_offset(0)),
         float(plan.inverse_offset(1)),
         float(plan.filter_radius),
         float(plan.brightness),
         float(plan.contrast),
         float(std::clamp(mean_gray * plan.brightness, 0.0, 1.0)),
         conv.offset,
         conv.scale,
         conv.mode == image::GrayMode::Luma ? 1u : 0u};
  gpu::Context& ctx = s.context();
  const gpu::Pipeline& pipe = ctx.pipeline({"image_warp", {16, 8, 1}, {}, 0, 3, sizeof(Push)});
  s.dispatch(pipe, {gpu::in({&rgba, 0, src_bytes}), gpu::out(gray), gpu::out(mask)}, p,
             {uint32_t((plan.width + 15) / 16), uint32_t((plan.height + 7) / 8), 1});
}

}  // namespace focustune::nn
