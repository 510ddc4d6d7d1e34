#include "weights/architecture.h"

#include "common/error.h"
#include "common/word_list.h"

namespace focustune::weights {

const std::vector<std::string>& backbone_names() {
  static const std::vector<std::string> names = {"xfeat", "xfeat-multiscale", "ace"};
  return names;
}

bool is_xfeat(const std::string& name) { return name == "xfeat" || name == "xfeat-multiscale"; }

const std::vector<LayerSpec>& xfeat_layer_specs() {
  // Every layer has a bias (BatchNorm folded in) and pad = kernel / 2.
  static const std::vector<LayerSpec> specs = {
      //  name        in   out  k  stride relu
      {"block1.0",    1,   4,   3, 1,     true},
      {"block1.1",    4,   8,   3, 2,     true},
      {"block1.2",    8,   8,   3, 1,     true},
      {"block1.3",    8,   24,  3, 2,     true},
      {"skip1",       1,   24,  1, 1,     false},  // after avgpool 4x4 stride 4 of the normalised image
      {"block2.0",    24,  24,  3, 1,     true},   // on block1 + skip1
      {"block2.1",    24,  24,  3, 1,     true},
      {"block3.0",    24,  64,  3, 2,     true},
      {"block3.1",    64,  64,  3, 1,     true},
      {"block3.2",    64,  64,  1, 1,     true},   // -> x3, 1/8
      {"block4.0",    64,  64,  3, 2,     true},
      {"block4.1",    64,  64,  3, 1,     true},
      {"block4.2",    64,  64,  3, 1,     true},   // -> x4, 1/16
      {"block5.0",    64,  128, 3, 2,     true},
      {"block5.1",    128, 128, 3, 1,     true},
      {"block5.2",    128, 128, 3, 1,     true},
      {"block5.3",    128, 64,  1, 1,     true},   // -> x5, 1/32
      {"fusion.0",    64,  64,  3, 1,     true},   // on x3 + up(x4) + up(x5)
      {"fusion.1",    64,  64,  3, 1,     true},
      {"fusion.2",    64,  64,  1, 1,     false},  // -> the 64-d descriptors
  };
  return specs;
}

const std::vector<LayerSpec>& ace_encoder_layer_specs() {
  static const std::vector<LayerSpec> specs = {
      {"conv1", 1, 32, 3, 1, true},           {"conv2", 32, 64, 3, 2, true},
      {"conv3", 64, 128, 3, 2, true},         {"conv4", 128, 256, 3, 2, true},
      {"res1_conv1", 256, 256, 3, 1, true},   {"res1_conv2", 256, 256, 1, 1, true},
      {"res1_conv3", 256, 256, 3, 1, true},   {"res2_conv1", 256, 512, 3, 1, true},
      {"res2_conv2", 512, 512, 1, 1, true},   {"res2_conv3", 512, 512, 3, 1, true},
      {"res2_skip", 256, 512, 1, 1, false},
  };
  return specs;
}

const std::vector<LayerSpec>& layer_specs(const std::string& name) {
  if (is_xfeat(name)) return xfeat_layer_specs();
  if (name == "ace") return ace_encoder_layer_specs();
  fail(ErrorCode::InvalidArgument, "unknown backbone '" + name + "' (expected " + or_list(backbone_names()) + ")");
}

std::string describe_layer(int in, int out, int kernel, int stride, bool relu) {
  return "conv " + std::to_string(in) + "->" + std::to_string(out) + " " + std::to_string(kernel) + "x" +
         std::to_string(kernel) + " stride " + std::to_string(stride) + (relu ? " + relu" : "");
}

void check_architecture(const std::string& name, const BackboneWeights& w, const std::string& origin) {
  const std::vector<LayerSpec>& expected = layer_specs(name);
  if (w.layers.size() != expected.size())
    fail(ErrorCode::Format, origin + ": " + std::to_string(w.layers.size()) + " layers, the " + name + " backbone has " +
                                std::to_string(expected.size()));
  for (size_t i = 0; i < expected.size(); ++i) {
    const LayerSpec& e = expected[i];
    const ConvLayer& l = w.layers[i];
    const std::vector<int64_t> shape = {e.out_channels, e.in_channels, e.kernel, e.kernel};
    if (l.name != e.name || l.weight.shape != shape || l.bias.shape != std::vector<int64_t>{e.out_channels} ||
        l.stride != e.stride || l.pad != e.kernel / 2 || l.relu != e.relu)
      fail(ErrorCode::Format, origin + ": layer " + std::to_string(i) + " should be " + e.name + ", " +
                                  describe_layer(e.in_channels, e.out_channels, e.kernel, e.stride, e.relu) +
                                  "; found " + l.name + ", weight " + l.weight.shape_str() + " stride " +
                                  std::to_string(l.stride) + (l.relu ? " + relu" : ""));
  }
}

}  // namespace focustune::weights
