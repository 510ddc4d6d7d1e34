#pragma once
// Which clusters' heads a query runs, so that the query's cost stays flat as a scene's clusters
// grow (docs/clusters.md#selection): each cluster scores the best dot product of the query's
// global descriptor (backbone/global_descriptor.h) with its mapping frames' (the map's views),
// and the `top` best clusters run; the pose is then the one of the head with the most inliers,
// as with every head.
#include <cstdint>
#include <vector>

#include "map/map_file.h"

namespace focustune::localize {

// The clusters to run, best first (ties: the lower index). Every cluster, in index order, when
// top is 0 or at least the cluster count, or when there are no views (older maps, ACE's heads).
// Error(InvalidArgument) when the query's size is not the views'.
std::vector<uint32_t> select_clusters(const std::vector<float>& query, const std::vector<map::ClusterViews>& views,
                                      uint32_t clusters, uint32_t top);

}  // namespace focustune::localize
