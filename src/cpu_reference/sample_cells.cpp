#include "cpu_reference/sample_cells.h"

#include "common/random32.h"

namespace focustune::cpu_reference {

std::vector<uint32_t> sample_cells(const std::vector<uint32_t>& mask, uint32_t samples, const mapping::SamplingKey& key) {
  std::vector<uint32_t> list;
  for (uint32_t c = 0; c < mask.size(); ++c)
    if (mask[c]) list.push_back(c);
  const uint32_t n = uint32_t(list.size());
  std::vector<uint32_t> out;
  if (n == 0) return out;
  const uint32_t k = rng32_key(key.seed, key.stream);
  for (uint32_t s = 0; s < samples; ++s)
    out.push_back(list[n >= samples ? rng32_permute(k, s, n) : rng32_draw(k, s) % n]);
  return out;
}

}  // namespace focustune::cpu_reference
