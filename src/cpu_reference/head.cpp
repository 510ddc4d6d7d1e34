#include "cpu_reference/head.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "head/dehomogenise.h"

namespace focustune::cpu_reference {

namespace {

// y[b][o] = bias[o] + sum_i w[o][i] x[b][i]
std::vector<double> linear(const head::Layer& l, const std::vector<double>& x, size_t batch) {
  std::vector<double> y(batch * l.out);
  for (size_t b = 0; b < batch; ++b)
    for (uint32_t o = 0; o < l.out; ++o) {
      double s = l.bias[o];
      const float* w = &l.weight[size_t(o) * l.in];
      const double* xb = &x[b * l.in];
      for (uint32_t i = 0; i < l.in; ++i) s += double(w[i]) * xb[i];
      y[b * l.out + o] = l.relu ? std::max(s, 0.0) : s;
    }
  return y;
}

void add_into(std::vector<double>& a, const std::vector<double>& b) {
  for (size_t i = 0; i < a.size(); ++i) a[i] += b[i];
}

}  // namespace

HeadActivations head_forward(const head::HeadParams& head, const std::vector<float>& x, size_t batch) {
  const head::HeadSpec& spec = head.spec;
  if (x.size() != batch * spec.input_channels())
    fail(ErrorCode::InvalidArgument, "head_forward: input size does not match batch x input_channels()");
  HeadActivations a;
  a.batch = batch;
  a.inputs.resize(head.layers.size());
  a.outputs.resize(head.layers.size());
  size_t li = 0;
  auto run = [&](const std::vector<double>& in) -> const std::vector<double>& {
    const head::Layer& l = head.layers[li];
    a.inputs[li] = in;
    a.outputs[li] = linear(l, in, batch);
    return a.outputs[li++];
  };
  std::vector<double> input(x.begin(), x.end());
  if (spec.has_tail()) input = run(run(input));
  std::vector<double> skip;
  if (spec.has_skip_projection()) skip = run(input);
  else skip = input;
  std::vector<double> res = run(run(run(input)));
  add_into(res, skip);
  for (uint32_t b = 0; b < spec.blocks; ++b) {
    const std::vector<double> y = run(run(run(res)));
    add_into(res, y);
  }
  a.raw = run(run(run(res)));
  a.scene.resize(batch * 3);
  double jac[3][4];
  for (size_t b = 0; b < batch; ++b) head::dehomogenise(spec, &a.raw[b * spec.outputs()], head.mean, &a.scene[b * 3], jac);
  return a;
}

HeadGradients head_backward(const head::HeadParams& head, const HeadActivations& a,
                            const std::vector<double>& grad_scene) {
  const head::HeadSpec& spec = head.spec;
  const size_t batch = a.batch, outs = spec.outputs();
  HeadGradients g;
  g.weight.resize(head.layers.size());
  g.bias.resize(head.layers.size());
  for (size_t i = 0; i < head.layers.size(); ++i) {
    g.weight[i].assign(head.layers[i].weight.size(), 0.0);
    g.bias[i].assign(head.layers[i].out, 0.0);
  }
  // d loss / d raw through the dehomogenisation.
  std::vector<double> d_raw(batch * outs, 0.0);
  for (size_t b = 0; b < batch; ++b) {
    double scene[3], jac[3][4];
    head::dehomogenise(spec, &a.raw[b * outs], head.mean, scene, jac);
    for (size_t c = 0; c < outs; ++c)
      for (int r = 0; r < 3; ++r) d_raw[b * outs + c] += grad_scene[b * 3 + r] * jac[r][c];
  }
  // Layer li: given d loss / d output (after ReLU), accumulate its gradients and return
  // d loss / d its input.
  auto back = [&](size_t li, std::vector<double> d_out) {
    const head::Layer& l = head.layers[li];
    const std::vector<double>& in = a.inputs[li];
    const std::vector<double>& out = a.outputs[li];
    if (l.relu)
      for (size_t k = 0; k < d_out.size(); ++k)
        if (out[k] <= 0) d_out[k] = 0;
    std::vector<double> d_in(batch * l.in, 0.0);
    for (size_t b = 0; b < batch; ++b)
      for (uint32_t o = 0; o < l.out; ++o) {
        const double d = d_out[b * l.out + o];
        if (d == 0) continue;
        g.bias[li][o] += d;
        double* gw = &g.weight[li][size_t(o) * l.in];
        const float* w = &l.weight[size_t(o) * l.in];
        for (uint32_t i = 0; i < l.in; ++i) {
          gw[i] += d * in[b * l.in + i];
          d_in[b * l.in + i] += d * w[i];
        }
      }
    return d_in;
  };
  size_t li = head.layers.size();
  std::vector<double> d_res = back(--li, d_raw);  // fc3
  d_res = back(--li, d_res);                       // fc2
  d_res = back(--li, d_res);                       // fc1
  for (uint32_t b = 0; b < spec.blocks; ++b) {
    // res_out = res_in + block(res_in)
    std::vector<double> d = back(--li, d_res);
    d = back(--li, d);
    d = back(--li, d);
    add_into(d_res, d);
  }
  // res = skip(input) + res3(input)
  std::vector<double> d_in = back(--li, d_res);
  d_in = back(--li, d_in);
  d_in = back(--li, d_in);
  if (spec.has_skip_projection()) add_into(d_in, back(--li, d_res));
  else add_into(d_in, d_res);
  if (spec.has_tail()) {
    d_in = back(--li, d_in);  // tail.1
    d_in = back(--li, d_in);  // tail.0
  }
  g.input = std::move(d_in);
  return g;
}

}  // namespace focustune::cpu_reference
