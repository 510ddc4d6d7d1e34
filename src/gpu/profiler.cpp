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

void Profiler::print(std::ostream& os) const {
  std::vector<std::pair<std::string, Entry>> rows(entries_.begin(), entries_.end());
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.second.total_ms > b.second.total_ms; });
  const double total = total_ms();
  char line[256];
  std::snprintf(line, sizeof(line), "%-28s %8s %12s %10s %7s\n", "kernel", "calls", "total ms", "mean ms", "share");
  os << line;
  for (const auto& [name, e] : rows) {
    std::snprintf(line, sizeof(line), "%-28s %8llu %12.3f %10.4f %6.1f%%\n", name.c_str(),
                  static_cast<unsigned long long>(e.count), e.total_ms, e.total_ms / double(e.count),
                  total > 0 ? 100.0 * e.total_ms / total : 0.0);
    os << line;
  }
  std::snprintf(line, sizeof(line), "%-28s %8s %12.3f\n", "total", "", total);
  os << line;
}

}  // namespace focustune::gpu
