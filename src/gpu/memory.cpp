#include "gpu/memory.h"

#include <algorithm>

#include "common/error.h"
#include "gpu/device_info.h"
#include "gpu/vk_check.h"

namespace focustune::gpu {

namespace {
constexpr VkDeviceSize kDefaultBlock = 128ull << 20;

VkDeviceSize align_up(VkDeviceSize v, VkDeviceSize a) { return (v + a - 1) / a * a; }

std::string mib(VkDeviceSize bytes) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  return buf;
}
}  // namespace

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    reset();
    owner_ = other.owner_;
    handle_ = other.handle_;
    size_ = other.size_;
    mapped_ = other.mapped_;
    id_ = other.id_;
    block_ = other.block_;
    block_offset_ = other.block_offset_;
    block_bytes_ = other.block_bytes_;
    name_ = std::move(other.name_);
    other.owner_ = nullptr;
    other.handle_ = VK_NULL_HANDLE;
    other.mapped_ = nullptr;
    other.size_ = 0;
  }
  return *this;
}

void Buffer::reset() {
  if (owner_ && handle_ != VK_NULL_HANDLE) owner_->release(*this);
  owner_ = nullptr;
  handle_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
  size_ = 0;
}

MemoryAllocator::MemoryAllocator(VkPhysicalDevice physical, VkDevice device, const DeviceInfo& info,
                                 uint64_t limit_bytes)
    : device_(device), info_(info), limit_(limit_bytes) {
  vkGetPhysicalDeviceMemoryProperties(physical, &props_);
  block_size_ = std::min<VkDeviceSize>(kDefaultBlock, info.max_memory_allocation_size);
  // Under a small limit, whole 128 MiB blocks would waste most of it on the first small buffer.
  if (limit_) block_size_ = std::min<VkDeviceSize>(block_size_, std::max<VkDeviceSize>(1ull << 20, limit_ / 16));
}

MemoryAllocator::~MemoryAllocator() {
  for (auto& b : blocks_)
    if (b) vkFreeMemory(device_, b->memory, nullptr);
}

uint32_t MemoryAllocator::find_memory_type(uint32_t type_bits, MemoryUsage usage) const {
  // Preference lists, best first; the first type allowed by the buffer wins.
  std::vector<VkMemoryPropertyFlags> wanted;
  const VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  if (usage == MemoryUsage::Device) {
    // Device-local and host-visible (unified memory, lavapipe) lets uploads skip staging.
    wanted = {VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | host, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, host};
  } else {
    wanted = {host | VK_MEMORY_PROPERTY_HOST_CACHED_BIT, host};
  }
  for (VkMemoryPropertyFlags flags : wanted)
    for (uint32_t i = 0; i < props_.memoryTypeCount; ++i)
      if ((type_bits & (1u << i)) && (props_.memoryTypes[i].propertyFlags & flags) == flags) return i;
  fail(ErrorCode::Unsupported, "no suitable Vulkan memory type for buffers on this device");
}

uint32_t MemoryAllocator::new_block(uint32_t type, VkDeviceSize size, bool dedicated, const std::string& name) {
  if (stats_.device_memory_allocations >= info_.max_memory_allocation_count)
    fail(ErrorCode::OutOfMemory, "buffer '" + name + "': the device allows only " +
                                     std::to_string(info_.max_memory_allocation_count) + " memory allocations");
  if (limit_ && stats_.reserved_bytes + size > limit_)
    fail(ErrorCode::OutOfMemory, "buffer '" + name + "': could not allocate " + mib(size) + " of GPU memory: " +
                                     mib(stats_.reserved_bytes) + " of the memory limit of " + mib(limit_) +
                                     " are in use (--memory-limit, FOCUSTUNE_MEMORY_LIMIT)");
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = size;
  ai.memoryTypeIndex = type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkResult r = vkAllocateMemory(device_, &ai, nullptr, &memory);
  if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
    fail(ErrorCode::OutOfMemory, "buffer '" + name + "': could not allocate " + mib(size) +
                                     " of GPU memory (" + std::to_string(stats_.reserved_bytes >> 20) +
                                     " MiB already in use)");
  FT_VK(r);
  auto block = std::make_unique<Block>();
  block->memory = memory;
  block->type = type;
  block->size = size;
  block->dedicated = dedicated;
  block->free[0] = size;
  if (props_.memoryTypes[type].propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) {
    VkResult mr = vkMapMemory(device_, memory, 0, VK_WHOLE_SIZE, 0, &block->mapped);
    if (mr != VK_SUCCESS) {
      vkFreeMemory(device_, memory, nullptr);
      FT_VK(mr);
    }
  }
  stats_.device_memory_allocations++;
  stats_.reserved_bytes += size;
  stats_.peak_reserved_bytes = std::max(stats_.peak_reserved_bytes, stats_.reserved_bytes);
  for (uint32_t i = 0; i < blocks_.size(); ++i)
    if (!blocks_[i]) {
      blocks_[i] = std::move(block);
      return i;
    }
  blocks_.push_back(std::move(block));
  return static_cast<uint32_t>(blocks_.size() - 1);
}

