#pragma once
// Plain C++ reference of the image warp kernel (shaders/image_warp.comp), in double precision.
#include <vector>

#include "image/augment.h"
#include "image/image.h"
#include "image/preprocess.h"

namespace focustune::image::ref {

struct WarpResult {
  std::vector<float> gray, mask;
};

WarpResult warp_to_gray(const RgbaImage& img, const WarpPlan& plan, const GrayConversion& conv);

}  // namespace focustune::image::ref
