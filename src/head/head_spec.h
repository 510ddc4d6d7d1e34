#pragma once
// The ACE scene-coordinate head (docs/defaults.md#head): 1x1 convolutions over the backbone's
// descriptors, i.e. an MLP applied to every feature cell. Its layers carry ACE's state_dict
// names, so maps and ACE's own head files describe the same thing.
//
//   [tail, when tail_inputs > 0: the backbone's last two layers, tuned per scene with the head
//    (`map --tune-backbone`); the input is then the 3x3 patch of the layer before them, P values]
//   input = tail.1(relu(tail.0(patch)))                (tail.0: P -> C, tail.1: C -> C, both affine)
//   res = input                                        (C channels)
//   x = relu(res3_conv3(relu(res3_conv2(relu(res3_conv1(res))))))
//   res = head_skip(res) + x                           (head_skip: identity when C == width)
//   per block b: x = relu(bc2(relu(bc1(relu(bc0(res)))))); res = res + x
//   o = fc3(relu(fc2(relu(fc1(res)))))                 (4 outputs: homogeneous, else 3)
//   h = min(softplus(o3; beta) + 1 / max_scale, 1 / min_scale),  beta = ln 2 / (1 - 1 / max_scale)
//   scene coordinate = o[0:3] / h + mean
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace focustune::head {

struct HeadSpec {
  uint32_t in_channels = 64;  // the backbone's descriptor size
  // 0: the head reads the descriptors. Otherwise the head starts with the backbone's tail
  // (tail.0, tail.1) and reads what the tail reads: tail_inputs values per cell (XFeat: fusion.0's
  // 3x3 patch, 576).
  uint32_t tail_inputs = 0;
  uint32_t width = 512;
  uint32_t blocks = 1;        // ACE's num_head_blocks
  bool homogeneous = true;
  double max_scale = 4.0, min_scale = 0.01;
  double beta_override = 0;  // > 0: use this softplus beta (ACE's files store it, rounded to fp16)

  uint32_t outputs() const { return homogeneous ? 4 : 3; }
  bool has_skip_projection() const { return in_channels != width; }
  bool has_tail() const { return tail_inputs > 0; }
  uint32_t tail_layers() const { return has_tail() ? 2 : 0; }
  // What one instance of the head's input holds: the descriptor, or the tail's patch.
  uint32_t input_channels() const { return has_tail() ? tail_inputs : in_channels; }
  double beta() const;  // ln 2 / (1 - 1 / max_scale), so that softplus(0) + 1/max_scale == 1
};

// One 1x1 convolution: weight [out][in] row-major, bias [out].
struct Layer {
  std::string name;  // "res3_conv1", "head_skip", "0c0", "fc3", ...
  uint32_t in = 0, out = 0;
  bool relu = true;
  std::vector<float> weight, bias;
};

struct HeadParams {
  HeadSpec spec;
  std::vector<Layer> layers;     // head_layer_order(): the order forward() runs them
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  // added to every scene coordinate

  const Layer& layer(const std::string& name) const;  // Error(InvalidArgument) if unknown
  Layer& layer(const std::string& name);
  size_t parameter_count() const;
};

// Names and shapes in forward order: tail.0-1 (with a tail), head_skip (if projecting),
// res3_conv1-3, <b>c0-2, fc1-3.
std::vector<Layer> head_layer_shapes(const HeadSpec& spec);

// Weights and biases of all those layers: what a head of this spec holds, before any is allocated.
uint64_t parameter_count(const HeadSpec& spec);

// PyTorch's default initialisation of a conv layer, as ACE uses it: weights and biases
// U(-1/sqrt(fan_in), 1/sqrt(fan_in)); deterministic given the seed (counter-based, per layer).
// Tail layers get the same draw; mapping overwrites them with the backbone's weights
// (set_tail()), tests keep it.
HeadParams init_head(const HeadSpec& spec, uint64_t seed);

// Puts the backbone's own tail weights into a head with a tail: `first` [C x P] and `second`
// [C x C] row-major, with their biases. Error(InvalidArgument) when a size does not match.
void set_tail(HeadParams& head, const std::vector<float>& first, const std::vector<float>& first_bias,
              const std::vector<float>& second, const std::vector<float>& second_bias);

// The first layer holding a NaN or infinite weight or bias, or nullptr when every value is finite
// (a map cannot store such a head; a training that produced one diverged).
const Layer* first_non_finite_layer(const HeadParams& head);

}  // namespace focustune::head
