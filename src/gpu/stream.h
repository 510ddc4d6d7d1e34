#pragma once
// Command recording: a Stream collects dispatches and copies into one command buffer, inserts the
// barriers itself from what each command declares it reads and writes (gpu/hazards.h), and submits
// with one fence. Callers never write a barrier. After max_dispatches_per_submit dispatches it
// submits on its own and goes on recording, so no single submit runs unboundedly long.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "gpu/hazards.h"
#include "gpu/memory.h"
#include "gpu/pipeline.h"

namespace focustune::gpu {

class Context;

// A byte range of a buffer; size VK_WHOLE_SIZE means "to the end".
struct BufferRange {
  const Buffer* buffer = nullptr;
  VkDeviceSize offset = 0;
  VkDeviceSize size = VK_WHOLE_SIZE;
};

struct Arg {
  BufferRange range;
  Access access;
  // For a binding the shader declares as a uniform texel buffer: the texels' format, fp32 or fp16
  // values or quads (VK_FORMAT_R32_SFLOAT, R16_SFLOAT, R32G32B32A32_SFLOAT, R16G16B16A16_SFLOAT).
  VkFormat texel_format = VK_FORMAT_UNDEFINED;
};
inline Arg in(const Buffer& b) { return {{&b, 0, VK_WHOLE_SIZE}, Access::Read}; }
inline Arg out(const Buffer& b) { return {{&b, 0, VK_WHOLE_SIZE}, Access::Write}; }
inline Arg inout(const Buffer& b) { return {{&b, 0, VK_WHOLE_SIZE}, Access::ReadWrite}; }
inline Arg in(BufferRange r) { return {r, Access::Read}; }
inline Arg out(BufferRange r) { return {r, Access::Write}; }
inline Arg inout(BufferRange r) { return {r, Access::ReadWrite}; }
// Read as quads through a uniform texel buffer: on CPU drivers a texel fetch costs a fraction of
// a storage-buffer load (bench: gemmv_*). The range's offset must be a multiple of
// minTexelBufferOffsetAlignment and its size of the texel size.
inline Arg in_texels(BufferRange r, VkFormat format) { return {r, Access::Read, format}; }
// Bytes per texel of the formats above, 0 for any other.
VkDeviceSize texel_bytes(VkFormat format);

// Work-group counts for `groups` groups in total, folded into 2D when they exceed
// maxComputeWorkGroupCount[0] (which can be 65535). Shaders recover the flat index with
// flat_workgroup_index() from shaders/include/common.glsl and skip indices >= the total.
struct GroupCount {
  uint32_t x = 1, y = 1, z = 1;
};
GroupCount fold_groups(uint64_t groups, const Context& ctx);

// What one dispatch does, for the roofline figures of --profile (achieved GFLOP/s and GB/s per
// kernel): its floating-point operations (a multiply-add counts 2) and the bytes it must move at
// the least. bytes < 0: the bound ranges' sizes, read ranges plus written ones (read-write ones
// twice), right for kernels that touch each bound byte once; kernels that gather from a larger
// binding, or that compute, say so.
struct Work {
  double flops = 0;
  double bytes = -1;
};

class Stream {
 public:
  explicit Stream(Context& ctx);
  ~Stream();
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;

  void dispatch(const Pipeline& pipeline, std::initializer_list<Arg> args, const void* push, uint32_t push_bytes,
                GroupCount groups, Work work = {});
  template <class Push>
  void dispatch(const Pipeline& pipeline, std::initializer_list<Arg> args, const Push& push, GroupCount groups,
                Work work = {}) {
    static_assert(sizeof(Push) <= 128, "push constants are limited to 128 bytes");
    static_assert(sizeof(Push) % 4 == 0, "push constants are 32-bit scalars");
    dispatch(pipeline, args, &push, sizeof(Push), groups, work);
  }
  void copy(BufferRange src, BufferRange dst);
  void fill(BufferRange dst, uint32_t value);

  // Submits what was recorded and waits for it; a no-op when nothing was recorded.
  void submit();

  // Phase timing on the device, for work recorded into one submit: mark() writes a timestamp once
  // everything recorded before it has run. After the submit, take_mark_intervals_ms() returns the
  // device time between consecutive marks (and forgets them); empty without timestamp support.
  void mark();
  std::vector<double> take_mark_intervals_ms();

  Context& context() { return ctx_; }
  uint32_t barriers_recorded() const { return barriers_; }
  uint32_t submits() const { return submits_; }

 private:
  struct Resolved {
    VkBuffer buffer;
    uint64_t id;
    VkDeviceSize offset, size;
    Access access;
  };
  Resolved resolve(const Arg& a, bool descriptor) const;
  VkBufferView texel_view(const Resolved& r, VkFormat format);
  void begin_if_needed();
  void order(const std::vector<Resolved>& accesses);
  void flush_timestamps();

  Context& ctx_;
  VkCommandBuffer cb_ = VK_NULL_HANDLE;
  bool recording_ = false;
  uint32_t dispatches_ = 0;  // in the command buffer being recorded
  uint32_t barriers_ = 0;
  uint32_t submits_ = 0;
  std::vector<VkDescriptorPool> pools_;
  std::vector<VkBufferView> views_;  // of the texel buffers bound since the last submit
  uint32_t sets_in_pool_ = 0;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  struct Timed {
    std::string label;
    const std::string* pipeline_key;  // owned by the context's pipeline cache, which outlives us
    Work work;
  };
  std::vector<Timed> timed_;  // the dispatches whose timestamps the pending submit writes
  VkQueryPool marks_ = VK_NULL_HANDLE;
  uint32_t marks_written_ = 0;       // since the last take_mark_intervals_ms()
  std::vector<uint64_t> mark_ticks_;  // read back by submit()
};

}  // namespace focustune::gpu
