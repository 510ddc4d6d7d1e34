#include "cpu_reference/patches.h"

#include <cstddef>

namespace focustune::cpu_reference {

std::vector<float> patches(const std::vector<float>& in, uint32_t channels, uint32_t in_h, uint32_t in_w,
                           uint32_t out_h, uint32_t out_w, uint32_t kernel) {
  const int r = int(kernel / 2);
  std::vector<float> out(size_t(channels) * kernel * kernel * out_h * out_w, 0.0f);
  size_t o = 0;
  for (uint32_t c = 0; c < channels; ++c)
    for (uint32_t ky = 0; ky < kernel; ++ky)
      for (uint32_t kx = 0; kx < kernel; ++kx)
        for (uint32_t y = 0; y < out_h; ++y)
          for (uint32_t x = 0; x < out_w; ++x, ++o) {
            const int sy = int(y + ky) - r, sx = int(x + kx) - r;
            if (sy >= 0 && sy < int(in_h) && sx >= 0 && sx < int(in_w))
              out[o] = in[(size_t(c) * in_h + sy) * in_w + sx];
          }
  return out;
}

}  // namespace focustune::cpu_reference
