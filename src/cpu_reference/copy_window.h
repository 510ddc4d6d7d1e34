#pragma once
// CPU reference of nn::copy_window.
#include <cstdint>
#include <vector>

namespace focustune::cpu_reference {

std::vector<float> copy_window(const std::vector<float>& in, uint32_t planes, uint32_t in_h, uint32_t in_w,
                               uint32_t out_h, uint32_t out_w, int32_t origin_y, int32_t origin_x);

}  // namespace focustune::cpu_reference
