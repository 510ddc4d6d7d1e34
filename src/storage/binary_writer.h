#pragma once
// Little-endian binary output for focustune's own file formats (the map, the training
// checkpoint): numbers and length-prefixed strings appended to one byte string, which the caller
// writes atomically (storage/atomic_file.h), and the FNV-1a checksum those formats end with.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace focustune::storage {

// 64-bit FNV-1a; `h` continues an earlier hash, so several pieces hash as one.
uint64_t fnv1a64(const void* data, size_t bytes, uint64_t h = 0xcbf29ce484222325ull);

class ByteWriter {
 public:
  void u32(uint32_t v) { raw(&v, 4); }
  void u64(uint64_t v) { raw(&v, 8); }
  void f64(double v) { raw(&v, 8); }
  void str(const std::string& s) {  // u32 length, then the bytes
    u32(uint32_t(s.size()));
    out_ += s;
  }
  template <class T>
  void array(const std::vector<T>& v) {  // u64 count, then the values
    u64(v.size());
    raw(v.data(), v.size() * sizeof(T));
  }
  void raw(const void* p, size_t n) { out_.append(static_cast<const char*>(p), n); }
  // Appends the FNV-1a checksum of everything written so far (the formats' last 8 bytes).
  void checksum() { u64(fnv1a64(out_.data(), out_.size())); }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

}  // namespace focustune::storage
