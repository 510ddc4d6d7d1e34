#pragma once
// NumPy .npy files for float32 arrays (descriptor dumps, debug outputs that Python compares):
// format version 1.0, '<f4', C order, the header exactly as numpy.save (1.24) writes it.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace focustune::storage {

// The magic, version, header length and the padded header dict that precede the data.
std::string npy_header(const std::vector<int64_t>& shape);

// Writes atomically (storage/atomic_file.h). Error(InvalidArgument) if `count` is not the product of
// `shape`; Error(Io) naming `path` if it cannot be written, leaving an existing file untouched.
void write_npy(const std::string& path, const std::vector<int64_t>& shape, const float* data, size_t count);
void write_npy(const std::string& path, const std::vector<int64_t>& shape, const std::vector<float>& data);

struct NpyArray {
  std::vector<int64_t> shape;
  std::vector<float> data;  // C order
};

// Reads what write_npy writes (and numpy.save of a C-order float32 array, versions 1-3);
// Error(Io) / Error(Format) naming the file otherwise.
NpyArray read_npy(const std::string& path);

}  // namespace focustune::storage
