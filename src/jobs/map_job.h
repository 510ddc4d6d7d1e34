#pragma once
// `focustune map` as a job: the inputs read from files (scene_inputs.h) and the weights from
// their file, the mapping itself (mapping/map_scene.h) with --debug-dir's pictures
// (map_debug_files.h), then, with a debug folder, the learnt point cloud of the map just written
// (map_point_cloud.h), which localizes mapping frames with it and so needs the localization layer
// that mapping never sees.
#include <cstdint>

#include "gpu/context.h"
#include "mapping/map_plan.h"
#include "mapping/map_scene.h"

namespace focustune::jobs {

struct MapJobStats {
  mapping::MapStats mapping;
  uint64_t debug_points = 0;  // in points.ply (with a debug folder)
};

// Error(InvalidArgument) when no scene folder, map file, weights or (for focus sampling) SfM
// model is named; the readers' errors naming the file; then mapping::map_scene's.
// Error(Interrupted) from the point cloud leaves the map written. With options.part.plan, `plan`
// is that plan, read (and its settings applied to `options`) by the caller: the scene must be the
// plan's (Error(InvalidArgument) otherwise, as for weights other than the plan's) and one cluster
// is mapped into a part map.
MapJobStats map_scene(gpu::Context& ctx, const mapping::MapOptions& options, const mapping::MapPlan* plan = nullptr);

}  // namespace focustune::jobs
