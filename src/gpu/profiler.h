#pragma once
// Per-kernel GPU time from timestamp queries, with the work each call did (gpu::Work),
// accumulated by label (the kernel variant name).
#include <cstdint>
#include <map>
#include <ostream>
#include <string>

namespace focustune::gpu {

class Profiler {
 public:
  struct Entry {
    uint64_t count = 0;
    double total_ms = 0.0;
    double flops = 0.0, bytes = 0.0;  // summed over the calls (gpu::Work)
    // The first call's time: where a driver compiles at first dispatch (lavapipe's JIT), its
    // excess over the mean is the compile.
    double first_ms = 0.0;
  };
  // `pipeline`: the pipeline's key (gpu::Pipeline::key), whose first dispatch is kept apart.
  void add(const std::string& label, double ms, double flops = 0, double bytes = 0, const std::string& pipeline = {}) {
    if (!pipeline.empty()) first_dispatch_ms_.emplace(pipeline, ms);
    Entry& e = entries_[label];
    if (e.count == 0) e.first_ms = ms;
    e.count++;
    e.total_ms += ms;
    e.flops += flops;
    e.bytes += bytes;
  }
  const std::map<std::string, Entry>& entries() const { return entries_; }
  // The GPU time of each pipeline's first dispatch, by key: on a driver that compiles at first
  // dispatch (lavapipe's JIT, per variant of a kernel) its excess over the later calls is that
  // variant's compile. Negative when the pipeline was never dispatched with timestamps.
  double first_dispatch_ms(const std::string& pipeline) const {
    const auto it = first_dispatch_ms_.find(pipeline);
    return it == first_dispatch_ms_.end() ? -1.0 : it->second;
  }
  // Those first dispatches summed over every pipeline dispatched with timestamps.
  double first_dispatch_total_ms() const;
  void clear() {
    entries_.clear();
    first_dispatch_ms_.clear();
  }
  double total_ms() const;
  // A table sorted by total time: kernel, calls, total ms, mean ms, first call ms, share, then the roofline
  // columns: MFLOP and MB per call and the achieved GFLOP/s and GB/s ("-" where a kernel counts
  // no FLOPs). Measured against the device's peaks they say how far each kernel is from them.
  void print(std::ostream& os) const;

 private:
  std::map<std::string, Entry> entries_;
  std::map<std::string, double> first_dispatch_ms_;
};

}  // namespace focustune::gpu
