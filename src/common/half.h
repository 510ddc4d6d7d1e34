#pragma once
// IEEE 754 binary16 <-> binary32 on the host (round to nearest even): fp16 buffers are uploaded,
// downloaded and stored in files (maps, ONNX and PyTorch weights) through these two.
#include <cstdint>

namespace focustune {

uint16_t float_to_half(float f);
float half_to_float(uint16_t h);

}  // namespace focustune
