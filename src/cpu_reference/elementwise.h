#pragma once
// Plain C++ reference implementations (ncnn-style): one header per GPU op family in
// src/cpu_reference/, which the tests and `focustune selfcheck` compare the shaders against.
// Written for clarity, not speed: straightforward loops, double accumulation where a sum is long.
#include <cstdint>
#include <vector>

namespace focustune::cpu_reference {

std::vector<float> add(const std::vector<float>& a, const std::vector<float>& b, bool relu);

}  // namespace focustune::cpu_reference
