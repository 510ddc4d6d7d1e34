#pragma once
// Numeric helpers shared by the self-check and the tests: deterministic random data and the
// error measures every kernel comparison is stated in.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace focustune {

// Uniform values in [lo, hi), deterministic per seed.
std::vector<float> random_vector(size_t n, uint32_t seed, float lo = -1.0f, float hi = 1.0f);
// Rounds every value through fp16, so references see exactly what an fp16 buffer holds.
std::vector<float> round_to_half(std::vector<float> v);
// max |got - want| / max(|want|, floor): relative error with an absolute floor near zero.
// A size mismatch or a NaN gives infinity.
double max_relative_error(const std::vector<float>& got, const std::vector<float>& want, double floor = 1.0);
double max_abs_error(const std::vector<float>& got, const std::vector<float>& want);
// max |got - want| relative to max |want|: for maps compared as a whole (descriptors, scene
// coordinates), where an error is measured against the map's scale, not one near-zero entry.
double max_error_relative_to_scale(const std::vector<float>& got, const std::vector<float>& want);

}  // namespace focustune
