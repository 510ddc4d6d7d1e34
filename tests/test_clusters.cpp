// Hierarchical 2-means on camera centres.
#include <gtest/gtest.h>

#include <algorithm>

#include "common/error.h"
#include "common/random.h"
#include "mapping/clusters.h"

namespace focustune::test {
namespace {

// Cameras scattered around well-separated blob centres.
std::vector<Eigen::Vector3d> blobs(const std::vector<Eigen::Vector3d>& centres, size_t per, uint64_t seed) {
  CounterRng r(seed);
  std::vector<Eigen::Vector3d> p;
  for (size_t k = 0; k < per; ++k)
    for (const auto& c : centres) p.push_back(c + 0.3 * Eigen::Vector3d(r.uniform() - 0.5, r.uniform() - 0.5, r.uniform() - 0.5));
  return p;
}

TEST(Clusters, SeparatedBlobsAreRecoveredWithTheirMeans) {
  const std::vector<Eigen::Vector3d> c{{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {10, 10, 5}};
  const auto p = blobs(c, 25, 1);
  const auto out = mapping::cluster_cameras(p, 4, 2089);
  ASSERT_EQ(out.means.size(), 4u);
  // Every blob lands in exactly one cluster, whose mean is near the blob's centre.
  for (size_t b = 0; b < c.size(); ++b) {
    const uint32_t k = out.cluster_of[b];
    for (size_t i = b; i < p.size(); i += c.size()) EXPECT_EQ(out.cluster_of[i], k);
    EXPECT_LT((out.means[k] - c[b]).norm(), 0.15);
    EXPECT_EQ(out.sizes[k], 25u);
  }
}

TEST(Clusters, SplitsTheLargestFirstAndIsDeterministic) {
  // A big blob of 60 and a small one of 20: two clusters separate them; a third splits the big one.
  std::vector<Eigen::Vector3d> p = blobs({{0, 0, 0}}, 60, 2);
  for (auto& q : blobs({{20, 0, 0}}, 20, 3)) p.push_back(q);
  auto two = mapping::cluster_cameras(p, 2, 2089);
  EXPECT_EQ(std::min(two.sizes[0], two.sizes[1]), 20u);
  auto three = mapping::cluster_cameras(p, 3, 2089);
  // The small blob stays whole; the two halves of the big one share its 60 cameras.
  const auto small = std::find(three.sizes.begin(), three.sizes.end(), 20u);
  ASSERT_NE(small, three.sizes.end());
  EXPECT_EQ(three.sizes[0] + three.sizes[1] + three.sizes[2] - 20u, 60u);
  for (size_t i = 60; i < p.size(); ++i) EXPECT_EQ(three.cluster_of[i], uint32_t(small - three.sizes.begin()));
  EXPECT_EQ(mapping::cluster_cameras(p, 3, 2089).cluster_of, three.cluster_of);
  const auto one = mapping::cluster_cameras(p, 1, 2089);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& q : p) mean += q;
  EXPECT_LT((one.means[0] - mean / double(p.size())).norm(), 1e-12);
}

TEST(Clusters, DegenerateInputs) {
  const std::vector<Eigen::Vector3d> same(6, Eigen::Vector3d(1, 2, 3));
  const auto out = mapping::cluster_cameras(same, 3, 2089);
  for (uint32_t n : out.sizes) EXPECT_GE(n, 1u);
  EXPECT_THROW(mapping::cluster_cameras(same, 0, 2089), Error);
  EXPECT_THROW(mapping::cluster_cameras(same, 7, 2089), Error);
}

}  // namespace
}  // namespace focustune::test
