#pragma once
// ACE's reprojection loss for one training instance (shaders/head_loss.comp), with camera-from-
// world [R | t], intrinsics K and the cell's target pixel:
//   c = R x + t;  p = K c with p_z clamped to >= depth_min;  u = p_xy / p_z;  e = |u - target|_1
//   valid (depth_min <= c_z <= depth_max, e <= max_error):  w tanh(e / w), w the dyntanh width
//   invalid:  |c - depth_target K^-1 [target, 1]|_1, pulling the prediction in front of the camera
// The batch loss is the sum over instances divided by the batch size.
namespace focustune::train {

struct LossConstants {
  double depth_min = 0.1, depth_max = 1000.0;  // metres
  double max_error = 1000.0;                    // px: above it a prediction counts as invalid
  double depth_target = 10.0;                   // metres: where invalid predictions are pulled
};

}  // namespace focustune::train
