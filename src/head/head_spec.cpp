#include "head/head_spec.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/random.h"

namespace focustune::head {

double HeadSpec::beta() const {
  return beta_override > 0 ? beta_override : std::log(2.0) / (1.0 - 1.0 / max_scale);
}

const Layer& HeadParams::layer(const std::string& name) const {
  for (const Layer& l : layers)
    if (l.name == name) return l;
  fail(ErrorCode::InvalidArgument, "head: no layer named '" + name + "'");
}

Layer& HeadParams::layer(const std::string& name) {
  return const_cast<Layer&>(static_cast<const HeadParams&>(*this).layer(name));
}

size_t HeadParams::parameter_count() const {
  size_t n = 0;
  for (const Layer& l : layers) n += l.weight.size() + l.bias.size();
  return n;
}

std::vector<Layer> head_layer_shapes(const HeadSpec& s) {
  if (s.in_channels == 0 || s.width == 0) fail(ErrorCode::InvalidArgument, "head: zero channels");
  std::vector<Layer> layers;
  auto add = [&](const std::string& name, uint32_t in, uint32_t out, bool relu) {
    layers.push_back({name, in, out, relu, {}, {}});
  };
  if (s.has_skip_projection()) add("head_skip", s.in_channels, s.width, false);
  add("res3_conv1", s.in_channels, s.width, true);
  add("res3_conv2", s.width, s.width, true);
  add("res3_conv3", s.width, s.width, true);
  for (uint32_t b = 0; b < s.blocks; ++b)
    for (int c = 0; c < 3; ++c) add(std::to_string(b) + "c" + std::to_string(c), s.width, s.width, true);
  add("fc1", s.width, s.width, true);
  add("fc2", s.width, s.width, true);
  add("fc3", s.width, s.outputs(), false);
  return layers;
}

uint64_t parameter_count(const HeadSpec& spec) {
  uint64_t n = 0;
  for (const Layer& l : head_layer_shapes(spec)) n += uint64_t(l.in) * l.out + l.out;
  return n;
}

HeadParams init_head(const HeadSpec& spec, uint64_t seed) {
  HeadParams p;
  p.spec = spec;
  p.layers = head_layer_shapes(spec);
  for (size_t i = 0; i < p.layers.size(); ++i) {
    Layer& l = p.layers[i];
    const double bound = 1.0 / std::sqrt(double(l.in));
    CounterRng rng(seed, 0x4ead, i);
    l.weight.resize(size_t(l.out) * l.in);
    for (float& w : l.weight) w = float((2 * rng.uniform() - 1) * bound);
    l.bias.resize(l.out);
    for (float& b : l.bias) b = float((2 * rng.uniform() - 1) * bound);
  }
  return p;
}

const Layer* first_non_finite_layer(const HeadParams& head) {
  const auto finite = [](float x) { return std::isfinite(x); };
  for (const Layer& l : head.layers)
    if (!std::all_of(l.weight.begin(), l.weight.end(), finite) || !std::all_of(l.bias.begin(), l.bias.end(), finite))
      return &l;
  return nullptr;
}

}  // namespace focustune::head
