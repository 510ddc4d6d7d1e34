#pragma once
// Splitting the mapping cameras into clusters, one head each (docs/method.md#clusters):
// hierarchical k-means on camera centres. Start with one cluster and split the largest with
// 2-means until there are N; deterministic given the seed.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace focustune::mapping {

struct Clustering {
  std::vector<uint32_t> cluster_of;     // per camera
  std::vector<Eigen::Vector3d> means;   // per cluster: the mean camera centre (the head's `mean`)
  std::vector<uint32_t> sizes;          // cameras per cluster
};

// Error(InvalidArgument) when clusters is 0 or exceeds the number of cameras.
Clustering cluster_cameras(const std::vector<Eigen::Vector3d>& centres, uint32_t clusters, uint64_t seed);

}  // namespace focustune::mapping
