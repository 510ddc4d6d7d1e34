#pragma once
// CPU reference of one AdamW step (train/adamw_options.h has the update rule) in double
// precision, for the tests of shaders/adamw.comp.
#include <cstdint>
#include <vector>

#include "train/adamw_options.h"

namespace focustune::cpu_reference {

// One step; `t` is the 1-based step count. All vectors have the size of `p`.
void adamw_step(std::vector<double>& p, std::vector<double>& m, std::vector<double>& v, const std::vector<double>& g,
                uint64_t t, const train::AdamWOptions& o);

}  // namespace focustune::cpu_reference
