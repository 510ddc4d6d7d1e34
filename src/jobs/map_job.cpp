#include "jobs/map_job.h"

#include "jobs/map_point_cloud.h"
#include "mapping/map_inputs.h"

namespace focustune::jobs {

MapJobStats map_scene(gpu::Context& ctx, const mapping::MapOptions& o) {
  MapJobStats st;
  st.mapping = mapping::map_scene(ctx, o);
  if (o.debug.dir.empty()) return st;
  PointCloudOptions po;
  po.map = o.out;
  po.backbone = o.backbone;
  po.stop_requested = o.stop_requested;
  st.debug_points = write_point_cloud(ctx, mapping::read_mapping_frames(o.input), po, o.debug.dir + "/points.ply");
  return st;
}

}  // namespace focustune::jobs
