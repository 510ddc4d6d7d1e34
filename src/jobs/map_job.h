#pragma once
// `focustune map` as a job: the mapping itself (mapping/map_scene.h), then, with a debug folder,
// the learnt point cloud of the map just written (map_point_cloud.h), which localizes mapping
// frames with it and so needs the localization layer that mapping never sees.
#include <cstdint>

#include "gpu/context.h"
#include "mapping/map_scene.h"

namespace focustune::jobs {

struct MapJobStats {
  mapping::MapStats mapping;
  uint64_t debug_points = 0;  // in points.ply (with a debug folder)
};

// Errors as mapping::map_scene reports them; Error(Interrupted) from the point cloud leaves the
// map written.
MapJobStats map_scene(gpu::Context& ctx, const mapping::MapOptions& options);

}  // namespace focustune::jobs
