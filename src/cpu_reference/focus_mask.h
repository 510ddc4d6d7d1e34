#pragma once
// CPU brute force of the focus mask (shaders/focus_mask.comp + focus_mask_valid.comp), for the
// tests of mapping/focus_mask.h.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mapping/focus_mask.h"

namespace focustune::cpu_reference {

struct MaskResult {
  std::vector<uint32_t> mask;      // per cell, 1 = allowed
  // Per cell, 1 where the answer depends on rounding: a seed within `tolerance_px` of the radius,
  // of the frame's edge, or in front of the camera by less than 1e-6. The GPU projects in fp32
  // (division may be inexact on real GPUs), this in double from the same fp32 inputs; the two
  // agree exactly on every other cell.
  std::vector<uint8_t> ambiguous;
  size_t ambiguous_cells = 0;
};

// Every (cell, seed) pair is tested: O(cells x seeds), no acceleration to get wrong. `seeds` are
// world points; the pose, intrinsics, points and radius are rounded to fp32 first, as uploaded.
MaskResult focus_mask(const std::vector<Eigen::Vector3d>& seeds, const mapping::CameraView& view, double radius,
                      const std::vector<float>& validity, mapping::SamplingMode sampling, double tolerance_px = 1e-3);

// The seeds of FocusMaskArgs: the points model image `image` observes, or all points.
std::vector<Eigen::Vector3d> seed_points(const scene::SfmModel& model, mapping::SeedMode mode, int64_t image);

}  // namespace focustune::cpu_reference
