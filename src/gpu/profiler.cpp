#include "gpu/profiler.h"

#include <algorithm>
#include <cstdio>
#include <vector>

namespace focustune::gpu {

double Profiler::total_ms() const {
  double t = 0;
  for (const auto& [k, e] : entries_) t += e.total_ms;
  return t;
}

double Profiler::first_dispatch_total_ms() const {
  double t = 0;
  for (const auto& [key, ms] : first_dispatch_ms_) t += ms;
  return t;
}

void Profiler::print(std::ostream& os) const {
  std::vector<std::pair<std::string, Entry>> rows(entries_.begin(), entries_.end());
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.second.total_ms > b.second.total_ms; });
  const double total = total_ms();
  char line[320];
  std::snprintf(line, sizeof(line), "%-28s %8s %12s %10s %10s %7s %11s %10s %9s %8s\n", "kernel", "calls", "total ms",
                "mean ms", "first ms", "share", "MFLOP/call", "MB/call", "GFLOP/s", "GB/s");
  os << line;
  for (const auto& [name, e] : rows) {
    const double calls = double(e.count), seconds = e.total_ms * 1e-3;
    char mflop[16] = "-", gflops[16] = "-", mb[16] = "-", gbs[16] = "-";
    if (e.flops > 0) {
      std::snprintf(mflop, sizeof mflop, "%.3g", e.flops / calls * 1e-6);
      if (seconds > 0) std::snprintf(gflops, sizeof gflops, "%.2f", e.flops / seconds * 1e-9);
    }
    if (e.bytes > 0) {
      std::snprintf(mb, sizeof mb, "%.3g", e.bytes / calls * 1e-6);
      if (seconds > 0) std::snprintf(gbs, sizeof gbs, "%.2f", e.bytes / seconds * 1e-9);
    }
    std::snprintf(line, sizeof(line), "%-28s %8llu %12.3f %10.4f %10.3f %6.1f%% %11s %10s %9s %8s\n", name.c_str(),
                  static_cast<unsigned long long>(e.count), e.total_ms, e.total_ms / calls, e.first_ms,
                  total > 0 ? 100.0 * e.total_ms / total : 0.0, mflop, mb, gflops, gbs);
    os << line;
  }
  std::snprintf(line, sizeof(line), "%-28s %8s %12.3f\n", "total", "", total);
  os << line;
}

}  // namespace focustune::gpu
