#pragma once
// Which feature cells of a visit may enter the training buffer, and how many are drawn:
// FocusTune's contribution (focus_mask.h makes the mask, sample_cells.h draws from it).
#include <cstdint>

namespace focustune::mapping {

enum class SamplingMode { Uniform, Focus };    // --sampling uniform | focus
enum class SeedMode { Observed, AllVisible };  // --seeds observed | all-visible

struct SamplingOptions {
  SamplingMode mode = SamplingMode::Focus;
  SeedMode seeds = SeedMode::Observed;  // the SfM points a frame's mask is made from
  double radius = 5.0;                  // px of the warped image
  uint32_t samples_per_image = 1024;    // cells drawn per visit
};

}  // namespace focustune::mapping
