#include "cpu_reference/pool_resize.h"

#include <algorithm>

namespace focustune::cpu_reference {

std::vector<float> avg_pool2d(const std::vector<float>& x, uint32_t planes, uint32_t h, uint32_t w, uint32_t kernel,
                              uint32_t stride) {
  const uint32_t oh = (h - kernel) / stride + 1, ow = (w - kernel) / stride + 1;
  std::vector<float> y(size_t(planes) * oh * ow);
  for (uint32_t p = 0; p < planes; ++p)
    for (uint32_t oy = 0; oy < oh; ++oy)
      for (uint32_t ox = 0; ox < ow; ++ox) {
        double sum = 0;
        for (uint32_t ky = 0; ky < kernel; ++ky)
          for (uint32_t kx = 0; kx < kernel; ++kx) sum += x[(size_t(p) * h + oy * stride + ky) * w + ox * stride + kx];
        y[(size_t(p) * oh + oy) * ow + ox] = float(sum / (double(kernel) * kernel));
      }
  return y;
}

namespace {
// Source taps and the weight of the upper one for output index `o` of `out` along an axis of `in`.
// The sample position is computed in fp32 exactly as PyTorch does for fp32 tensors (a double
// position would differ by up to 2^-14 at x = 640, far above the blend's rounding).
struct Taps {
  uint32_t i0, i1;
  double weight1;
};
Taps taps(uint32_t o, uint32_t in, uint32_t out) {
  const float scale = float(in) / float(out);
  const float src = std::max(scale * (float(o) + 0.5f) - 0.5f, 0.0f);
  const uint32_t i0 = std::min(uint32_t(src), in - 1);
  return {i0, std::min(i0 + 1, in - 1), double(src - float(i0))};
}
}  // namespace

std::vector<float> resize_bilinear(const std::vector<float>& x, uint32_t planes, uint32_t h, uint32_t w, uint32_t out_h,
                                   uint32_t out_w) {
  std::vector<float> y(size_t(planes) * out_h * out_w);
  for (uint32_t p = 0; p < planes; ++p) {
    const float* src = x.data() + size_t(p) * h * w;
    for (uint32_t oy = 0; oy < out_h; ++oy) {
      const Taps ty = taps(oy, h, out_h);
      for (uint32_t ox = 0; ox < out_w; ++ox) {
        const Taps tx = taps(ox, w, out_w);
        const auto at = [&](uint32_t yy, uint32_t xx) { return double(src[size_t(yy) * w + xx]); };
        const double top = (1 - tx.weight1) * at(ty.i0, tx.i0) + tx.weight1 * at(ty.i0, tx.i1);
        const double bottom = (1 - tx.weight1) * at(ty.i1, tx.i0) + tx.weight1 * at(ty.i1, tx.i1);
        y[(size_t(p) * out_h + oy) * out_w + ox] = float((1 - ty.weight1) * top + ty.weight1 * bottom);
      }
    }
  }
  return y;
}

}  // namespace focustune::cpu_reference
