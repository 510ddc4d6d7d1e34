#pragma once
// Image preprocessing on the GPU: the decoded image is uploaded once and warped (resize,
// augmentation; image/augment.h plans it) into the grayscale, normalised image the backbone
// reads, plus a validity mask.
#include "gpu/stream.h"
#include "image/augment.h"
#include "image/gray_conversion.h"
#include "image/image.h"

namespace focustune::nn {

// Uploads the pixels into a new device buffer (one uint32 RGBA per pixel).
gpu::Buffer upload_image(gpu::Context& ctx, const image::RgbaImage& img);

// Records the warp: `gray` and `mask` receive plan.width * plan.height floats each. The contrast
// pivot is the source image's mean gray after brightness (torchvision's adjust_contrast pivot).
void warp_to_gray(gpu::Stream& s, const gpu::Buffer& rgba, const image::WarpPlan& plan,
                  const image::GrayConversion& conv, double mean_gray, gpu::BufferRange gray,
                  gpu::BufferRange mask);

}  // namespace focustune::nn
