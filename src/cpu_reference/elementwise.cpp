#include <algorithm>

#include "cpu_reference/elementwise.h"

namespace focustune::cpu_reference {

std::vector<float> add(const std::vector<float>& a, const std::vector<float>& b, bool relu) {
  std::vector<float> c(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    c[i] = a[i] + b[i];
    if (relu) c[i] = std::max(c[i], 0.0f);
  }
  return c;
}

}  // namespace focustune::cpu_reference
