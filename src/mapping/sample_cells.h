#pragma once
// Buffer sampling on the GPU: up to `samples` allowed feature cells per visit (without
// replacement when enough cells are allowed, else with replacement), drawn by a seeded 32-bit
// counter-based generator (common/random32.h, shaders/include/random.glsl), and the copy of the
// sampled cells' features, target pixels and visit index into the training buffer.
#include <cstdint>

#include "gpu/stream.h"
#include "nn/dtype.h"

namespace focustune::mapping {

// The generator's inputs for one visit. `stream` tells visits apart; derive both from the run's
// 64-bit seed with sampling_key(), which depends on (seed, image, pass) only, so a visit draws
// the same cells whatever order the images are processed in.
struct SamplingKey {
  uint32_t seed = 0, stream = 0;
};
SamplingKey sampling_key(uint64_t seed, uint64_t image, uint64_t pass);

struct SampleCellsArgs {
  uint32_t cells = 0;     // of the visit's feature grid
  uint32_t samples = 0;   // to draw (--samples-per-image, at most the buffer's free space)
  SamplingKey key;
  gpu::BufferRange mask;     // cells uint32, 1 = allowed (focus_mask's output)
  gpu::BufferRange list;     // scratch: cells uint32
  // out: 2 + samples uint32: {allowed cells, samples written (0 or samples)}, then the sampled
  // cell indices (y * cells_x + x). One range, so the kernels stay within 4 storage buffers.
  gpu::BufferRange draws;
};

// The uint32 words a visit's draws take (SampleCellsArgs::draws).
inline uint64_t draws_words(uint32_t samples) { return 2 + uint64_t(samples); }

// One work group: compaction of the allowed cells, then the draws. Error(InvalidArgument) on an
// empty shape or short buffers.
void sample_cells(gpu::Stream& s, const SampleCellsArgs& args);

struct GatherArgs {
  uint32_t channels = 0, cells_x = 0, cells = 0;  // the backbone's C x cells feature map
  nn::DType feature_type = nn::DType::F32, out_type = nn::DType::F16;
  gpu::BufferRange features;
  gpu::BufferRange draws;                // sample_cells' output
  uint32_t first_sample = 0, count = 0;  // the samples this call copies
  uint32_t visit = 0;                    // written to every instance
  gpu::BufferRange out_features;         // count x channels
  gpu::BufferRange out_targets;          // count x 3 words: pixel x, y (fp32), visit (uint32)
};

// Samples at or past draws[1] are skipped, so this can be recorded before the count is known.
void gather_samples(gpu::Stream& s, const GatherArgs& args);

}  // namespace focustune::mapping
