#pragma once
// CPU references for nn/ops/pool.h and nn/ops/resize.h (NCHW, planes = batch x channels).
#include <cstdint>
#include <vector>

namespace focustune::cpu_reference {

// k x k average at stride s, no padding; output (floor((h - k) / s) + 1) x (floor((w - k) / s) + 1).
std::vector<float> avg_pool2d(const std::vector<float>& x, uint32_t planes, uint32_t h, uint32_t w, uint32_t kernel,
                              uint32_t stride);

// Bilinear, align_corners = false (PyTorch): fp32 sample positions as PyTorch computes them, the
// blend in double.
std::vector<float> resize_bilinear(const std::vector<float>& x, uint32_t planes, uint32_t h, uint32_t w, uint32_t out_h,
                                   uint32_t out_w);

}  // namespace focustune::cpu_reference
