#pragma once
// One ACE head training iteration on the GPU (docs/defaults.md#loss): forward through the head,
// the reprojection loss with its dyntanh width and invalid-prediction term, backward, AdamW.
// Master weights, gradients and both Adam moments are fp32 on the GPU; the input features may
// be fp16 storage. A step records its dispatches into the caller's stream and downloads nothing,
// so a whole iteration is one submit: ACE's layout (skip projection, one block, batch 5120) is
// about 60 dispatches, within the Stream's default bound of 256 per submit.
//
// Layout: activations are row-major [batch x channels] (one instance per row), so every layer is
// one GEMM: forward Y = X W^T (NT, bias and ReLU fused), d input = d Y W (NN), d W = d Y^T X (TN).
// All parameters live in one flat buffer (per layer: weight [out x in] then bias [out], in
// head.layers order), and gradients, m and v in buffers of the same layout, so AdamW is one
// dispatch.
#include <cstdint>
#include <vector>

#include "gpu/context.h"
#include "gpu/stream.h"
#include "head/head_spec.h"
#include "nn/dtype.h"
#include "train/adamw_options.h"
#include "train/loss_constants.h"
#include "train/schedule.h"
#include "train/training_state.h"

namespace focustune::train {

// One batch of training instances, contiguous (the layout of mapping::TrainingBuffer chunks).
struct HeadBatch {
  uint32_t size = 0;              // instances
  gpu::BufferRange features;      // size x spec.input_channels(), of feature_type
  nn::DType feature_type = nn::DType::F16;
  // size x 3 32-bit words: the target pixel (x, y as fp32), then the row in visit_table (uint32)
  gpu::BufferRange targets;
  gpu::BufferRange visit_table;   // visit_count mapping::VisitRecord rows (16 fp32 each)
  uint32_t visit_count = 0;       // indices >= visit_count read the last row
};

// Copies one chunk's share of a (shuffled) batch into contiguous batch tensors: `count` pairs of
// uint32 (instance index in the chunk, slot in the batch). A batch drawn across chunks is one
// call per chunk, into the same batch tensors. Source indices >= capacity read the chunk's last
// instance; pairs with a slot >= slots are skipped. Slots must be distinct (two pairs writing one
// slot race). Features and targets are copied as stored, bit for bit (a dispatch each, so every
// kernel binds at most 3 buffers).
struct GatherArgs {
  uint32_t count = 0, channels = 0;
  nn::DType feature_type = nn::DType::F16;
  uint32_t capacity = 0;                       // instances in the source chunk
  gpu::BufferRange src_features, src_targets;  // capacity x channels, capacity x 3 words
  gpu::BufferRange pairs;                      // count x 2 uint32
  uint32_t slots = 0;                          // instances the destination holds
  gpu::BufferRange dst_features, dst_targets;  // slots x channels, slots x 3 words
};
void gather_batch(gpu::Stream& s, const GatherArgs& args);

// The largest batch a step takes.
constexpr uint32_t kMaxBatch = 65536;

struct HeadTrainerOptions {
  uint32_t max_batch = 0;  // activations are allocated for this many instances, 1..kMaxBatch
  OneCycle lr;
  AdamWOptions adamw;  // its lr is ignored: the one-cycle schedule sets it
  LossConstants loss;
  double soft_clamp = 50, soft_clamp_min = 1;  // dyntanh width from 51 px down to 1 px
  // A backbone tail's learning rate (and so its weight decay) as a share of the head's: pretrained
  // layers are tuned, not learnt anew.
  double tail_lr_scale = 1;
};

struct HeadStepStats {
  double mean_loss = 0;       // batch loss (sum over instances / batch size)
  double valid_fraction = 0;  // share of instances whose prediction counted as valid
};

class HeadTrainer {
 public:
  // Uploads `init` as the fp32 master weights, zeroes the Adam moments. Error(InvalidArgument)
  // for a batch of 0 or above 65536, or layers that do not match head_layer_shapes(init.spec).
  HeadTrainer(gpu::Context& ctx, const head::HeadParams& init, const HeadTrainerOptions& options = {});

