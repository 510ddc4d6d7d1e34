#pragma once
// fuzz_map's input transformation (shared with tests/test_fuzz_regressions.cpp): the bytes with
// their last 8 replaced by the FNV-1a checksum of all before, as write_map computes it.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "map/map_file.h"

namespace focustune::fuzz {

inline std::string with_map_checksum(const uint8_t* data, size_t size) {
  std::string b(reinterpret_cast<const char*>(data), size);
  if (b.size() >= 16) {
    const uint64_t sum = map::fnv1a64(b.data(), b.size() - 8);
    std::memcpy(&b[b.size() - 8], &sum, 8);
  }
  return b;
}

}  // namespace focustune::fuzz
