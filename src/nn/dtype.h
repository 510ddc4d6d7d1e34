#pragma once
// Storage element types of GPU tensors. Arithmetic is always fp32; fp16 is a storage format.
#include <cstddef>
#include <cstdint>

namespace focustune::nn {

enum class DType { F32, F16 };

inline size_t dtype_bytes(DType t) { return t == DType::F16 ? 2 : 4; }
inline const char* dtype_suffix(DType t) { return t == DType::F16 ? "f16" : "f32"; }

}  // namespace focustune::nn
