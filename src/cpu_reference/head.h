#pragma once
// Double-precision CPU forward and backward of the ACE head (head/head_spec.h): the reference the
// GPU head kernels are tested against, and itself checked against finite differences and
// against PyTorch running ACE's own head file.
#include <vector>

#include "head/head_spec.h"

namespace focustune::cpu_reference {

// Everything backward needs; rows are instances (batch x channels, row-major).
struct HeadActivations {
  size_t batch = 0;
  std::vector<std::vector<double>> inputs;  // per layer (head.layers order): what it read
  std::vector<std::vector<double>> outputs; // per layer: after its ReLU (if any)
  std::vector<double> raw;                  // batch x spec.outputs(): fc3's output
  std::vector<double> scene;                // batch x 3: dehomogenised, plus the mean
};

// x: batch x spec.input_channels() values (descriptors, or the tail's patches).
HeadActivations head_forward(const head::HeadParams& head, const std::vector<float>& x, size_t batch);

struct HeadGradients {
  std::vector<std::vector<double>> weight, bias;  // head.layers order and shapes
  std::vector<double> input;                      // batch x spec.input_channels()
};

// Gradients of a loss with d loss / d scene = grad_scene (batch x 3).
HeadGradients head_backward(const head::HeadParams& head, const HeadActivations& acts,
                            const std::vector<double>& grad_scene);

}  // namespace focustune::cpu_reference
