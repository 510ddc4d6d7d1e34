#pragma once
// Hazard tracking (ncnn-style): every dispatch and copy declares which buffer ranges it reads and
// writes; a barrier goes in only where a later command touches a range that an earlier one, not yet
// ordered by a barrier, wrote (read-after-write, write-after-write) or read (write-after-read).
// The state lives in the Context, not in one Stream, because all Streams share the one queue and a
// pipeline barrier orders everything earlier in submission order.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace focustune::gpu {

enum class Access : uint8_t { Read = 1, Write = 2, ReadWrite = 3 };

inline bool reads(Access a) { return static_cast<uint8_t>(a) & 1; }
inline bool writes(Access a) { return static_cast<uint8_t>(a) & 2; }

class HazardTracker {
 public:
  // Would this access race with an access recorded since the last barrier?
  bool conflicts(uint64_t buffer, VkDeviceSize offset, VkDeviceSize size, Access access) const;
  void record(uint64_t buffer, VkDeviceSize offset, VkDeviceSize size, Access access);
  // A barrier ordering all recorded work before all later work has been recorded.
  void clear() { pending_.clear(); }
  bool empty() const { return pending_.empty(); }

 private:
  struct Range {
    VkDeviceSize begin, end;
    bool written;
  };
  std::unordered_map<uint64_t, std::vector<Range>> pending_;
};

}  // namespace focustune::gpu
