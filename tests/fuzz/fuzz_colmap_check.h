#pragma once
// The body of both COLMAP fuzz targets: read the model, check the indices the reader promises.
#include "common/error.h"
#include "fuzz_colmap.h"
#include "io/colmap_model.h"

namespace focustune::fuzz {

inline int fuzz_colmap(const uint8_t* data, size_t size, io::ColmapFormat format, const char* ext) {
  const std::string dir = colmap_input_to_dir(data, size, ext);
  try {
    const scene::SfmModel m = io::read_colmap_model(dir, format);
    for (const scene::SfmImage& im : m.images) {
      if (im.camera < 0 || size_t(im.camera) >= m.cameras.size()) __builtin_trap();
      if (im.observed_points.size() != im.observed_xy.size()) __builtin_trap();
      for (uint32_t p : im.observed_points)
        if (p >= m.points.size()) __builtin_trap();
    }
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace focustune::fuzz
