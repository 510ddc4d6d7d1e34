#include "train/head_trainer.h"

#include <cmath>
#include <string>

#include "common/error.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/elementwise.h"
#include "nn/ops/gemm.h"
#include "nn/ops/launch.h"
#include "nn/ops/reduce.h"
#include "push_constants/adamw.h"
#include "push_constants/gather_rows.h"
#include "push_constants/head_loss.h"
#include "push_constants/relu_backward.h"

namespace focustune::train {

namespace {

const std::string kOp = "head_trainer";

gpu::BufferRange whole(const gpu::Buffer& b, uint64_t floats) { return {&b, 0, floats * sizeof(float)}; }

}  // namespace

namespace {

// One gather_rows dispatch: `width` elements per row, as 32-bit words or fp16 values.
void gather_rows(gpu::Stream& s, const GatherArgs& a, gpu::BufferRange src, gpu::BufferRange dst, uint32_t width,
                 nn::DType type, const nn::ElementBinding& pairs, const char* what) {
  const std::string op = "gather_batch";
  gpu::Context& ctx = s.context();
  const nn::ElementBinding sb = nn::checked_tensor(ctx, src, uint64_t(a.capacity) * width, type, op, what);
  const nn::ElementBinding db = nn::checked_tensor(ctx, dst, uint64_t(a.slots) * width, type, op, what);
  const uint32_t n = nn::checked_count(uint64_t(a.count) * width, op, "pairs x row width");
  const push_constants::GatherRowsPush push{a.count, width, a.capacity, a.slots, sb.first, pairs.first, db.first};
  const uint32_t local = nn::local_size_1d(ctx);
  const char* variant = type == nn::DType::F16 ? "gather_rows_f16" : "gather_rows_u32";
  const gpu::Pipeline& p = ctx.pipeline({variant, {local, 1, 1}, {}, 0, 3, sizeof(push)});
  // It reads only the batch's rows of the chunk it binds whole.
  const gpu::Work work{0, double(n) * double(nn::dtype_bytes(type)) * 2 + double(a.count) * 8};
  s.dispatch(p, {gpu::in(sb.range), gpu::in(pairs.range), gpu::out(db.range)}, push,
             gpu::fold_groups(nn::ceil_div(n, local), ctx), work);
}

}  // namespace

void gather_batch(gpu::Stream& s, const GatherArgs& a) {
  const std::string op = "gather_batch";
  if (a.count == 0) return;
  if (a.channels == 0 || a.capacity == 0 || a.slots == 0)
    fail(ErrorCode::InvalidArgument, op + ": zero channels, capacity or batch slots");
  gpu::Context& ctx = s.context();
  nn::checked_count(uint64_t(a.count) * 2, op, "pairs");
  const nn::ElementBinding pairs =
      nn::element_binding(ctx, nn::checked_range(a.pairs, uint64_t(a.count) * 8, op, "pairs"), 4, op, "pairs");
  // fp32 features are copied as 32-bit words, like the targets (uint32 keeps every bit pattern).
  gather_rows(s, a, a.src_features, a.dst_features, a.channels, a.feature_type, pairs, "features");
  gather_rows(s, a, a.src_targets, a.dst_targets, 3, nn::DType::F32, pairs, "targets");
}

HeadTrainer::HeadTrainer(gpu::Context& ctx, const head::HeadParams& init, const HeadTrainerOptions& options)
    : ctx_(ctx), init_(init), options_(options) {
  const head::HeadSpec& spec = init.spec;
  if (options.max_batch == 0 || options.max_batch > kMaxBatch)
    fail(ErrorCode::InvalidArgument, kOp + ": max_batch must be in 1.." + std::to_string(kMaxBatch));
  const std::vector<head::Layer> shapes = head::head_layer_shapes(spec);
  if (shapes.size() != init.layers.size())
    fail(ErrorCode::InvalidArgument, kOp + ": the head's layers do not match its spec");
  for (size_t i = 0; i < shapes.size(); ++i) {
    const head::Layer& l = init.layers[i];
    if (l.name != shapes[i].name || l.in != shapes[i].in || l.out != shapes[i].out || l.relu != shapes[i].relu ||
        l.weight.size() != size_t(l.in) * l.out || l.bias.size() != l.out)
      fail(ErrorCode::InvalidArgument, kOp + ": layer " + std::to_string(i) + " ('" + l.name +
                                           "') does not match head_layer_shapes() of the spec");
    slots_.push_back({total_, total_ + uint64_t(l.in) * l.out});
    total_ += uint64_t(l.in) * l.out + l.out;
  }
  nn::checked_count(total_, kOp, "parameters");
  const uint64_t batch = options.max_batch, width = spec.width;
  nn::checked_count(batch * std::max(width, uint64_t(spec.input_channels())), kOp, "activations");

  std::vector<float> flat(total_);
  for (size_t i = 0; i < init.layers.size(); ++i) {
    std::copy(init.layers[i].weight.begin(), init.layers[i].weight.end(), flat.begin() + slots_[i].weight);
    std::copy(init.layers[i].bias.begin(), init.layers[i].bias.end(), flat.begin() + slots_[i].bias);
  }
  const VkDeviceSize pbytes = total_ * sizeof(float);
  params_ = ctx.create_buffer(pbytes, "head params");
  grads_ = ctx.create_buffer(pbytes, "head gradients");
  m_ = ctx.create_buffer(pbytes, "adam m");
  v_ = ctx.create_buffer(pbytes, "adam v");
  ctx.upload(params_, flat.data(), pbytes);
  const std::vector<float> zeros(total_, 0.0f);
  ctx.upload(grads_, zeros.data(), pbytes);
  ctx.upload(m_, zeros.data(), pbytes);
  ctx.upload(v_, zeros.data(), pbytes);

  for (const head::Layer& l : init.layers)
    outputs_.push_back(ctx.create_buffer(batch * l.out * sizeof(float), "head out " + l.name));
  for (uint32_t b = 0; b <= spec.blocks; ++b)
    residual_.push_back(ctx.create_buffer(batch * width * sizeof(float), "head residual " + std::to_string(b)));
  const auto aligned = [](VkDeviceSize b) { return (b + 255) / 256 * 256; };  // >= any offset alignment
  scene_offset_ = aligned(batch * 4 * sizeof(float));
  stats_offset_ = aligned(scene_offset_ + batch * 3 * sizeof(float));
  loss_out_ = ctx.create_buffer(stats_offset_ + batch * 2 * sizeof(float), "head loss outputs");
  stats_ = ctx.create_buffer(2 * sizeof(float), "head step stats");
  reduce_scratch_ = ctx.create_buffer(nn::reduce_sum_scratch_bytes(ctx, 2, options.max_batch), "head stats scratch");
  t_ = ctx.create_buffer(batch * width * sizeof(float), "head backward t");
  d_ = ctx.create_buffer(batch * width * sizeof(float), "head backward d");
  for (int i = 0; i < 2; ++i)
    g_res_[i] = ctx.create_buffer(batch * width * sizeof(float), "head residual gradient " + std::to_string(i));
  if (spec.has_tail())
    for (int i = 0; i < 3; ++i)
      tail_d_[i] = ctx.create_buffer(batch * spec.in_channels * sizeof(float), "tail gradient " + std::to_string(i));
}

gpu::BufferRange HeadTrainer::weight(const gpu::Buffer& b, size_t layer) const {
  const head::Layer& l = init_.layers[layer];
  return {&b, slots_[layer].weight * sizeof(float), uint64_t(l.in) * l.out * sizeof(float)};
}

gpu::BufferRange HeadTrainer::bias(const gpu::Buffer& b, size_t layer) const {
  return {&b, slots_[layer].bias * sizeof(float), uint64_t(init_.layers[layer].out) * sizeof(float)};
}

void HeadTrainer::linear_forward(gpu::Stream& s, size_t layer, gpu::BufferRange in, nn::DType in_type,
                                 uint32_t batch) {
  const head::Layer& l = init_.layers[layer];
  nn::GemmArgs g;
  g.form = nn::GemmForm::NT;
  g.m = batch;
  g.n = l.out;
  g.k = l.in;
  g.a_dtype = in_type;
  g.a = in;
  g.b = weight(params_, layer);
  g.c = whole(outputs_[layer], uint64_t(batch) * l.out);
  g.bias = bias(params_, layer);
  g.relu = l.relu;
  nn::gemm(s, g);
}

void HeadTrainer::linear_backward(gpu::Stream& s, size_t layer, gpu::BufferRange d_out, gpu::BufferRange in,
                                  nn::DType in_type, const gpu::Buffer* d_in, uint32_t batch) {
  const head::Layer& l = init_.layers[layer];
  nn::GemmArgs gw;  // dW [out x in] = d_out^T [out x batch] in [batch x in]
  gw.form = nn::GemmForm::TN;
  gw.m = l.out;
  gw.n = l.in;
  gw.k = batch;
  gw.b_dtype = in_type;
  gw.a = d_out;
  gw.b = in;
  gw.c = weight(grads_, layer);
  gw.row_sums = bias(grads_, layer);  // d bias [out] = the sums of d_out over the batch
  nn::gemm(s, gw);
  if (!d_in) return;
  nn::GemmArgs gx;  // d in [batch x in] = d_out [batch x out] W [out x in]
  gx.form = nn::GemmForm::NN;
  gx.m = batch;
  gx.n = l.in;
  gx.k = l.out;
  gx.a = d_out;
  gx.b = weight(params_, layer);
  gx.c = whole(*d_in, uint64_t(batch) * l.in);
  nn::gemm(s, gx);
}

void HeadTrainer::relu_backward(gpu::Stream& s, gpu::BufferRange a, nn::DType a_type, const gpu::Buffer* b,
                                const gpu::Buffer* mask, const gpu::Buffer& y, uint32_t n) {
  using Push = push_constants::ReluBackwardPush;
  if (!b && !mask) fail(ErrorCode::Internal, kOp + ": relu_backward needs a second operand or a mask");
  const uint32_t local = nn::local_size_1d(ctx_);
  const nn::ElementBinding ea = nn::checked_tensor(ctx_, a, n, a_type, kOp, "relu backward input");
  // An absent operand is bound to the other one (read-only either way, never read by the kernel).
  const gpu::BufferRange rb = whole(b ? *b : *mask, n), rm = whole(mask ? *mask : *b, n);
  // a is viewed from an aligned offset, so its first element decides too (relu_backward.comp).
  const uint32_t q = nn::quad_width(n, ea.first);
  const gpu::Pipeline& p = ctx_.pipeline(
      {nn::quad_variant("relu_backward", q, nn::dtype_suffix(a_type)), {local, 1, 1}, {}, 0, 4, sizeof(Push)});
  s.dispatch(p, {gpu::in(ea.range), gpu::in(rb), gpu::in(rm), gpu::out(whole(y, n))},
             Push{n / q, ea.first / q, b ? 1u : 0u, mask ? 1u : 0u}, gpu::fold_groups(nn::ceil_div(n / q, local), ctx_));
}

void HeadTrainer::record_gradients(gpu::Stream& s, const HeadBatch& batch, uint64_t iteration, uint64_t total) {
  const head::HeadSpec& spec = init_.spec;
  const uint32_t B = batch.size, W = spec.width, outs = spec.outputs();
  if (B == 0 || B > options_.max_batch)
    fail(ErrorCode::InvalidArgument, kOp + ": batch of " + std::to_string(B) + " instances (the trainer holds " +
                                         std::to_string(options_.max_batch) + ")");
  if (batch.visit_count == 0) fail(ErrorCode::InvalidArgument, kOp + ": empty visit table");
  // Checked here once; the GEMMs and kernels bind it themselves (from an aligned offset).
  nn::checked_tensor(ctx_, batch.features, uint64_t(B) * spec.input_channels(), batch.feature_type, kOp, "features");
  const gpu::BufferRange features{batch.features.buffer, batch.features.offset,
                                  uint64_t(B) * spec.input_channels() * nn::dtype_bytes(batch.feature_type)};
  const nn::DType xt = batch.feature_type;
  const size_t L = init_.layers.size();
  const size_t tail = spec.tail_layers();
  const size_t skip = tail, first = tail + (spec.has_skip_projection() ? 1 : 0);  // res3_conv1
  const size_t fc1 = L - 3;
  const uint64_t bw = uint64_t(B) * W, bc = uint64_t(B) * spec.in_channels;

  // Forward. With a tail, the head reads the tail's fp32 output instead of the batch's features.
  if (tail) {
    linear_forward(s, 0, features, xt, B);
    linear_forward(s, 1, whole(outputs_[0], bc), nn::DType::F32, B);
  }
  const gpu::BufferRange head_in = tail ? whole(outputs_[1], bc) : features;
  const nn::DType hin_t = tail ? nn::DType::F32 : xt;
  if (spec.has_skip_projection()) linear_forward(s, skip, head_in, hin_t, B);
  linear_forward(s, first, head_in, hin_t, B);
  linear_forward(s, first + 1, whole(outputs_[first], bw), nn::DType::F32, B);
  linear_forward(s, first + 2, whole(outputs_[first + 1], bw), nn::DType::F32, B);
  if (spec.has_skip_projection())
    nn::add(s, whole(outputs_[skip], bw), whole(outputs_[first + 2], bw), whole(residual_[0], bw), uint32_t(bw),
            nn::DType::F32);
  else  // identity skip from features that may be fp16
    relu_backward(s, head_in, hin_t, &outputs_[first + 2], nullptr, residual_[0], uint32_t(bw));
  for (uint32_t b = 0; b < spec.blocks; ++b) {
    const size_t c0 = first + 3 + 3 * b;
    linear_forward(s, c0, whole(residual_[b], bw), nn::DType::F32, B);
    linear_forward(s, c0 + 1, whole(outputs_[c0], bw), nn::DType::F32, B);
    linear_forward(s, c0 + 2, whole(outputs_[c0 + 1], bw), nn::DType::F32, B);
    nn::add(s, whole(residual_[b], bw), whole(outputs_[c0 + 2], bw), whole(residual_[b + 1], bw), uint32_t(bw),
            nn::DType::F32);
  }
  linear_forward(s, fc1, whole(residual_[spec.blocks], bw), nn::DType::F32, B);
  linear_forward(s, fc1 + 1, whole(outputs_[fc1], bw), nn::DType::F32, B);
  linear_forward(s, fc1 + 2, whole(outputs_[fc1 + 1], bw), nn::DType::F32, B);

  // Loss and d loss / d raw output.
  using LossPush = push_constants::HeadLossPush;
  const nn::ElementBinding targets =
      nn::element_binding(ctx_, nn::checked_range(batch.targets, uint64_t(B) * 12, kOp, "targets"), 4, kOp, "targets");
  const nn::ElementBinding table = nn::element_binding(
      ctx_, nn::checked_range(batch.visit_table, uint64_t(batch.visit_count) * 64, kOp, "visit table"), 4, kOp,
      "visit table");
  nn::checked_count(uint64_t(batch.visit_count) * 16 + table.first, kOp, "visit table");
  const LossConstants& k = options_.loss;
  const LossPush lp{B,
                    spec.homogeneous ? 1u : 0u,
                    batch.visit_count,
                    targets.first,
                    table.first,
                    0,  // d_raw at the start of loss_out_
                    uint32_t(scene_offset_ / sizeof(float)),
                    uint32_t(stats_offset_ / sizeof(float)),
                    float(spec.beta()),
                    float(1.0 / spec.max_scale),
                    float(1.0 / spec.min_scale),
                    float(init_.mean.x()),
                    float(init_.mean.y()),
                    float(init_.mean.z()),
                    float(dyntanh_width(iteration, total, options_.soft_clamp, options_.soft_clamp_min)),
                    float(1.0 / B),
                    float(k.depth_min),
                    float(k.depth_max),
                    float(k.max_error),
                    float(k.depth_target)};
  const uint32_t local = nn::local_size_1d(ctx_);
  const gpu::Pipeline& lossp = ctx_.pipeline({"head_loss", {local, 1, 1}, {}, 0, 4, sizeof(LossPush)});
  const gpu::BufferRange loss_out{&loss_out_, 0, stats_offset_ + VkDeviceSize(B) * 2 * sizeof(float)};
  s.dispatch(lossp,
             {gpu::in(whole(outputs_[L - 1], uint64_t(B) * outs)), gpu::in(targets.range), gpu::in(table.range),
              gpu::out(loss_out)},
             lp, gpu::fold_groups(nn::ceil_div(B, local), ctx_));
  if (nn::reduce_sum_scratch_bytes(ctx_, 2, B) > reduce_scratch_.size())
    fail(ErrorCode::Internal, kOp + ": stats scratch sized for max_batch is too small for a smaller batch");
  nn::reduce_sum_rows(s, instance_stats(B), whole(stats_, 2), {&reduce_scratch_}, 2, B,
                      nn::DType::F32, float(1.0 / B));
  last_batch_ = B;

  // Backward. d_ holds d out of the layer at hand after its ReLU, t_ the d input a layer passes down.
  linear_backward(s, L - 1, d_raw(B), whole(outputs_[L - 2], bw), nn::DType::F32, &t_, B);
  relu_backward(s, whole(t_, bw), nn::DType::F32, nullptr, &outputs_[L - 2], d_, uint32_t(bw));
  linear_backward(s, L - 2, whole(d_, bw), whole(outputs_[fc1], bw), nn::DType::F32, &t_, B);
  relu_backward(s, whole(t_, bw), nn::DType::F32, nullptr, &outputs_[fc1], d_, uint32_t(bw));
  int cur = 0;
  linear_backward(s, fc1, whole(d_, bw), whole(residual_[spec.blocks], bw), nn::DType::F32, &g_res_[cur], B);
  for (uint32_t b = spec.blocks; b-- > 0;) {
    const size_t c0 = first + 3 + 3 * b;
    relu_backward(s, whole(g_res_[cur], bw), nn::DType::F32, nullptr, &outputs_[c0 + 2], d_, uint32_t(bw));
    linear_backward(s, c0 + 2, whole(d_, bw), whole(outputs_[c0 + 1], bw), nn::DType::F32, &t_, B);
    relu_backward(s, whole(t_, bw), nn::DType::F32, nullptr, &outputs_[c0 + 1], d_, uint32_t(bw));
    linear_backward(s, c0 + 1, whole(d_, bw), whole(outputs_[c0], bw), nn::DType::F32, &t_, B);
    relu_backward(s, whole(t_, bw), nn::DType::F32, nullptr, &outputs_[c0], d_, uint32_t(bw));
    linear_backward(s, c0, whole(d_, bw), whole(residual_[b], bw), nn::DType::F32, &t_, B);
    // res_out = res_in + block(res_in): both paths reach res_in.
    nn::add(s, whole(g_res_[cur], bw), whole(t_, bw), whole(g_res_[1 - cur], bw), uint32_t(bw), nn::DType::F32);
    cur = 1 - cur;
  }
  relu_backward(s, whole(g_res_[cur], bw), nn::DType::F32, nullptr, &outputs_[first + 2], d_, uint32_t(bw));
  linear_backward(s, first + 2, whole(d_, bw), whole(outputs_[first + 1], bw), nn::DType::F32, &t_, B);
  relu_backward(s, whole(t_, bw), nn::DType::F32, nullptr, &outputs_[first + 1], d_, uint32_t(bw));
  linear_backward(s, first + 1, whole(d_, bw), whole(outputs_[first], bw), nn::DType::F32, &t_, B);
  relu_backward(s, whole(t_, bw), nn::DType::F32, nullptr, &outputs_[first], d_, uint32_t(bw));
  // Without a tail the features are frozen (the backbone is not trained): no d input for the
  // first layers. With one, both paths into the head's input reach the tail.
  linear_backward(s, first, whole(d_, bw), head_in, hin_t, tail ? &tail_d_[0] : nullptr, B);
  if (spec.has_skip_projection())
    linear_backward(s, skip, whole(g_res_[cur], bw), head_in, hin_t, tail ? &tail_d_[1] : nullptr, B);
  if (!tail) return;
  relu_backward(s, whole(tail_d_[0], bc), nn::DType::F32, spec.has_skip_projection() ? &tail_d_[1] : &g_res_[cur],
                nullptr, tail_d_[2], uint32_t(bc));
  linear_backward(s, 1, whole(tail_d_[2], bc), whole(outputs_[0], bc), nn::DType::F32, &tail_d_[0], B);
  relu_backward(s, whole(tail_d_[0], bc), nn::DType::F32, nullptr, &outputs_[0], tail_d_[1], uint32_t(bc));
  linear_backward(s, 0, whole(tail_d_[1], bc), features, xt, nullptr, B);
}

void HeadTrainer::record_update(gpu::Stream& s, uint64_t iteration, uint64_t total) {
  using Push = push_constants::AdamWPush;
  const AdamWOptions& o = options_.adamw;
  const double t = double(iteration + 1);
  const double c1 = 1 - std::pow(o.beta1, t), c2 = 1 - std::pow(o.beta2, t);
  const uint32_t local = nn::local_size_1d(ctx_);
  // Parameters [first, first + count) at learning rate lr (a PyTorch parameter group).
  const auto update = [&](uint64_t first, uint64_t count, double lr) {
    if (count == 0) return;
    const uint32_t q = nn::quad_width(count, first);
    const uint32_t n = static_cast<uint32_t>(count / q);
    const Push push{n,
                    static_cast<uint32_t>(first / q),
                    float(1 - lr * o.weight_decay),
                    float(o.beta1),
                    float(o.beta2),
                    float(lr / c1),
                    float(1 / std::sqrt(c2)),
                    float(o.eps)};
    const gpu::Pipeline& p = ctx_.pipeline({nn::quad_variant("adamw", q), {local, 1, 1}, {}, 0, 4, sizeof(Push)});
    // 13 FLOPs a parameter: the two moments (7) and the decayed, normalised step (6, the sqrt as one).
    s.dispatch(p, {gpu::inout(params_), gpu::inout(m_), gpu::inout(v_), gpu::in(grads_)}, push,
               gpu::fold_groups(nn::ceil_div(n, local), ctx_), gpu::Work{13.0 * double(count)});
  };
  const double lr = one_cycle_lr(iteration, total, options_.lr);
  // A tail's layers come first in the flat layout; they step at their own rate when it differs.
  const uint64_t tail =
      options_.tail_lr_scale != 1 && init_.spec.has_tail() ? slots_[init_.spec.tail_layers()].weight : 0;
  update(0, tail, lr * options_.tail_lr_scale);
  update(tail, total_ - tail, lr);
}

void HeadTrainer::step(gpu::Stream& s, const HeadBatch& batch, uint64_t iteration, uint64_t total) {
  record_gradients(s, batch, iteration, total);
  record_update(s, iteration, total);
}

std::vector<float> HeadTrainer::download_flat(const gpu::Buffer& b) const {
  std::vector<float> flat(total_);
  ctx_.download(b, flat.data(), total_ * sizeof(float));
  return flat;
}

head::HeadParams HeadTrainer::download_params() const {
  const std::vector<float> flat = download_flat(params_);
  head::HeadParams p = init_;
  for (size_t i = 0; i < p.layers.size(); ++i) {
    head::Layer& l = p.layers[i];
    std::copy(flat.begin() + slots_[i].weight, flat.begin() + slots_[i].weight + l.weight.size(), l.weight.begin());
    std::copy(flat.begin() + slots_[i].bias, flat.begin() + slots_[i].bias + l.bias.size(), l.bias.begin());
  }
  return p;
}

std::vector<std::vector<float>> HeadTrainer::download_weight_gradients() const {
  const std::vector<float> flat = download_flat(grads_);
  std::vector<std::vector<float>> g;
  for (size_t i = 0; i < init_.layers.size(); ++i)
    g.emplace_back(flat.begin() + slots_[i].weight, flat.begin() + slots_[i].bias);
  return g;
}

std::vector<std::vector<float>> HeadTrainer::download_bias_gradients() const {
  const std::vector<float> flat = download_flat(grads_);
  std::vector<std::vector<float>> g;
  for (size_t i = 0; i < init_.layers.size(); ++i)
    g.emplace_back(flat.begin() + slots_[i].bias, flat.begin() + slots_[i].bias + init_.layers[i].out);
  return g;
}

gpu::BufferRange HeadTrainer::d_raw(uint32_t batch) const {
  return {&loss_out_, 0, VkDeviceSize(batch) * init_.spec.outputs() * sizeof(float)};
}
gpu::BufferRange HeadTrainer::scene(uint32_t batch) const {
  return {&loss_out_, scene_offset_, VkDeviceSize(batch) * 3 * sizeof(float)};
}
gpu::BufferRange HeadTrainer::instance_stats(uint32_t batch) const {
  return {&loss_out_, stats_offset_, VkDeviceSize(batch) * 2 * sizeof(float)};
}

std::vector<float> HeadTrainer::download_scene_coordinates(uint32_t batch) const {
  std::vector<float> v(size_t(batch) * 3);
  ctx_.download(loss_out_, v.data(), v.size() * sizeof(float), scene_offset_);
  return v;
}

std::vector<float> HeadTrainer::download_instance_losses(uint32_t batch) const {
  std::vector<float> v(batch);
  ctx_.download(loss_out_, v.data(), v.size() * sizeof(float), stats_offset_);
  return v;
}

HeadTrainerState HeadTrainer::download_state() const {
  return {download_flat(params_), download_flat(m_), download_flat(v_)};
}

void HeadTrainer::restore_state(const HeadTrainerState& state) {
  for (const std::vector<float>* v : {&state.params, &state.m, &state.v})
    if (v->size() != total_)
      fail(ErrorCode::InvalidArgument, kOp + ": a saved state of " + std::to_string(v->size()) +
                                           " values for a head of " + std::to_string(total_) + " parameters");
  const VkDeviceSize bytes = total_ * sizeof(float);
  ctx_.upload(params_, state.params.data(), bytes);
  ctx_.upload(m_, state.m.data(), bytes);
  ctx_.upload(v_, state.v.data(), bytes);
}

HeadStepStats HeadTrainer::download_stats() const {
  float v[2] = {0, 0};
  if (last_batch_) ctx_.download(stats_, v, sizeof(v));
  return {v[0], v[1]};
}

}  // namespace focustune::train
