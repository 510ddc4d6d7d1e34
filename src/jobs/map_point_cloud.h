#pragma once
// `map --debug-dir`: points.ply, what the trained heads learnt as a coloured point cloud. Made
// after the map is written, from the file: the map is run through the Localizer (the path `eval`
// takes) on evenly spaced mapping frames, and debug/point_cloud.h keeps the cells that reproject
// under each frame's ground-truth pose. Mapping itself never localizes; this layer sits above both.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "backbone/backbone.h"
#include "gpu/context.h"
#include "scene/dataset.h"

namespace focustune::jobs {

struct PointCloudOptions {
  std::string map;                     // the map file
  backbone::BackboneOptions backbone;  // its weights and precision (the map names the backbone)
  uint32_t frames = 30;      // at most this many, evenly spaced over the dataset
  double threshold_px = 10;  // ACE's RANSAC inlier threshold
  // Polled per frame; true stops with Error(Interrupted) (the map is already written by then).
  std::function<bool()> stop_requested;
};

// Indices of at most `count` of n frames, evenly spaced, the first included.
std::vector<size_t> spaced_frames(size_t n, size_t count);

// Writes the PLY and returns its number of points.
uint64_t write_point_cloud(gpu::Context& ctx, const scene::Dataset& frames, const PointCloudOptions& options,
                           const std::string& path);

}  // namespace focustune::jobs
