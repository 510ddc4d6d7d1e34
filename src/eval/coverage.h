#pragma once
// How well the mapping cameras cover each query: relocalization fails mostly on queries far from
// every mapping view, so a validation split is only a fair stand-in for the real queries when its
// queries lie as far from the mapping cameras as those do (tools/compare_poses.py measures the
// same two figures).
#include <cstddef>
#include <vector>

#include "geometry/camera.h"

namespace focustune::eval {

// Mapping cameras within this distance of a query count as seeing its part of the scene.
constexpr double kNearCameraMetres = 0.25;

struct QueryCoverage {
  double nearest_camera_m = 0;  // distance between the camera centres
  // The smallest angle between the query's optical axis and that of a mapping camera within
  // kNearCameraMetres; 180 when there is none.
  double view_gap_deg = 180;
};

struct CoverageSummary {
  size_t queries = 0;
  double median_nearest_camera_m = 0, median_view_gap_deg = 0;
  double pct_without_near_camera = 0;  // percent of queries with no mapping camera within 0.25 m
};

// Camera-to-world poses. Error(InvalidArgument) when `mapping` is empty.
std::vector<QueryCoverage> query_coverage(const std::vector<geometry::Pose>& mapping,
                                          const std::vector<geometry::Pose>& queries);

// Medians as common/statistics.h takes them (element n/2 of the sorted values).
CoverageSummary summarize_coverage(const std::vector<QueryCoverage>& coverage);

}  // namespace focustune::eval
