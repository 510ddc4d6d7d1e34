#include "jobs/map_job.h"

#include "io/ace_dataset.h"
#include "jobs/map_point_cloud.h"

namespace focustune::jobs {

MapJobStats map_scene(gpu::Context& ctx, const mapping::MapOptions& o) {
  MapJobStats st;
  st.mapping = mapping::map_scene(ctx, o);
  if (o.debug_dir.empty()) return st;
  io::Dataset scene = io::read_ace_split(o.scene);
  if (o.max_frames > 0 && scene.frames.size() > o.max_frames) scene.frames.resize(o.max_frames);
  PointCloudOptions po;
  po.map = o.out;
  po.weights = o.weights;
  po.activations = o.activations;
  po.stop_requested = o.stop_requested;
  st.debug_points = write_point_cloud(ctx, scene, po, o.debug_dir + "/points.ply");
  return st;
}

}  // namespace focustune::jobs
