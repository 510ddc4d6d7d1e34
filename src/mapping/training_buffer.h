#pragma once
// The training buffer of the buffer-fill phase (docs/defaults.md#buffer): up to 8M sampled
// instances, each its cell's backbone features (fp16 storage), the target pixel and the index of
// its visit in a per-visit table of pose and intrinsics (GLACE's layout: no per-instance copies
// of 3x4 and 3x3 matrices). One binding cannot reach more than maxStorageBufferRange bytes
// (128 MiB on lavapipe and mobile GPUs; 8M x 64 fp16 features alone are 1 GiB), so the buffer is
// a list of chunks, each small enough to bind whole.
//
// Per chunk, two arrays: features [capacity x C] (a plain row-major matrix the head's first layer
// reads) and targets [capacity x 3] 32-bit words, an instance's target pixel (x, y as fp32) and
// its visit's row in the table (uint32). The target pixel is fp32: 8 bytes next to >= 128 bytes
// of features, exact at every image size (fp16 holds integers exactly only up to 2048, and would
// make the loss kernel need 16-bit storage too). Pixel and visit side by side make one binding,
// so the kernels that read or write them stay within the 4 storage buffers every device allows.
#include <cstdint>
#include <memory>
#include <vector>

#include "gpu/stream.h"
#include "mapping/focus_mask.h"
#include "mapping/sample_cells.h"
#include "nn/dtype.h"

namespace focustune::mapping {

// One row of the per-visit table, as the training kernels read it (std430: 16 floats).
struct VisitRecord {
  float camera_from_world[12];  // row-major 3x4 [R | t]
  float K[4];                   // fx, fy, cx, cy
};
static_assert(sizeof(VisitRecord) == 64, "VisitRecord is 16 fp32 values on the GPU");
VisitRecord visit_record(const CameraView& view);

struct TrainingBufferOptions {
  uint64_t capacity = 0;        // instances (FillOptions::buffer, or what fits)
  uint32_t channels = 0;        // backbone feature channels
  nn::DType feature_type = nn::DType::F16;
  // Upper bound on a chunk's instances; 0 = as many as the device binds (tests set it small).
  uint64_t max_chunk_instances = 0;
};

// The 32-bit words of one instance's target: pixel x, pixel y (fp32), visit row (uint32).
constexpr uint32_t kTargetWords = 3;

struct BufferChunk {
  gpu::Buffer buffer;
  uint64_t first = 0;     // index of its first instance in the whole buffer
  uint32_t capacity = 0;  // instances
  VkDeviceSize features_offset = 0, targets_offset = 0;
  VkDeviceSize features_bytes = 0;
  gpu::BufferRange features() const { return {&buffer, features_offset, features_bytes}; }
  gpu::BufferRange targets() const { return {&buffer, targets_offset, VkDeviceSize(capacity) * kTargetWords * 4}; }
};

// One visit as the buffer fill hands it over: the warped image's camera, its backbone features
// and its allowed-cell mask (focus_mask's output, view.cells() uint32).
struct VisitInput {
  CameraView view;
  gpu::BufferRange features;  // channels x view.cells(), of feature_type
  nn::DType feature_type = nn::DType::F32;
  gpu::BufferRange mask;
  uint32_t samples = 0;     // cells to draw (SamplingOptions::samples_per_image)
  SamplingKey key;
};

// A copy of the whole buffer in host memory (`map --debug-buffer`): instance-major, features
// widened to fp32.
struct BufferContents {
  std::vector<float> features;  // size() x channels()
  std::vector<float> pixels;    // size() x 2
  std::vector<uint32_t> visits; // size(), rows of visits()
};

struct VisitStats {
  uint32_t allowed = 0;  // allowed cells
  uint32_t written = 0;  // instances appended (0 when no cell was allowed or the buffer is full)
  int64_t visit = -1;    // its row in visits(), -1 when nothing was written
};

class TrainingBuffer {
 public:
  // Error(InvalidArgument) for 0 channels or capacity; Error(Unsupported) for fp16 features on a
  // device without 16-bit storage; Error(OutOfMemory) naming the chunk when memory runs out.
  TrainingBuffer(gpu::Context& ctx, const TrainingBufferOptions& options);

  uint64_t capacity() const { return capacity_; }
  uint64_t size() const { return size_; }
  bool full() const { return size_ >= capacity_; }
  uint32_t channels() const { return options_.channels; }
  nn::DType feature_type() const { return options_.feature_type; }
  uint64_t chunk_capacity() const { return chunk_capacity_; }  // of every chunk but maybe the last
  size_t chunks() const { return chunks_.size(); }
  const BufferChunk& chunk(size_t i) const { return chunks_.at(i); }

  // Records the sampling of one visit into `s` and reserves min(samples, free space) slots at
  // size(). The number of instances is known only on the GPU (0 when no cell is allowed), so
  // the caller submits `s` and then calls commit_visit(), which reads back one pair of counters
  // and advances size(). One visit at a time (the buffer fill submits per image anyway, because
  // the backbone reuses its buffers): Error(InvalidArgument) when a visit is still pending.
  // Reserving then reading back keeps the fill position deterministic; writing at an atomic
  // counter would not be (visits would interleave in whatever order the GPU ran them).
  void record_visit(gpu::Stream& s, const VisitInput& visit);
  VisitStats commit_visit();
  bool pending() const { return pending_; }
  // The cells the last committed visit drew, its VisitStats::written indices (y * cells_x + x),
  // downloaded only when asked (`map --debug-dir` pictures them).
  std::vector<uint32_t> download_sampled_cells(uint32_t written) const;

  // Reads every chunk back (size() instances). Error(InvalidArgument) while a visit is pending.
  BufferContents download() const;

  // FNV-1a over every instance as stored (features in their storage type, pixels, visits) and
  // the visit table: equal hashes mean the same buffer (a resumed `map --checkpoint` checks
  // its refill with it). Reads back one chunk at a time. Error(InvalidArgument) while pending.
  uint64_t content_hash() const;

  // Host-side per-visit table (visits that wrote instances) and its upload as one buffer of
  // visits().size() VisitRecords.
  const std::vector<VisitRecord>& visits() const { return visits_; }
  gpu::Buffer upload_visit_table() const;

 private:
  void ensure_scratch(uint32_t cells, uint32_t samples);
  void download_targets(const BufferChunk& chunk, uint64_t n, BufferContents& out) const;

  gpu::Context& ctx_;
  TrainingBufferOptions options_;
  uint64_t capacity_ = 0, size_ = 0, chunk_capacity_ = 0;
  std::vector<BufferChunk> chunks_;
  std::vector<VisitRecord> visits_;
  gpu::Buffer list_, draws_;  // sample_cells' scratch and output (SampleCellsArgs::draws)
  uint32_t list_cells_ = 0, draws_samples_ = 0;
  bool pending_ = false;
  uint32_t pending_reserved_ = 0;
  VisitRecord pending_record_{};
};

using TrainingBuffers = std::vector<std::unique_ptr<TrainingBuffer>>;  // one per cluster of a map

}  // namespace focustune::mapping
