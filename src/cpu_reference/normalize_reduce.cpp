#include "cpu_reference/normalize_reduce.h"

#include <cmath>

namespace focustune::cpu_reference {

std::vector<float> instance_norm(const std::vector<float>& x, uint32_t planes, uint32_t plane_size, double eps) {
  std::vector<float> y(x.size());
  for (uint32_t p = 0; p < planes; ++p) {
    const float* v = x.data() + size_t(p) * plane_size;
    double sum = 0;
    for (uint32_t i = 0; i < plane_size; ++i) sum += v[i];
    const double mean = sum / plane_size;
    double sq = 0;
    for (uint32_t i = 0; i < plane_size; ++i) sq += (v[i] - mean) * (v[i] - mean);
    const double inv_std = 1.0 / std::sqrt(sq / plane_size + eps);
    for (uint32_t i = 0; i < plane_size; ++i) y[size_t(p) * plane_size + i] = float((v[i] - mean) * inv_std);
  }
  return y;
}

std::vector<double> row_sums(const std::vector<float>& x, uint32_t rows, uint32_t cols, double scale) {
  std::vector<double> s(rows, 0.0);
  for (uint32_t r = 0; r < rows; ++r) {
    for (uint32_t c = 0; c < cols; ++c) s[r] += x[size_t(r) * cols + c];
    s[r] *= scale;
  }
  return s;
}

std::vector<double> row_abs_sums(const std::vector<float>& x, uint32_t rows, uint32_t cols) {
  std::vector<double> s(rows, 0.0);
  for (uint32_t r = 0; r < rows; ++r)
    for (uint32_t c = 0; c < cols; ++c) s[r] += std::fabs(x[size_t(r) * cols + c]);
  return s;
}

}  // namespace focustune::cpu_reference
