#pragma once
// Per-kernel GPU time from timestamp queries, accumulated by label (the kernel variant name).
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
  };
  void add(const std::string& label, double ms) {
    Entry& e = entries_[label];
    e.count++;
    e.total_ms += ms;
  }
  const std::map<std::string, Entry>& entries() const { return entries_; }
  void clear() { entries_.clear(); }
  double total_ms() const;
  // A table: kernel, calls, total ms, mean ms, share; sorted by total time.
  void print(std::ostream& os) const;

 private:
  std::map<std::string, Entry> entries_;
};

}  // namespace focustune::gpu
