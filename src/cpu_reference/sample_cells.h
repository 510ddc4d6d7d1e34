#pragma once
// CPU reference of the cell sampling (shaders/sample_cells.comp): the same shared 32-bit generator
// (common/random32.h), so the GPU must draw exactly these cells.
#include <cstdint>
#include <vector>

#include "mapping/sample_cells.h"

namespace focustune::cpu_reference {

// The cell indices sample_cells draws from `mask` (size `samples`, or 0 when no cell is allowed).
std::vector<uint32_t> sample_cells(const std::vector<uint32_t>& mask, uint32_t samples, const mapping::SamplingKey& key);

}  // namespace focustune::cpu_reference
