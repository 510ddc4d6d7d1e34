#include "cpu_reference/conv2d.h"

#include <algorithm>

#include "common/error.h"

namespace focustune::cpu_reference {

namespace {
uint32_t out_size(uint32_t in, uint32_t k, uint32_t s, uint32_t p) {
  const int64_t padded = int64_t(in) + 2 * int64_t(p);
  return (s == 0 || padded < k) ? 0 : static_cast<uint32_t>((padded - k) / s + 1);
}
}  // namespace

uint32_t Conv2dShape::out_height() const { return out_size(height, kernel_h, stride_h, pad_h); }
uint32_t Conv2dShape::out_width() const { return out_size(width, kernel_w, stride_w, pad_w); }

std::vector<float> conv2d(const Conv2dShape& s, const std::vector<float>& x, const std::vector<float>& w,
                          const std::vector<float>& bias, bool relu) {
  const size_t ho = s.out_height(), wo = s.out_width();
  const size_t cin = s.in_channels, cout = s.out_channels, h = s.height, wd = s.width;
  const size_t kh = s.kernel_h, kw = s.kernel_w;
  if (x.size() != s.batch * cin * h * wd || w.size() != cout * cin * kh * kw || (!bias.empty() && bias.size() != cout))
    fail(ErrorCode::InvalidArgument, "cpu_reference::conv2d: tensor sizes do not match the shape");
  std::vector<float> y(s.batch * cout * ho * wo);
  for (size_t n = 0; n < s.batch; ++n)
    for (size_t co = 0; co < cout; ++co)
      for (size_t oy = 0; oy < ho; ++oy)
        for (size_t ox = 0; ox < wo; ++ox) {
          double acc = bias.empty() ? 0.0 : bias[co];
          for (size_t ci = 0; ci < cin; ++ci)
            for (size_t ky = 0; ky < kh; ++ky) {
              const int64_t iy = int64_t(oy * s.stride_h + ky) - s.pad_h;
              if (iy < 0 || iy >= int64_t(h)) continue;
              for (size_t kx = 0; kx < kw; ++kx) {
                const int64_t ix = int64_t(ox * s.stride_w + kx) - s.pad_w;
                if (ix < 0 || ix >= int64_t(wd)) continue;
                acc += double(x[((n * cin + ci) * h + iy) * wd + ix]) * w[((co * cin + ci) * kh + ky) * kw + kx];
              }
            }
          const float v = static_cast<float>(acc);
          y[((n * cout + co) * ho + oy) * wo + ox] = relu ? std::max(v, 0.0f) : v;
        }
  return y;
}

}  // namespace focustune::cpu_reference
