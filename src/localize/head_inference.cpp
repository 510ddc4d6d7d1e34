#include "localize/head_inference.h"

#include <string>

#include "common/error.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/gemm.h"
#include "head/dehomogenise.h"
#include "nn/tensor_io.h"

namespace focustune::localize {
namespace {

const char* const kOp = "head inference";

gpu::BufferRange first_bytes(const gpu::Buffer& b, uint64_t bytes) { return {&b, 0, bytes}; }

}  // namespace

HeadInference::HeadInference(gpu::Context& ctx, const head::HeadParams& head) : ctx_(ctx), head_(head) {
  const std::vector<head::Layer> shapes = head::head_layer_shapes(head.spec);
  if (shapes.size() != head.layers.size())
    fail(ErrorCode::InvalidArgument, std::string(kOp) + ": head has " + std::to_string(head.layers.size()) +
                                         " layers, its spec wants " + std::to_string(shapes.size()));
  for (size_t i = 0; i < shapes.size(); ++i) {
    const head::Layer& l = head.layers[i];
    if (l.name != shapes[i].name || l.in != shapes[i].in || l.out != shapes[i].out ||
        l.weight.size() != size_t(l.in) * l.out || l.bias.size() != l.out)
      fail(ErrorCode::InvalidArgument, std::string(kOp) + ": layer " + std::to_string(i) + " ('" + l.name +
                                           "') does not match the spec's '" + shapes[i].name + "'");
    // tail.0 reads the channel-major patches as they are (a TN GEMM), so its weight goes up
    // transposed, [in x out].
    std::vector<float> w = l.weight;
    if (head.spec.has_tail() && i == 0)
      for (uint32_t o = 0; o < l.out; ++o)
        for (uint32_t k = 0; k < l.in; ++k) w[size_t(k) * l.out + o] = l.weight[size_t(o) * l.in + k];
    layers_.push_back({nn::upload_floats(ctx, w, nn::DType::F32, "head " + l.name + " weight"),
                       nn::upload_floats(ctx, l.bias, nn::DType::F32, "head " + l.name + " bias")});
  }
  if (head.spec.has_tail()) return;
  const uint32_t c = head.spec.in_channels;
  std::vector<float> eye(size_t(c) * c, 0.0f);
  for (uint32_t i = 0; i < c; ++i) eye[size_t(i) * c + i] = 1.0f;
  identity_ = nn::upload_floats(ctx, eye, nn::DType::F32, "head identity");
}

void HeadInference::ensure_capacity(uint32_t cells) {
  if (cells <= capacity_) return;
  const uint64_t n = cells, w = head_.spec.width;
  rows_ = ctx_.create_buffer(n * head_.spec.in_channels * 4, "head rows");
  res_ = ctx_.create_buffer(n * w * 4, "head residual");
  t0_ = ctx_.create_buffer(n * w * 4, "head t0");
  t1_ = ctx_.create_buffer(n * w * 4, "head t1");
  raw_ = ctx_.create_buffer(n * head_.spec.outputs() * 4, "head raw");
  if (head_.spec.has_tail()) tail_ = ctx_.create_buffer(n * head_.spec.in_channels * 4, "head tail");
  capacity_ = cells;
}

void HeadInference::linear(gpu::Stream& s, const std::string& name, gpu::BufferRange in, uint32_t cells,
                           gpu::BufferRange out, bool accumulate) {
  size_t index = head_.layers.size();
  for (size_t i = 0; i < head_.layers.size(); ++i)
    if (head_.layers[i].name == name) index = i;
  if (index == head_.layers.size()) fail(ErrorCode::Internal, std::string(kOp) + ": no layer '" + name + "'");
  const head::Layer& l = head_.layers[index];
  nn::GemmArgs g;
  g.form = nn::GemmForm::NT;  // Y [cells x out] = X [cells x in] W^T
  g.m = cells;
  g.n = l.out;
  g.k = l.in;
  g.a = in;
  g.b = {&layers_[index].weight};
  g.c = out;
  g.bias = {&layers_[index].bias};
  g.relu = l.relu;
  // Residual adds fold into the epilogue: the block's last layer ends in a ReLU, so
  // res + relu(x W^T + b) is exactly ACE's res + x.
  g.accumulate = accumulate;
  nn::gemm(s, g);
}

void HeadInference::forward(gpu::Stream& s, gpu::BufferRange features, nn::DType feature_type, uint32_t cells) {
  if (cells == 0) fail(ErrorCode::InvalidArgument, std::string(kOp) + ": no cells");
  const head::HeadSpec& spec = head_.spec;
  const uint64_t c = spec.in_channels;
  nn::checked_range(features, uint64_t(cells) * spec.input_channels() * nn::dtype_bytes(feature_type), kOp,
                    "features");
  ensure_capacity(cells);
  const uint64_t wb = uint64_t(cells) * spec.width * 4;
  const gpu::BufferRange res = first_bytes(res_, wb), t0 = first_bytes(t0_, wb), t1 = first_bytes(t1_, wb);

  // Channel-major -> row per cell, as C = A^T I (TN) with A the [C x cells] map. Costs cells * C^2
  // multiply-adds, under 1% of the head, and needs no kernel of its own; it also widens fp16.
  // With an identity skip the rows are the residual stream itself.
  // A tail's first layer does that turn itself: [cells x C] = patches^T [cells x P] W^T [P x C].
  const gpu::BufferRange rows = spec.has_skip_projection() ? first_bytes(rows_, uint64_t(cells) * c * 4) : res;
  nn::GemmArgs t;
  t.form = nn::GemmForm::TN;
  t.m = cells;
  t.n = uint32_t(c);
  t.k = spec.input_channels();
  t.a_dtype = feature_type;
  t.a = features;
  if (spec.has_tail()) {
    t.b = {&layers_[0].weight};
    t.bias = {&layers_[0].bias};
    t.relu = true;
    t.c = first_bytes(tail_, uint64_t(cells) * c * 4);
    nn::gemm(s, t);
    linear(s, "tail.1", t.c, cells, rows, false);
  } else {
    t.b = {&identity_};
    t.c = rows;
    nn::gemm(s, t);
  }

  if (spec.has_skip_projection()) linear(s, "head_skip", rows, cells, res, false);
  linear(s, "res3_conv1", rows, cells, t0, false);
  linear(s, "res3_conv2", t0, cells, t1, false);
  linear(s, "res3_conv3", t1, cells, res, true);
  for (uint32_t b = 0; b < spec.blocks; ++b) {
    const std::string p = std::to_string(b);
    linear(s, p + "c0", res, cells, t0, false);
    linear(s, p + "c1", t0, cells, t1, false);
    linear(s, p + "c2", t1, cells, res, true);
  }
  linear(s, "fc1", res, cells, t0, false);
  linear(s, "fc2", t0, cells, t1, false);
  linear(s, "fc3", t1, cells, first_bytes(raw_, uint64_t(cells) * spec.outputs() * 4), false);
  last_cells_ = cells;
}

std::vector<float> HeadInference::download_raw() const {
  return nn::download_floats(ctx_, raw_, size_t(last_cells_) * head_.spec.outputs(), nn::DType::F32);
}

std::vector<double> HeadInference::download_scene_coordinates() const {
  const std::vector<float> raw = download_raw();
  const uint32_t k = head_.spec.outputs();
  std::vector<double> scene(size_t(last_cells_) * 3);
  double r[4] = {0, 0, 0, 0}, jac[3][4];
  for (size_t i = 0; i < last_cells_; ++i) {
    for (uint32_t j = 0; j < k; ++j) r[j] = raw[i * k + j];
    head::dehomogenise(head_.spec, r, head_.mean, &scene[i * 3], jac);
  }
  return scene;
}

}  // namespace focustune::localize
