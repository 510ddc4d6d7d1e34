#include "cpu_reference/copy_window.h"

#include <algorithm>

namespace focustune::cpu_reference {

std::vector<float> copy_window(const std::vector<float>& in, uint32_t planes, uint32_t in_h, uint32_t in_w,
                               uint32_t out_h, uint32_t out_w, int32_t origin_y, int32_t origin_x) {
  std::vector<float> out(size_t(planes) * out_h * out_w);
  for (uint32_t p = 0; p < planes; ++p)
    for (uint32_t y = 0; y < out_h; ++y)
      for (uint32_t x = 0; x < out_w; ++x) {
        const int sy = std::clamp(int(y) + origin_y, 0, int(in_h) - 1);
        const int sx = std::clamp(int(x) + origin_x, 0, int(in_w) - 1);
        out[(size_t(p) * out_h + y) * out_w + x] = in[(size_t(p) * in_h + sy) * in_w + sx];
      }
  return out;
}

}  // namespace focustune::cpu_reference
