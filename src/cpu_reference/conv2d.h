#pragma once
// CPU reference of nn::conv2d (src/nn/ops/conv2d.h): direct loops, double accumulation.
#include <cstdint>
#include <vector>

namespace focustune::cpu_reference {

struct Conv2dShape {
  uint32_t batch = 1, in_channels = 0, height = 0, width = 0, out_channels = 0;
  uint32_t kernel_h = 3, kernel_w = 3, stride_h = 1, stride_w = 1, pad_h = 1, pad_w = 1;

  uint32_t out_height() const;
  uint32_t out_width() const;
};

// x: [batch][in_channels][height][width]; w: [out_channels][in_channels][kernel_h][kernel_w];
// bias: out_channels values, or empty for none. Returns [batch][out_channels][out_h][out_w].
std::vector<float> conv2d(const Conv2dShape& shape, const std::vector<float>& x, const std::vector<float>& w,
                          const std::vector<float>& bias, bool relu);

}  // namespace focustune::cpu_reference
