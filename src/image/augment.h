#pragma once
// Mapping-time augmentation (docs/defaults.md#augmentation) and the geometry of the image warp that
// applies it: scale, in-plane rotation about the image centre, brightness and contrast. The random
// draws happen on the host from a counter-based seed so that every (seed, image, visit) gives the
// same augmentation whatever the order of processing; the pixels are warped on the GPU
// (nn/ops/image_warp.h).
#include <Eigen/Core>
#include <cstdint>

#include "geometry/camera.h"

namespace focustune::image {

struct Augmentation {
  double scale = 1.0;      // extra scale on top of the resize to the target height
  double angle_deg = 0.0;  // in-plane rotation; positive turns image content from +x towards +y
  double brightness = 1.0;
  double contrast = 1.0;
};

// The rows a warp may resize an image to: mapping heights and query heights alike.
constexpr uint32_t kMinHeight = 8, kMaxHeight = 8192;

struct AugmentationRanges {
  double scale_min = 2.0 / 3.0, scale_max = 1.5;
  double angle_max_deg = 15.0;
  double brightness = 0.1;  // factor drawn from [1 - b, 1 + b]
  double contrast = 0.1;
};

Augmentation sample_augmentation(const AugmentationRanges& ranges, uint64_t seed, uint64_t image_index,
                                 uint64_t visit);

// Everything the warp kernel and the rest of mapping need to know about one warped image.
struct WarpPlan {
  uint32_t src_width = 0, src_height = 0;
  uint32_t width = 0, height = 0;  // output size
  geometry::Intrinsics intrinsics;  // of the output image
  // New camera coordinates = camera_rotation * old camera coordinates; the output image's
  // camera-to-world pose is pose * camera_rotation^T (a rotation about the camera's z axis).
  Eigen::Matrix3d camera_rotation = Eigen::Matrix3d::Identity();
  // Output pixel -> source pixel, continuous coordinates: src = A * out + b.
  Eigen::Matrix2d inverse_linear = Eigen::Matrix2d::Identity();
  Eigen::Vector2d inverse_offset = Eigen::Vector2d::Zero();
  double filter_radius = 1.0;  // tent filter radius in source pixels: 1 is bilinear; > 1 antialiases
  double brightness = 1.0, contrast = 1.0;

  geometry::Pose warp_pose(const geometry::Pose& camera_to_world) const;
};

// Resizes so that the height becomes target_height * aug.scale (truncated, as ACE does; the width
// keeps the aspect ratio, truncated), then rotates about the output image centre.
WarpPlan plan_warp(uint32_t src_width, uint32_t src_height, const geometry::Intrinsics& intrinsics,
                   uint32_t target_height, const Augmentation& aug);

}  // namespace focustune::image
