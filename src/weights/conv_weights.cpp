#include "weights/conv_weights.h"

#include "common/error.h"

namespace focustune::weights {

const ConvLayer& XFeatWeights::layer(const std::string& name) const {
  for (const auto& l : layers)
    if (l.name == name) return l;
  fail(ErrorCode::InvalidArgument, "XFeat has no layer named '" + name + "'");
}

int64_t XFeatWeights::parameter_count() const {
  int64_t n = 0;
  for (const auto& l : layers) n += l.weight.numel() + l.bias.numel();
  return n;
}

}  // namespace focustune::weights
