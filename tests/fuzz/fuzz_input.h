#pragma once
// Shared by the fuzz targets and tests/test_fuzz_regressions.cpp (header-only so that the gtest
// build needs nothing from this folder): readers that take a path get the input through a file
// in a per-process scratch folder (tmpfs when there is one), and multi-file formats (a COLMAP
// model) split one input into parts at a separator line.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace focustune::fuzz {

// A folder of its own for this process, created on first use (under /dev/shm or /tmp).
inline const std::string& scratch_dir() {
  static const std::string dir = [] {
    namespace fs = std::filesystem;
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    const fs::path d = base / ("focustune-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d.string();
  }();
  return dir;
}

// Writes `size` bytes to scratch_dir()/name and returns that path.
inline std::string write_scratch(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = scratch_dir() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("fuzz: cannot write " + path);
  const bool ok = size == 0 || std::fwrite(data, 1, size, f) == size;
  std::fclose(f);
  if (!ok) throw std::runtime_error("fuzz: short write to " + path);
  return path;
}

inline std::string write_scratch(const std::string& name, const std::string& bytes) {
  return write_scratch(name, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

// The separator between the parts of a multi-file input: a line of its own that no COLMAP text
// writes and that binary files are unlikely to hold by accident.
inline const std::string kPartSeparator = "\n@@FUZZ-NEXT-FILE@@\n";

// `data` cut at every kPartSeparator into exactly `parts` pieces (missing ones empty, extra
// separators left in the last piece).
inline std::vector<std::string> split_parts(const uint8_t* data, size_t size, size_t parts) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> out;
  size_t pos = 0;
  while (out.size() + 1 < parts) {
    const size_t at = all.find(kPartSeparator, pos);
    if (at == std::string::npos) break;
    out.push_back(all.substr(pos, at - pos));
    pos = at + kPartSeparator.size();
  }
  out.push_back(all.substr(std::min(pos, all.size())));
  out.resize(parts);
  return out;
}

inline std::string join_parts(const std::vector<std::string>& parts) {
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? kPartSeparator : "") + parts[i];
  return out;
}

}  // namespace focustune::fuzz
