#pragma once
// Device memory: buffers sub-allocated from a few large VkDeviceMemory blocks, because drivers cap
// the number of allocations (maxMemoryAllocationCount can be 4096) and each one is slow.
// Each Buffer still gets its own VkBuffer, so hazard tracking and descriptor ranges are per buffer.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace focustune::gpu {

struct DeviceInfo;
class MemoryAllocator;

enum class MemoryUsage {
  Device,    // used by kernels; device-local, mapped directly when the device shares host memory
  Staging,   // host-visible, coherent: uploads and downloads on devices with separate memory
};

class Buffer {
 public:
  Buffer() = default;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  Buffer(Buffer&& other) noexcept { *this = std::move(other); }
  Buffer& operator=(Buffer&& other) noexcept;
  ~Buffer() { reset(); }

  void reset();
  bool valid() const { return handle_ != VK_NULL_HANDLE; }
  VkBuffer handle() const { return handle_; }
  VkDeviceSize size() const { return size_; }
  // Non-null when the memory is host-visible (and then also coherent).
  void* mapped() const { return mapped_; }
  // Unique for the lifetime of the process: Vulkan may reuse handles, hazard tracking must not.
  uint64_t id() const { return id_; }
  const std::string& name() const { return name_; }

 private:
  friend class MemoryAllocator;
  MemoryAllocator* owner_ = nullptr;
  VkBuffer handle_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
  uint64_t id_ = 0;
  uint32_t block_ = 0;
  VkDeviceSize block_offset_ = 0;
  VkDeviceSize block_bytes_ = 0;
  std::string name_;
};

struct MemoryStats {
  uint64_t device_memory_allocations = 0;  // live vkAllocateMemory calls
  uint64_t reserved_bytes = 0;             // bytes in those allocations
  uint64_t used_bytes = 0;                 // bytes handed out to live buffers
  uint64_t live_buffers = 0;
  // The most reserved and used at any time since the allocator was made: what a run needed of
  // the device (`map --json` peak_device_bytes; --memory-limit caps reserved_bytes).
  uint64_t peak_reserved_bytes = 0;
  uint64_t peak_used_bytes = 0;
};

class MemoryAllocator {
 public:
  // limit_bytes > 0 caps the bytes reserved from the driver (ContextOptions::memory_limit).
  MemoryAllocator(VkPhysicalDevice physical, VkDevice device, const DeviceInfo& info, uint64_t limit_bytes = 0);
  ~MemoryAllocator();
  MemoryAllocator(const MemoryAllocator&) = delete;
  MemoryAllocator& operator=(const MemoryAllocator&) = delete;

  // Throws Error(OutOfMemory) naming `name` and the bytes asked for when the memory is not there,
  // and Error(InvalidArgument) when one buffer would exceed maxMemoryAllocationSize.
  Buffer create_buffer(VkDeviceSize bytes, MemoryUsage usage, const std::string& name);
  MemoryStats stats() const;
  VkDeviceSize block_size() const { return block_size_; }
  uint64_t limit() const { return limit_; }

 private:
  friend class Buffer;
  struct Block {
    VkDeviceMemory memory = VK_NULL_HANDLE;
    uint32_t type = 0;
    VkDeviceSize size = 0;
    void* mapped = nullptr;
    bool dedicated = false;
    std::map<VkDeviceSize, VkDeviceSize> free;  // offset -> size, coalesced
    VkDeviceSize used = 0;
  };
  uint32_t find_memory_type(uint32_t type_bits, MemoryUsage usage) const;
  uint32_t new_block(uint32_t type, VkDeviceSize size, bool dedicated, const std::string& name);
  void release(Buffer& buffer);

  VkDevice device_;
  VkPhysicalDeviceMemoryProperties props_{};
  const DeviceInfo& info_;
  VkDeviceSize block_size_;
  uint64_t limit_ = 0;
  std::vector<std::unique_ptr<Block>> blocks_;  // index = Buffer::block_; null slots are reused
  uint64_t next_id_ = 1;
  MemoryStats stats_;
};

}  // namespace focustune::gpu
