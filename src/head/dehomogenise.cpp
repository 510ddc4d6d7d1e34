#include "head/dehomogenise.h"

#include <cmath>

namespace focustune::head {

void dehomogenise(const HeadSpec& spec, const double* raw, const Eigen::Vector3d& mean, double scene[3],
                  double jac[3][4]) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) jac[r][c] = 0;
  if (!spec.homogeneous) {
    for (int r = 0; r < 3; ++r) {
      scene[r] = raw[r] + mean[r];
      jac[r][r] = 1;
    }
    return;
  }
  const double beta = spec.beta(), z = beta * raw[3];
  // softplus(o; beta) = log(1 + exp(beta o)) / beta, written to stay finite for large |o|.
  const double softplus = (z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z))) / beta;
  double h = softplus + 1.0 / spec.max_scale;
  const bool clamped = h > 1.0 / spec.min_scale;
  if (clamped) h = 1.0 / spec.min_scale;
  const double dh = clamped ? 0.0 : 1.0 / (1.0 + std::exp(-z));  // d softplus / d o = sigmoid(beta o)
  for (int r = 0; r < 3; ++r) {
    scene[r] = raw[r] / h + mean[r];
    jac[r][r] = 1.0 / h;
    jac[r][3] = -raw[r] / (h * h) * dh;
  }
}

}  // namespace focustune::head
