#pragma once
// Reference AdamW step (Loshchilov & Hutter; PyTorch's torch.optim.AdamW, the optimiser ACE uses):
//   p <- p (1 - lr wd);  m <- b1 m + (1 - b1) g;  v <- b2 v + (1 - b2) g^2
//   p <- p - lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
#include <cstdint>
#include <vector>

namespace focustune::nn::ref {

struct AdamWOptions {
  double lr = 1e-3;
  double beta1 = 0.9, beta2 = 0.999, eps = 1e-8, weight_decay = 0.01;
};

// One step; `t` is the 1-based step count. All vectors have the size of `p`.
void adamw_step(std::vector<double>& p, std::vector<double>& m, std::vector<double>& v, const std::vector<double>& g,
                uint64_t t, const AdamWOptions& o);

}  // namespace focustune::nn::ref
