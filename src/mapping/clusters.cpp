#include "mapping/clusters.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

#include "common/error.h"
#include "common/random.h"

namespace focustune::mapping {

namespace {

// 2-means of the points `idx`, k-means++ seeding, Lloyd iterations until no point moves.
// Returns the members of the two halves (both non-empty when the points are not all equal).
std::pair<std::vector<uint32_t>, std::vector<uint32_t>> split(const std::vector<Eigen::Vector3d>& p,
                                                              const std::vector<uint32_t>& idx, CounterRng& rng) {
  Eigen::Vector3d c[2];
  c[0] = p[idx[size_t(rng.uniform() * idx.size()) % idx.size()]];
  // Second seed with probability proportional to the squared distance from the first.
  double total = 0;
  for (uint32_t i : idx) total += (p[i] - c[0]).squaredNorm();
  c[1] = c[0];
  if (total > 0) {
    double pick = rng.uniform() * total;
    for (uint32_t i : idx) {
      pick -= (p[i] - c[0]).squaredNorm();
      if (pick <= 0) {
        c[1] = p[i];
        break;
      }
    }
  }
  std::vector<uint8_t> side(idx.size(), 2);
  for (int iter = 0; iter < 100; ++iter) {
    bool moved = false;
    for (size_t k = 0; k < idx.size(); ++k) {
      const uint8_t s = (p[idx[k]] - c[1]).squaredNorm() < (p[idx[k]] - c[0]).squaredNorm() ? 1 : 0;
      moved |= s != side[k];
      side[k] = s;
    }
    if (!moved) break;
    Eigen::Vector3d sum[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    size_t n[2] = {0, 0};
    for (size_t k = 0; k < idx.size(); ++k) sum[side[k]] += p[idx[k]], ++n[side[k]];
    for (int j = 0; j < 2; ++j)
      if (n[j]) c[j] = sum[j] / double(n[j]);
  }
  std::pair<std::vector<uint32_t>, std::vector<uint32_t>> out;
  for (size_t k = 0; k < idx.size(); ++k) (side[k] ? out.second : out.first).push_back(idx[k]);
  // Identical centres: halve by index so that every cluster still gets cameras.
  if (out.first.empty() || out.second.empty()) {
    out.first.assign(idx.begin(), idx.begin() + idx.size() / 2);
    out.second.assign(idx.begin() + idx.size() / 2, idx.end());
  }
  return out;
}

}  // namespace

Clustering cluster_cameras(const std::vector<Eigen::Vector3d>& centres, uint32_t clusters, uint64_t seed) {
  if (clusters == 0 || clusters > centres.size())
    fail(ErrorCode::InvalidArgument, "clusters: asked for " + std::to_string(clusters) + " clusters of " +
                                         std::to_string(centres.size()) + " cameras");
  std::vector<std::vector<uint32_t>> groups(1);
  groups[0].resize(centres.size());
  std::iota(groups[0].begin(), groups[0].end(), 0u);
  CounterRng rng(seed, 0xc1u);
  while (groups.size() < clusters) {
    // The largest cluster; ties go to the earliest, so the result does not depend on sort details.
    size_t largest = 0;
    for (size_t g = 1; g < groups.size(); ++g)
      if (groups[g].size() > groups[largest].size()) largest = g;
    auto [a, b] = split(centres, groups[largest], rng);
    groups[largest] = std::move(a);
    groups.push_back(std::move(b));
  }
  Clustering out;
  out.cluster_of.assign(centres.size(), 0);
  for (size_t g = 0; g < groups.size(); ++g) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (uint32_t i : groups[g]) {
      out.cluster_of[i] = uint32_t(g);
      sum += centres[i];
    }
    out.means.push_back(sum / double(groups[g].size()));
    out.sizes.push_back(uint32_t(groups[g].size()));
  }
  return out;
}

}  // namespace focustune::mapping
