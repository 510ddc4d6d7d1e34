#pragma once
// What one visit of mapping's buffer fill looked like, as plain data: mapping downloads it for a
// MapObserver (mapping/map_observer.h), debug/map_pictures.h draws it.
#include <cstdint>
#include <vector>

#include "image/gray_conversion.h"

namespace focustune::records {

// One augmented visit as the backbone saw it, downloaded after its submit.
struct VisitPicture {
  uint32_t width = 0, height = 0;   // of the warped image
  std::vector<float> gray;          // width * height: the backbone's input, normalised by `conversion`
  std::vector<float> validity;      // width * height, 1 = inside the source frame
  image::GrayConversion conversion;
  uint32_t cells_x = 0;             // of the feature grid, (width + 7) / 8
  std::vector<uint32_t> mask;       // per cell, 1 = allowed (focus_mask's output)
  std::vector<uint32_t> sampled;    // cell indices drawn into the buffer (y * cells_x + x)
};

}  // namespace focustune::records
