#pragma once
// The schedules of ACE's training loop (docs/defaults.md#optimiser, #loss), as functions of the
// iteration.
#include <cstdint>

namespace focustune::train {

struct OneCycle {
  double max_lr = 0.005;     // ACE's peak; the mapping options take their default from here
  double pct_start = 0.3;    // share of the steps spent warming up
  double div_factor = 25;    // initial lr = max_lr / div_factor
  double final_div = 1e4;    // final lr = initial lr / final_div
};

// The learning rate of step `step` (0-based) of `total`, as PyTorch's OneCycleLR (cosine
// annealing, two phases) gives it: max/25 at step 0, max at step pct_start * total - 1, then down
// to max/25/1e4 at the last step.
double one_cycle_lr(uint64_t step, uint64_t total, const OneCycle& c = {});

// Width w of the dyntanh reprojection loss w tanh(e / w): the circle schedule
// s = 1 - sqrt(1 - (i / N)^2), w = (1 - s) * soft_clamp + soft_clamp_min (50 -> 1).
double dyntanh_width(uint64_t iteration, uint64_t total, double soft_clamp = 50, double soft_clamp_min = 1);

}  // namespace focustune::train
