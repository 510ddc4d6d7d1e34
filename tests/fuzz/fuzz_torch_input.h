#pragma once
// How fuzz_torch turns an input into a .pt file (shared with tests/test_fuzz_regressions.cpp):
// the first byte picks what the rest is. Even: the whole .pt file as is (the zip layer). Odd:
// only data.pkl, stored in a valid archive next to storages "0".."3" of 64, 128, 256 and 512
// bytes, so that mutations reach the unpickler instead of failing libzip's CRC check.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "fuzz_input.h"
#include "torch_pt_writer.h"

namespace focustune::fuzz {

// The path of the .pt file, or "" for an empty input.
inline std::string torch_input_to_file(const uint8_t* data, size_t size) {
  if (size == 0) return {};
  if ((data[0] & 1) == 0) return write_scratch("raw.pt", data + 1, size - 1);
  const std::string path = scratch_dir() + "/wrapped.pt";
  std::map<std::string, std::string> storages;
  for (int k = 0; k < 4; ++k) storages[std::to_string(k)] = std::string(size_t(64) << k, char(0x3c));
  test::write_pt_archive(path, "archive", std::string(reinterpret_cast<const char*>(data + 1), size - 1), storages);
  return path;
}

}  // namespace focustune::fuzz
