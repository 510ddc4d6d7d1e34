#include "train/schedule.h"

#include <algorithm>
#include <cmath>

namespace focustune::train {

namespace {
// From `start` at pct 0 to `end` at pct 1 along half a cosine.
double anneal_cos(double start, double end, double pct) { return end + (start - end) / 2.0 * (std::cos(M_PI * pct) + 1); }
}  // namespace

double one_cycle_lr(uint64_t step, uint64_t total, const OneCycle& c) {
  const double initial = c.max_lr / c.div_factor, final_lr = initial / c.final_div;
  // PyTorch's phase boundaries: warm-up ends at step pct_start * total - 1, annealing at total - 1.
  const double warm_end = c.pct_start * double(total) - 1, end = double(total) - 1;
  const double s = double(std::min<uint64_t>(step, total ? total - 1 : 0));
  if (s <= warm_end) return anneal_cos(initial, c.max_lr, warm_end > 0 ? s / warm_end : 1.0);
  return anneal_cos(c.max_lr, final_lr, end > warm_end ? (s - warm_end) / (end - warm_end) : 1.0);
}

double dyntanh_width(uint64_t iteration, uint64_t total, double soft_clamp, double soft_clamp_min) {
  const double t = total ? std::min(1.0, double(iteration) / double(total)) : 1.0;
  const double s = 1 - std::sqrt(1 - t * t);
  return (1 - s) * soft_clamp + soft_clamp_min;
}

}  // namespace focustune::train
