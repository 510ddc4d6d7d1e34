#pragma once
// CPU reference of ACE's training loss for one instance (train/loss_constants.h has the formula)
// in double precision, with its gradient with respect to the predicted scene coordinate: the
// oracle of shaders/head_loss.comp.
#include <Eigen/Core>

#include "train/loss_constants.h"

namespace focustune::cpu_reference {

struct LossInstance {
  Eigen::Matrix3d rotation;     // camera from world
  Eigen::Vector3d translation;  // camera from world
  Eigen::Matrix3d K;
  Eigen::Vector2d target;       // pixel centre of the cell in the (augmented) image
};

struct LossValue {
  double loss = 0;
  bool valid = false;
  double error = 0;  // e, the L1 reprojection error in px (before the validity test)
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();  // d loss / d scene coordinate
};

LossValue reprojection_loss(const Eigen::Vector3d& scene, const LossInstance& in, double width,
                            const train::LossConstants& k = {});

}  // namespace focustune::cpu_reference
