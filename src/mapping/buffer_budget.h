#pragma once
// Whether the training buffers fit in GPU memory, before the fill spends minutes on them: the
// paper's 8M instances are ~1.1 GiB with 64-d fp16 features, more than a phone GPU or a
// memory-limited context has. Too large is an error that says how much is needed and how many
// instances fit; fewer instances are used only when asked (--fit-buffer).
#include <cstdint>

#include "gpu/context.h"
#include "mapping/map_options.h"
#include "nn/dtype.h"

namespace focustune::mapping {

struct BufferBudgetRequest {
  uint64_t instances = 0;     // per cluster, as asked
  bool allow_fewer = false;   // --fit-buffer
  uint32_t clusters = 1;
  uint32_t channels = 0;
  nn::DType feature_type = nn::DType::F16;
  TrainingOptions training;   // its batch and head width set the training's working set, which
                              // must fit next to the buffers
};

struct BufferBudget {
  uint64_t instances = 0;        // per cluster, to allocate
  bool reduced = false;          // fewer than asked
  uint64_t bytes_per_instance = 0;
  uint64_t available_bytes = 0;  // for the buffers, after what is in use and the working set
};

// Error(OutOfMemory) naming the bytes needed and available and the instances that fit, unless
// allow_fewer; also when not even one batch of instances fits.
BufferBudget plan_training_buffers(gpu::Context& ctx, const BufferBudgetRequest& request);

}  // namespace focustune::mapping
