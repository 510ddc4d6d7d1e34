#include "mapping/buffer_budget.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include "common/error.h"

namespace focustune::mapping {

namespace {

std::string gib(uint64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f GiB", double(bytes) / double(1ull << 30));
  return buf;
}

// Training's own buffers: the gathered batch, every layer's activations and their gradients
// (fp32), the weights with AdamW's moments. A bound, not an exact count: 24 activation-sized
// arrays cover the 9 layers, residuals and gradients with room to spare.
uint64_t training_working_set(const BufferBudgetRequest& r) {
  const uint64_t batch = r.training.batch, width = r.training.head_width;
  const uint64_t batch_in = batch * (uint64_t(r.channels) * 4 + 20);
  const uint64_t activations = batch * width * 4 * 24;
  const uint64_t weights = width * (width * 8 + r.channels) * 4 * 4;
  return batch_in + activations + weights + (32ull << 20);
}

}  // namespace

BufferBudget plan_training_buffers(gpu::Context& ctx, const BufferBudgetRequest& r) {
  BufferBudget b;
  // As training_buffer.h lays an instance out: its features, the fp32 target pixel, the visit index.
  b.bytes_per_instance = uint64_t(r.channels) * nn::dtype_bytes(r.feature_type) + 8 + 4;
  const uint64_t usable = ctx.usable_memory();
  const uint64_t in_use = ctx.memory().stats().reserved_bytes;
  const uint64_t working = training_working_set(r);
  b.available_bytes = usable > in_use + working ? usable - in_use - working : 0;
  const uint64_t per_cluster = b.bytes_per_instance * std::max<uint32_t>(r.clusters, 1);
  const uint64_t fit = b.available_bytes / per_cluster;
  b.instances = r.instances;
  if (r.instances <= fit) return b;

  const std::string what = "map: the training buffer" + std::string(r.clusters > 1 ? "s" : "") + " of " +
                           std::to_string(r.instances) + " instances" +
                           (r.clusters > 1 ? " x " + std::to_string(r.clusters) + " clusters need " : " needs ") +
                           gib(r.instances * per_cluster) + " of GPU memory (" + std::to_string(b.bytes_per_instance) +
                           " bytes per instance), but " + gib(b.available_bytes) + " are available on '" +
                           ctx.info().name + "' (" + gib(usable) +
                           (ctx.memory().limit() ? " memory limit" : " device memory") + ", " + gib(in_use) +
                           " in use, " + gib(working) + " kept for training)";
  if (fit < r.training.batch)
    fail(ErrorCode::OutOfMemory,
         what + "; not even one batch of " + std::to_string(r.training.batch) + " instances fits");
  if (!r.allow_fewer)
    fail(ErrorCode::OutOfMemory, what + "; pass --buffer " + std::to_string(fit) +
                                     " or fewer, or --fit-buffer to use as many as fit");
  b.instances = fit;
  b.reduced = true;
  return b;
}

}  // namespace focustune::mapping
