#pragma once
// What a user asks for as activation storage (--precision), and what it becomes on a device: fp16
// halves memory traffic where the device has 16-bit storage buffers, fp32 is exact to ~1e-6.
// Arithmetic is fp32 either way.
#include <string>
#include <utility>
#include <vector>

#include "gpu/context.h"
#include "nn/dtype.h"

namespace focustune::nn {

enum class Precision { Fp32, Fp16, Auto };  // Auto: fp16 where the device has 16-bit storage

// "fp32", "fp16", "auto", each with its value: the words --precision takes, and its help.
const std::vector<std::pair<std::string, Precision>>& precision_words();
const char* precision_help();

// The storage type on this device: Error(Unsupported) for Fp16 without 16-bit storage buffers.
DType storage_type(Precision precision, const gpu::Context& ctx);

}  // namespace focustune::nn
