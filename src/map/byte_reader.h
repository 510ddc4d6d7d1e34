#pragma once
// Bounds-checked reading of a map file's little-endian fields: every read names the file and the
// byte where the data ran out or went wrong (Error(Format)), so a damaged map never reads past
// its section or allocates what it does not hold.
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

#include "common/error.h"

namespace focustune::map {

class ByteReader {
 public:
  ByteReader(const std::string& bytes, size_t begin, size_t end, std::string name)
      : b_(bytes), pos_(begin), end_(end), name_(std::move(name)) {}
  uint32_t u32() { return get<uint32_t>(); }
  uint64_t u64() { return get<uint64_t>(); }
  double f64() { return get<double>(); }
  // A count of records that each take at least `min_bytes`: refused when the rest of the section
  // cannot hold that many, so a damaged count never sizes an allocation.
  uint32_t count(size_t min_bytes, const char* what) {
    const uint32_t n = u32();
    if (size_t(n) > (end_ - pos_) / min_bytes) bad("the section is too short for " + std::to_string(n) + " " + what);
    return n;
  }
  std::string str() {
    const uint32_t n = u32();
    need(n, "a string");
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  const char* take(size_t n, const char* what) {
    need(n, what);
    const char* p = b_.data() + pos_;
    pos_ += n;
    return p;
  }
  size_t pos() const { return pos_; }
  bool done() const { return pos_ >= end_; }
  [[noreturn]] void bad(const std::string& what) const {
    fail(ErrorCode::Format, name_ + ": byte " + std::to_string(pos_) + ": " + what);
  }

 private:
  template <class T>
  T get() {
    need(sizeof(T), "a number");
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void need(size_t n, const char* what) const {
    if (n > end_ - pos_) bad(std::string("truncated while reading ") + what);
  }
  const std::string& b_;
  size_t pos_, end_;
  std::string name_;
};

}  // namespace focustune::map