  // One full iteration: record_gradients() then record_update(). `iteration` is 0-based, of
  // `total`; it picks the learning rate, the dyntanh width and Adam's bias corrections.
  void step(gpu::Stream& s, const HeadBatch& batch, uint64_t iteration, uint64_t total);

  // The pieces of step(): forward, loss and backward into the gradient buffer (parameters
  // unchanged), then the AdamW update from it.
  void record_gradients(gpu::Stream& s, const HeadBatch& batch, uint64_t iteration, uint64_t total);
  void record_update(gpu::Stream& s, uint64_t iteration, uint64_t total);

  // Reads back after the stream that recorded the step was submitted.
  head::HeadParams download_params() const;
  // Gradients of the batch loss, per layer in head.layers order: weight then bias.
  std::vector<std::vector<float>> download_weight_gradients() const;
  std::vector<std::vector<float>> download_bias_gradients() const;
  std::vector<float> download_scene_coordinates(uint32_t batch) const;  // batch x 3 of the last forward
  std::vector<float> download_instance_losses(uint32_t batch) const;    // per instance, unscaled
  HeadStepStats download_stats() const;                                 // of the last recorded batch

  // After a submit: the state to checkpoint; restore_state() puts one back (Error(InvalidArgument)
  // when its sizes are not this head's parameter count).
  HeadTrainerState download_state() const;
  void restore_state(const HeadTrainerState& state);

  const head::HeadParams& initial() const { return init_; }
  uint64_t parameter_count() const { return total_; }

 private:
  struct LayerSlot {
    uint64_t weight = 0, bias = 0;  // element offsets in the flat parameter layout
  };
  gpu::BufferRange weight(const gpu::Buffer& b, size_t layer) const;
  gpu::BufferRange bias(const gpu::Buffer& b, size_t layer) const;
  void linear_forward(gpu::Stream& s, size_t layer, gpu::BufferRange in, nn::DType in_type, uint32_t batch);
  // Gradients of `layer` from d out (already through its ReLU); d input into `d_in` unless null.
  void linear_backward(gpu::Stream& s, size_t layer, gpu::BufferRange d_out, gpu::BufferRange in, nn::DType in_type,
                       const gpu::Buffer* d_in, uint32_t batch);
  void relu_backward(gpu::Stream& s, gpu::BufferRange a, nn::DType a_type, const gpu::Buffer* b,
                     const gpu::Buffer* mask, const gpu::Buffer& y, uint32_t n);
  std::vector<float> download_flat(const gpu::Buffer& b) const;

  gpu::Context& ctx_;
  head::HeadParams init_;
  HeadTrainerOptions options_;
  std::vector<LayerSlot> slots_;
  uint64_t total_ = 0;
  gpu::Buffer params_, grads_, m_, v_;
  std::vector<gpu::Buffer> outputs_;   // per layer: after its ReLU, max_batch x out
  std::vector<gpu::Buffer> residual_;  // 1 + blocks: the residual stream after res3 and each block
  // The loss kernel's outputs in one buffer (one binding): d loss / d raw at 0, the scene
  // coordinates at scene_offset_, the per-instance loss and validity at stats_offset_.
  gpu::Buffer loss_out_;
  VkDeviceSize scene_offset_ = 0, stats_offset_ = 0;
  gpu::BufferRange d_raw(uint32_t batch) const;
  gpu::BufferRange scene(uint32_t batch) const;
  gpu::BufferRange instance_stats(uint32_t batch) const;
  gpu::Buffer stats_, reduce_scratch_;
  gpu::Buffer t_, d_, g_res_[2];       // backward scratch, max_batch x width each
  gpu::Buffer tail_d_[3];              // with a tail: its backward scratch, max_batch x in_channels each
  uint32_t last_batch_ = 0;
};

}  // namespace focustune::train
