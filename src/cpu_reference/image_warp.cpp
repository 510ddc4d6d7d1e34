#include "cpu_reference/image_warp.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace focustune::cpu_reference {

// Mirrors the sample position about the edge pixels' centres (numpy's "reflect"); taps outside
// the image are then dropped, as PIL and PyTorch do.
static double reflect_coord(double u, int n) {
  if (n == 1) return 0;
  const double period = 2.0 * (n - 1);
  u = std::fmod(std::abs(u), period);
  return u > n - 1 ? period - u : u;
}

WarpResult warp_to_gray(const image::RgbaImage& img, const image::WarpPlan& p, const image::GrayConversion& conv) {
  auto gray_at = [&](int x, int y) {
    const uint32_t v = img.pixels[size_t(y) * img.width + x];
    const double r = (v & 0xff) / 255.0, g = ((v >> 8) & 0xff) / 255.0, b = ((v >> 16) & 0xff) / 255.0;
    return conv.mode == image::GrayMode::Luma ? 0.299 * r + 0.587 * g + 0.114 * b : (r + g + b) / 3.0;
  };
  const double pivot = std::clamp(img.mean_gray * p.brightness, 0.0, 1.0);
  WarpResult out;
  out.gray.resize(size_t(p.width) * p.height);
  out.mask.resize(out.gray.size());
  for (uint32_t oy = 0; oy < p.height; ++oy)
    for (uint32_t ox = 0; ox < p.width; ++ox) {
      const Eigen::Vector2d s = p.inverse_linear * Eigen::Vector2d(ox + 0.5, oy + 0.5) + p.inverse_offset;
      const bool inside = s.x() >= 0 && s.y() >= 0 && s.x() <= img.width && s.y() <= img.height;
      const double ux = reflect_coord(s.x() - 0.5, int(img.width)), uy = reflect_coord(s.y() - 0.5, int(img.height));
      const double r = p.filter_radius;
      double sum = 0, wsum = 0;
      for (int y = std::max(int(std::ceil(uy - r)), 0); y <= std::min(int(std::floor(uy + r)), int(img.height) - 1); ++y)
        for (int x = std::max(int(std::ceil(ux - r)), 0); x <= std::min(int(std::floor(ux + r)), int(img.width) - 1); ++x) {
          const double w = std::max(0.0, 1 - std::abs(y - uy) / r) * std::max(0.0, 1 - std::abs(x - ux) / r);
          if (w == 0) continue;
          sum += w * gray_at(x, y);
          wsum += w;
        }
      double g = wsum > 0 ? sum / wsum : 0;
      g = std::clamp(g * p.brightness, 0.0, 1.0);
      g = std::clamp((g - pivot) * p.contrast + pivot, 0.0, 1.0);
      const size_t i = size_t(oy) * p.width + ox;
      out.gray[i] = float((g - conv.offset) * conv.scale);
      out.mask[i] = inside ? 1.0f : 0.0f;
    }
  return out;
}

}  // namespace focustune::cpu_reference
