#pragma once
// AdamW (Loshchilov & Hutter; PyTorch's torch.optim.AdamW, the optimiser ACE uses), as
// shaders/adamw.comp applies it to every parameter with the 1-based step count t:
//   p <- p (1 - lr wd);  m <- b1 m + (1 - b1) g;  v <- b2 v + (1 - b2) g^2
//   p <- p - lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
namespace focustune::train {

struct AdamWOptions {
  double lr = 1e-3;  // the trainer ignores it: the one-cycle schedule (schedule.h) sets the rate
  double beta1 = 0.9, beta2 = 0.999, eps = 1e-8, weight_decay = 0.01;
};

}  // namespace focustune::train