Buffer MemoryAllocator::create_buffer(VkDeviceSize bytes, MemoryUsage usage, const std::string& name) {
  if (bytes == 0) bytes = 4;  // zero-sized buffers are invalid in Vulkan; keep callers simple
  if (bytes > info_.max_memory_allocation_size)
    fail(ErrorCode::InvalidArgument, "buffer '" + name + "' of " + mib(bytes) +
                                         " exceeds the device's maxMemoryAllocationSize (" +
                                         mib(info_.max_memory_allocation_size) + "); split it into chunks");
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = bytes;
  bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
             VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer handle = VK_NULL_HANDLE;
  FT_VK(vkCreateBuffer(device_, &bi, nullptr, &handle));

  try {
    VkMemoryRequirements req{};
    vkGetBufferMemoryRequirements(device_, handle, &req);
    const VkDeviceSize alignment = std::max<VkDeviceSize>(req.alignment, info_.min_storage_buffer_offset_alignment);
    const VkDeviceSize need = align_up(req.size, alignment);
    const uint32_t type = find_memory_type(req.memoryTypeBits, usage);

    uint32_t block_index = UINT32_MAX;
    VkDeviceSize offset = 0;
    if (need > block_size_ / 2) {
      block_index = new_block(type, need, true, name);
      offset = 0;
    } else {
      for (uint32_t i = 0; i < blocks_.size() && block_index == UINT32_MAX; ++i) {
        Block* b = blocks_[i].get();
        if (!b || b->dedicated || b->type != type) continue;
        for (auto it = b->free.begin(); it != b->free.end(); ++it) {
          const VkDeviceSize start = align_up(it->first, alignment);
          if (start + need <= it->first + it->second) {
            block_index = i;
            offset = start;
            break;
          }
        }
      }
      if (block_index == UINT32_MAX) {
        block_index = new_block(type, block_size_, false, name);
        offset = 0;
      }
    }

    Block& b = *blocks_[block_index];
    // Carve [offset, offset + need) out of the free range that holds it.
    auto it = b.free.upper_bound(offset);
    --it;
    const VkDeviceSize range_start = it->first, range_end = it->first + it->second;
    b.free.erase(it);
    if (offset > range_start) b.free[range_start] = offset - range_start;
    if (offset + need < range_end) b.free[offset + need] = range_end - (offset + need);
    b.used += need;

    VkResult br = vkBindBufferMemory(device_, handle, b.memory, offset);
    if (br != VK_SUCCESS) {
      b.free[offset] = need;  // not coalesced: harmless, rare path
      b.used -= need;
      FT_VK(br);
    }

    Buffer out;
    out.owner_ = this;
    out.handle_ = handle;
    out.size_ = bytes;
    out.mapped_ = b.mapped ? static_cast<char*>(b.mapped) + offset : nullptr;
    out.id_ = next_id_++;
    out.block_ = block_index;
    out.block_offset_ = offset;
    out.block_bytes_ = need;
    out.name_ = name;
    stats_.used_bytes += need;
    stats_.peak_used_bytes = std::max(stats_.peak_used_bytes, stats_.used_bytes);
    stats_.live_buffers++;
    return out;
  } catch (...) {
    vkDestroyBuffer(device_, handle, nullptr);
    throw;
  }
}

void MemoryAllocator::release(Buffer& buffer) {
  vkDestroyBuffer(device_, buffer.handle_, nullptr);
  Block& b = *blocks_[buffer.block_];
  VkDeviceSize off = buffer.block_offset_, len = buffer.block_bytes_;
  b.used -= len;
  stats_.used_bytes -= len;
  stats_.live_buffers--;
  // Insert and coalesce with neighbours.
  auto next = b.free.lower_bound(off);
  if (next != b.free.end() && off + len == next->first) {
    len += next->second;
    next = b.free.erase(next);
  }
  if (next != b.free.begin()) {
    auto prev = std::prev(next);
    if (prev->first + prev->second == off) {
      off = prev->first;
      len += prev->second;
      b.free.erase(prev);
    }
  }
  b.free[off] = len;
  if (b.used == 0) {
    // Keep memory bounded: return empty blocks to the driver.
    vkFreeMemory(device_, b.memory, nullptr);
    stats_.device_memory_allocations--;
    stats_.reserved_bytes -= b.size;
    blocks_[buffer.block_].reset();
  }
}

MemoryStats MemoryAllocator::stats() const { return stats_; }

}  // namespace focustune::gpu
