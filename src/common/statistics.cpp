#include "common/statistics.h"

#include <algorithm>

namespace focustune {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace focustune
