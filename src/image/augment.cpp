#include "image/augment.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/random.h"

namespace focustune::image {

Augmentation sample_augmentation(const AugmentationRanges& r, uint64_t seed, uint64_t image_index, uint64_t visit) {
  CounterRng rng(seed, image_index, visit, 0x617567u /* "aug" */);
  Augmentation a;
  a.scale = r.scale_min + (r.scale_max - r.scale_min) * rng.uniform();
  a.angle_deg = (2.0 * rng.uniform() - 1.0) * r.angle_max_deg;
  a.brightness = 1.0 + (2.0 * rng.uniform() - 1.0) * r.brightness;
  a.contrast = 1.0 + (2.0 * rng.uniform() - 1.0) * r.contrast;
  return a;
}

geometry::Pose WarpPlan::warp_pose(const geometry::Pose& camera_to_world) const {
  geometry::Pose out = camera_to_world;
  out.block<3, 3>(0, 0) = camera_to_world.block<3, 3>(0, 0) * camera_rotation.transpose();
  return out;
}

WarpPlan plan_warp(uint32_t src_width, uint32_t src_height, const geometry::Intrinsics& k, uint32_t target_height,
                   const Augmentation& aug) {
  if (src_width == 0 || src_height == 0) fail(ErrorCode::InvalidArgument, "warp: empty source image");
  if (target_height == 0) fail(ErrorCode::InvalidArgument, "warp: target height 0");
  if (!(aug.scale > 0.0) || !std::isfinite(aug.angle_deg))
    fail(ErrorCode::InvalidArgument, "warp: invalid augmentation");
  WarpPlan p;
  p.src_width = src_width;
  p.src_height = src_height;
  p.height = std::max<uint32_t>(1, uint32_t(double(target_height) * aug.scale));
  p.width = std::max<uint32_t>(1, uint32_t(double(src_width) * p.height / src_height));
  const double sx = double(p.width) / src_width, sy = double(p.height) / src_height;

  // Scaled camera: a resize about the origin (pixel corners) scales focal lengths and principal point.
  const double fx = k.fx * sx, fy = k.fy * sy;
  const Eigen::Vector2d c_scaled(k.cx * sx, k.cy * sy);

  // In-plane rotation about the output centre m: p'' = m + A (p' - m) with
  // A = diag(f) Rot(theta) diag(1/f). This is exactly the camera rotated about its z axis, with the
  // principal point moved to m + A (c' - m) (unchanged when it is at the centre).
  const double theta = aug.angle_deg * M_PI / 180.0;
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix2d rot;
  rot << c, -s, s, c;
  const Eigen::Matrix2d f = Eigen::Vector2d(fx, fy).asDiagonal();
  const Eigen::Matrix2d f_inv = Eigen::Vector2d(1.0 / fx, 1.0 / fy).asDiagonal();
  const Eigen::Matrix2d a = f * rot * f_inv;
  const Eigen::Vector2d m(p.width / 2.0, p.height / 2.0);
  const Eigen::Vector2d c_out = m + a * (c_scaled - m);
  p.intrinsics = {fx, fy, c_out.x(), c_out.y()};
  p.camera_rotation << c, -s, 0, s, c, 0, 0, 0, 1;

  // Inverse: src = S^-1 (m + A^-1 (out - m)).
  const Eigen::Matrix2d s_inv = Eigen::Vector2d(1.0 / sx, 1.0 / sy).asDiagonal();
  const Eigen::Matrix2d a_inv = a.inverse();
  p.inverse_linear = s_inv * a_inv;
  p.inverse_offset = s_inv * (m - a_inv * m);
  // Antialias when shrinking: the tent filter widens to cover the source footprint of one pixel.
  p.filter_radius = std::max(1.0, 1.0 / std::min(sx, sy));
  p.brightness = aug.brightness;
  p.contrast = aug.contrast;
  return p;
}

}  // namespace focustune::image
