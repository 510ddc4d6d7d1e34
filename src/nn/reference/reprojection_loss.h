#pragma once
// Double-precision reference of ACE's training loss for one instance (DESIGN.md section 2), with
// its gradient with respect to the predicted scene coordinate.
//   c = R x + t;  p = K c with p_z clamped to >= 0.1;  u = p_xy / p_z;  e = |u - target|_1
//   valid (c_z >= 0.1, c_z <= 1000, e <= 1000):  w tanh(e / w)
//   invalid:                                     |c - 10 K^-1 [target, 1]|_1
// The batch loss is the sum over instances divided by the batch size.
#include <Eigen/Core>

namespace focustune::nn::ref {

struct LossConstants {
  double depth_min = 0.1, depth_max = 1000.0;  // metres
  double max_error = 1000.0;                    // px: above it a prediction counts as invalid
  double depth_target = 10.0;                   // metres: where invalid predictions are pulled
};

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
                            const LossConstants& k = {});

}  // namespace focustune::nn::ref
