#include "localize/cluster_selection.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

#include "common/error.h"

namespace focustune::localize {

std::vector<uint32_t> select_clusters(const std::vector<float>& query, const std::vector<map::ClusterViews>& views,
                                      uint32_t clusters, uint32_t top) {
  std::vector<uint32_t> order(clusters);
  std::iota(order.begin(), order.end(), 0u);
  if (top == 0 || top >= clusters || views.size() != clusters) return order;
  std::vector<double> score(clusters, -std::numeric_limits<double>::infinity());
  for (uint32_t c = 0; c < clusters; ++c) {
    const map::ClusterViews& v = views[c];
    if (v.dims != query.size())
      fail(ErrorCode::InvalidArgument, "localize: a " + std::to_string(query.size()) + "-d query descriptor for " +
                                           std::to_string(v.dims) + "-d views");
    for (size_t f = 0; f < v.frames(); ++f) {
      double dot = 0;
      for (uint32_t d = 0; d < v.dims; ++d) dot += double(query[d]) * v.descriptors[f * v.dims + d];
      score[c] = std::max(score[c], dot);
    }
  }
  std::stable_sort(order.begin(), order.end(), [&score](uint32_t a, uint32_t b) { return score[a] > score[b]; });
  order.resize(top);
  return order;
}

}  // namespace focustune::localize
