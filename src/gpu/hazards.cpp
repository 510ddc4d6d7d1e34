#include "gpu/hazards.h"

namespace focustune::gpu {

bool HazardTracker::conflicts(uint64_t buffer, VkDeviceSize offset, VkDeviceSize size, Access access) const {
  auto it = pending_.find(buffer);
  if (it == pending_.end()) return false;
  const VkDeviceSize end = offset + size;
  for (const Range& r : it->second) {
    if (r.end <= offset || end <= r.begin) continue;  // disjoint
    if (r.written || writes(access)) return true;     // RAW, WAW or WAR
  }
  return false;
}

void HazardTracker::record(uint64_t buffer, VkDeviceSize offset, VkDeviceSize size, Access access) {
  auto& ranges = pending_[buffer];
  const bool w = writes(access);
  // Merge with an identical range to keep the list short for the common repeated-binding case.
  for (Range& r : ranges)
    if (r.begin == offset && r.end == offset + size) {
      r.written = r.written || w;
      return;
    }
  ranges.push_back({offset, offset + size, w});
}

}  // namespace focustune::gpu
