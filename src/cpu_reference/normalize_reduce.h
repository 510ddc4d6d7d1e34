#pragma once
// CPU references for nn/ops/normalize.h and nn/ops/reduce.h, accumulating in double.
#include <cstdint>
#include <vector>

namespace focustune::cpu_reference {

// (x - mean) / sqrt(var + eps) per plane of plane_size values, biased variance.
std::vector<float> instance_norm(const std::vector<float>& x, uint32_t planes, uint32_t plane_size, double eps);

// Sum of each of `rows` rows of `cols` values, times scale.
std::vector<double> row_sums(const std::vector<float>& x, uint32_t rows, uint32_t cols, double scale = 1.0);
// The same sums over |x|: the scale of the rounding error an fp32 sum may make.
std::vector<double> row_abs_sums(const std::vector<float>& x, uint32_t rows, uint32_t cols);

}  // namespace focustune::cpu_reference
