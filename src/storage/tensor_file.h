#pragma once
// A tensor as read from a weights file (ONNX initialiser, PyTorch state_dict entry): values widened
// to float in C order, whatever the file stored. The stored type is kept so callers can tell an
// fp16 head from an fp32 one, and integer values are kept exactly beside their float copies.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "common/error.h"

namespace focustune::storage {

enum class StoredType { F32, F16, BF16, F64, I64, I32, Other };

inline const char* stored_type_name(StoredType t) {
  switch (t) {
    case StoredType::F32: return "float32";
    case StoredType::F16: return "float16";
    case StoredType::BF16: return "bfloat16";
    case StoredType::F64: return "float64";
    case StoredType::I64: return "int64";
    case StoredType::I32: return "int32";
    case StoredType::Other: return "unsupported type";
  }
  return "unknown";
}

inline bool is_integer_type(StoredType t) { return t == StoredType::I64 || t == StoredType::I32; }

inline std::string shape_string(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

// The element count of `shape`; a negative dimension or an overflow is a malformed file, reported
// as "<what>: ...".
inline int64_t checked_numel(const std::vector<int64_t>& shape, const std::string& what) {
  int64_t n = 1;
  for (int64_t d : shape) {
    if (d < 0) fail(ErrorCode::Format, what + ": negative dimension in shape " + shape_string(shape));
    if (d != 0 && n > std::numeric_limits<int64_t>::max() / d)
      fail(ErrorCode::Format, what + ": shape " + shape_string(shape) + " overflows the element count");
    n *= d;
  }
  return n;
}

struct TensorFile {
  std::string name;
  std::vector<int64_t> shape;      // empty for a scalar
  std::vector<float> data;         // C order; empty when dtype is Other
  std::vector<int64_t> int_data;   // the exact values when dtype is an integer type, else empty
  StoredType dtype = StoredType::F32;

  int64_t numel() const {
    int64_t n = 1;
    for (int64_t d : shape) n *= d;
    return n;
  }
  std::string shape_str() const { return shape_string(shape); }
};

}  // namespace focustune::storage
