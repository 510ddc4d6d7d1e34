#pragma once
// Dense descriptors of one image, end to end: the decoded image is uploaded once, warped to the
// target height and normalised as the backbone wants, run through the backbone, all in one
// submit, and the descriptor map downloaded as fp32. `focustune features` and the C API use this;
// mapping and localization keep the features on the GPU instead.
#include <cstdint>
#include <vector>

#include "backbone/backbone.h"
#include "image/image.h"

namespace focustune::backbone {

struct FeatureMap {
  uint32_t channels = 0, height = 0, width = 0;  // C x H x W, C order
  uint32_t image_height = 0, image_width = 0;    // of the resized image the backbone saw
  std::vector<float> values;
};

// Resizes to `height` rows (width keeps the aspect ratio, truncated; antialiased when shrinking).
// Error(InvalidArgument) when the image or height is empty.
FeatureMap compute_features(gpu::Context& ctx, Backbone& net, const image::RgbaImage& img, uint32_t height);

// Scales every descriptor (the C values at one cell) to unit length, as XFeat does for matching;
// all-zero descriptors stay zero.
void l2_normalize_descriptors(FeatureMap& map);

}  // namespace focustune::backbone
