#include "backbone/features.h"

#include <cmath>
#include <string>

#include "common/error.h"
#include "nn/ops/image_warp.h"
#include "nn/tensor_io.h"

namespace focustune::backbone {

FeatureMap compute_features(gpu::Context& ctx, Backbone& net, const image::RgbaImage& img, uint32_t height) {
  if (img.width == 0 || img.height == 0) fail(ErrorCode::InvalidArgument, "features: empty image");
  if (height == 0) fail(ErrorCode::InvalidArgument, "features: target height must be positive");
  // The intrinsics only matter for mapping; any camera gives the same pixels.
  const geometry::Intrinsics camera{double(img.width), double(img.width), img.width / 2.0, img.height / 2.0};
  const image::WarpPlan plan = image::plan_warp(img.width, img.height, camera, height, image::Augmentation{});
  if (plan.width == 0 || plan.height == 0)
    fail(ErrorCode::InvalidArgument, "features: a " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                                         " image resized to height " + std::to_string(height) + " is empty");

  const gpu::Buffer rgba = nn::upload_image(ctx, img);
  const VkDeviceSize pixels = VkDeviceSize(plan.width) * plan.height;
  gpu::Buffer gray = ctx.create_buffer(pixels * 4, "features gray");
  gpu::Buffer mask = ctx.create_buffer(pixels * 4, "features mask");
  const FeatureSize fs = net.feature_size(plan.height, plan.width);
  const size_t count = size_t(net.channels()) * fs.height * fs.width;
  gpu::Buffer features = ctx.create_buffer(count * nn::dtype_bytes(net.feature_dtype()), "features");

  gpu::Stream s(ctx);
  nn::warp_to_gray(s, rgba, plan, net.gray_conversion(), img.mean_gray, {&gray}, {&mask});
  net.forward(s, {&gray}, plan.height, plan.width, {&features});
  s.submit();

  FeatureMap map;
  map.channels = net.channels();
  map.height = fs.height;
  map.width = fs.width;
  map.image_height = plan.height;
  map.image_width = plan.width;
  map.values = nn::download_floats(ctx, features, count, net.feature_dtype());
  return map;
}

void l2_normalize_descriptors(FeatureMap& map) {
  const size_t cells = size_t(map.height) * map.width;
  for (size_t i = 0; i < cells; ++i) {
    double sq = 0;
    for (uint32_t c = 0; c < map.channels; ++c) sq += double(map.values[c * cells + i]) * map.values[c * cells + i];
    if (sq == 0) continue;
    const float inv = static_cast<float>(1.0 / std::sqrt(sq));
    for (uint32_t c = 0; c < map.channels; ++c) map.values[c * cells + i] *= inv;
  }
}

}  // namespace focustune::backbone
