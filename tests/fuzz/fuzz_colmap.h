#pragma once
// One COLMAP fuzz input = cameras, images and points3D joined by kPartSeparator, written as a
// model folder (shared with tests/test_fuzz_regressions.cpp).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_input.h"

namespace focustune::fuzz {

// Writes cameras<ext>, images<ext>, points3D<ext> into scratch_dir() and returns that folder.
inline std::string colmap_input_to_dir(const uint8_t* data, size_t size, const std::string& ext) {
  const std::vector<std::string> parts = split_parts(data, size, 3);
  write_scratch("cameras" + ext, parts[0]);
  write_scratch("images" + ext, parts[1]);
  write_scratch("points3D" + ext, parts[2]);
  return scratch_dir();
}

}  // namespace focustune::fuzz
