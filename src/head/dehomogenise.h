#pragma once
// The head's last step (head_spec.h): raw fc3 outputs -> scene coordinate, in double precision on
// the host. Localization turns every cell's downloaded outputs into world points with it; the
// training kernel (shaders/head_loss.comp) does the same in fp32 and is tested against it.
#include <Eigen/Core>

#include "head/head_spec.h"

namespace focustune::head {

// One raw output (spec.outputs() values): its scene coordinate and d scene / d raw (3 x 4; the
// fourth column is zero for a non-homogeneous head).
void dehomogenise(const HeadSpec& spec, const double* raw, const Eigen::Vector3d& mean, double scene[3],
                  double jacobian[3][4]);

}  // namespace focustune::head
