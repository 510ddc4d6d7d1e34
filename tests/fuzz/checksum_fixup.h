#pragma once
// fuzz_map's and fuzz_checkpoint's input transformation (shared with tests/test_fuzz_regressions.cpp):
// the bytes with their last 8 replaced by the FNV-1a checksum of all before, as write_map and
// write_checkpoint compute it.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "storage/binary_writer.h"

namespace focustune::fuzz {

inline std::string with_checksum(const uint8_t* data, size_t size) {
  std::string b(reinterpret_cast<const char*>(data), size);
  if (b.size() >= 16) {
    const uint64_t sum = storage::fnv1a64(b.data(), b.size() - 8);
    std::memcpy(&b[b.size() - 8], &sum, 8);
  }
  return b;
}

}  // namespace focustune::fuzz
