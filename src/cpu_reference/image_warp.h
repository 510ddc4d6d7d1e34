#pragma once
// Plain C++ reference of the image warp kernel (shaders/image_warp.comp), in double precision.
#include <vector>

#include "image/augment.h"
#include "image/gray_conversion.h"
#include "image/image.h"

namespace focustune::cpu_reference {

struct WarpResult {
  std::vector<float> gray, mask;
};

WarpResult warp_to_gray(const image::RgbaImage& img, const image::WarpPlan& plan, const image::GrayConversion& conv);

}  // namespace focustune::cpu_reference
