#include "eval/coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "common/statistics.h"

namespace focustune::eval {

std::vector<QueryCoverage> query_coverage(const std::vector<geometry::Pose>& mapping,
                                          const std::vector<geometry::Pose>& queries) {
  if (mapping.empty()) fail(ErrorCode::InvalidArgument, "query_coverage: no mapping cameras");
  constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;
  std::vector<QueryCoverage> out;
  out.reserve(queries.size());
  for (const geometry::Pose& q : queries) {
    QueryCoverage c;
    c.nearest_camera_m = std::numeric_limits<double>::infinity();
    const Eigen::Vector3d centre = q.topRightCorner<3, 1>(), axis = q.block<3, 1>(0, 2);
    for (const geometry::Pose& m : mapping) {
      const double distance = (m.topRightCorner<3, 1>() - centre).norm();
      c.nearest_camera_m = std::min(c.nearest_camera_m, distance);
      if (distance < kNearCameraMetres) {
        const double cosine = std::clamp(axis.dot(m.block<3, 1>(0, 2)), -1.0, 1.0);
        c.view_gap_deg = std::min(c.view_gap_deg, std::acos(cosine) * kDegreesPerRadian);
      }
    }
    out.push_back(c);
  }
  return out;
}

CoverageSummary summarize_coverage(const std::vector<QueryCoverage>& coverage) {
  CoverageSummary s;
  s.queries = coverage.size();
  if (coverage.empty()) return s;
  std::vector<double> nearest, gap;
  size_t without = 0;
  for (const QueryCoverage& c : coverage) {
    nearest.push_back(c.nearest_camera_m);
    gap.push_back(c.view_gap_deg);
    without += c.nearest_camera_m >= kNearCameraMetres;
  }
  s.median_nearest_camera_m = median(std::move(nearest));
  s.median_view_gap_deg = median(std::move(gap));
  s.pct_without_near_camera = 100.0 * static_cast<double>(without) / static_cast<double>(coverage.size());
  return s;
}

}  // namespace focustune::eval
