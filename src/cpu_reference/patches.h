#pragma once
// CPU reference of nn::patches.
#include <cstdint>
#include <vector>

namespace focustune::cpu_reference {

std::vector<float> patches(const std::vector<float>& in, uint32_t channels, uint32_t in_h, uint32_t in_w,
                           uint32_t out_h, uint32_t out_w, uint32_t kernel);

}  // namespace focustune::cpu_reference
