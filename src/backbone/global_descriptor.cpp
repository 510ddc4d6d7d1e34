#include "backbone/global_descriptor.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "nn/tensor_io.h"

namespace focustune::backbone {

std::vector<float> global_descriptor(const std::vector<float>& f, uint32_t channels, uint32_t cells,
                                     const std::vector<uint8_t>& valid) {
  if (f.size() != size_t(channels) * cells || (!valid.empty() && valid.size() != cells))
    fail(ErrorCode::Internal, "global_descriptor: " + std::to_string(f.size()) + " values for " +
                                  std::to_string(channels) + " x " + std::to_string(cells));
  std::vector<double> sum(channels, 0.0), sum_sq(channels, 0.0);
  uint64_t used = 0;
  for (size_t i = 0; i < cells; ++i) {
    if (!valid.empty() && !valid[i]) continue;
    double sq = 0;
    for (uint32_t c = 0; c < channels; ++c) sq += double(f[c * size_t(cells) + i]) * f[c * size_t(cells) + i];
    if (!(sq > 0) || !std::isfinite(sq)) continue;
    const double inv = 1.0 / std::sqrt(sq);
    for (uint32_t c = 0; c < channels; ++c) {
      const double v = f[c * size_t(cells) + i] * inv;
      sum[c] += v;
      sum_sq[c] += v * v;
    }
    ++used;
  }
  std::vector<float> out(2 * size_t(channels), 0.0f);
  if (used == 0) return out;
  std::vector<double> d(2 * size_t(channels));
  double norm = 0;
  for (uint32_t c = 0; c < channels; ++c) {
    const double mean = sum[c] / double(used);
    d[c] = mean;
    d[channels + c] = std::sqrt(std::max(0.0, sum_sq[c] / double(used) - mean * mean));
  }
  for (double v : d) norm += v * v;
  if (!(norm > 0)) return out;
  const double inv = 1.0 / std::sqrt(norm);
  for (size_t k = 0; k < d.size(); ++k) out[k] = float(d[k] * inv);
  return out;
}

std::vector<float> download_global_descriptor(gpu::Context& ctx, const gpu::Buffer& features, nn::DType type,
                                              uint32_t channels, uint32_t cells, const std::vector<uint8_t>& valid) {
  return global_descriptor(nn::download_floats(ctx, features, size_t(channels) * cells, type), channels, cells, valid);
}

}  // namespace focustune::backbone
