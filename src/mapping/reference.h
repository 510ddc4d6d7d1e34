#pragma once
// Plain CPU brute force of the focus mask (shaders/focus_mask.comp + focus_mask_valid.comp) and
// of the cell sampling (shaders/sample_cells.comp), for the tests.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mapping/focus_mask.h"
#include "mapping/sample_cells.h"

namespace focustune::mapping::ref {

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
MaskResult focus_mask(const std::vector<Eigen::Vector3d>& seeds, const CameraView& view, double radius,
                      const std::vector<float>& validity, SamplingMode sampling, double tolerance_px = 1e-3);

// The seeds of FocusMaskArgs: the points model image `image` observes, or all points.
std::vector<Eigen::Vector3d> seed_points(const io::SfmModel& model, SeedMode mode, int64_t image);

// The cell indices sample_cells draws from `mask` (size `samples`, or 0 when no cell is allowed).
std::vector<uint32_t> sample_cells(const std::vector<uint32_t>& mask, uint32_t samples, const SamplingKey& key);

}  // namespace focustune::mapping::ref
