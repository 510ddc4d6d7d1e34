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
  if (s.has_tail()) {
    add("tail.0", s.tail_inputs, s.in_channels, true);
    add("tail.1", s.in_channels, s.in_channels, false);
  }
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
    // The head's own layers draw as they do without a tail, so a tuned map starts from the same
    // head as the untuned one of its seed.
    const size_t tail = spec.tail_layers();
    CounterRng rng(seed, i < tail ? 0x7a11 : 0x4ead, i < tail ? i : i - tail);
    l.weight.resize(size_t(l.out) * l.in);
    for (float& w : l.weight) w = float((2 * rng.uniform() - 1) * bound);
    l.bias.resize(l.out);
    for (float& b : l.bias) b = float((2 * rng.uniform() - 1) * bound);
  }
  return p;
}

void set_tail(HeadParams& head, const std::vector<float>& first, const std::vector<float>& first_bias,
              const std::vector<float>& second, const std::vector<float>& second_bias) {
  if (!head.spec.has_tail()) fail(ErrorCode::InvalidArgument, "head: set_tail on a head without a tail");
  Layer& a = head.layer("tail.0");
  Layer& b = head.layer("tail.1");
  if (first.size() != a.weight.size() || first_bias.size() != a.bias.size() || second.size() != b.weight.size() ||
      second_bias.size() != b.bias.size())
    fail(ErrorCode::InvalidArgument, "head: the backbone's tail weights (" + std::to_string(first.size()) + " + " +
                                         std::to_string(second.size()) + ") do not match the head's tail (" +
                                         std::to_string(a.weight.size()) + " + " + std::to_string(b.weight.size()) +
                                         ")");
  a.weight = first;
  a.bias = first_bias;
  b.weight = second;
  b.bias = second_bias;
}

const Layer* first_non_finite_layer(const HeadParams& head) {
  const auto finite = [](float x) { return std::isfinite(x); };
  for (const Layer& l : head.layers)
    if (!std::all_of(l.weight.begin(), l.weight.end(), finite) || !std::all_of(l.bias.begin(), l.bias.end(), finite))
      return &l;
  return nullptr;
}

}  // namespace focustune::head
