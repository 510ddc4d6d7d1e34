#include "jobs/map_job.h"

#include <memory>
#include <optional>

#include "common/error.h"
#include "io/backbone_weights_file.h"
#include "jobs/map_debug_files.h"
#include "jobs/map_point_cloud.h"
#include "jobs/scene_inputs.h"
#include "mapping/map_settings.h"

namespace focustune::jobs {

namespace {

void check_named_files(const mapping::MapOptions& o) {
  const auto required = [](const std::string& v, const char* what) {
    if (v.empty()) fail(ErrorCode::InvalidArgument, std::string("map: no ") + what + " given");
  };
  required(o.input.scene, "scene folder");
  required(o.out, "output map file");
  if (!o.backbone.in_memory) required(o.backbone.weights, "backbone weights");
  if (o.sampling.mode == mapping::SamplingMode::Focus && o.input.sfm.empty())
    fail(ErrorCode::InvalidArgument, "map: --sampling focus needs an SfM model (--sfm)");
}

}  // namespace

MapJobStats map_scene(gpu::Context& ctx, const mapping::MapOptions& options) {
  mapping::check_map_options(options);
  check_named_files(options);
  const mapping::MapInputs in = read_map_inputs(options.input, options.sampling.mode, options.clusters, options.seed);
  mapping::MapOptions o = options;
  if (!o.backbone.in_memory) o.backbone.in_memory = io::load_backbone_weights(o.backbone.name, o.backbone.weights);
  std::optional<MapDebugFiles> debug;
  if (!o.debug.dir.empty()) debug.emplace(o.debug);
  MapJobStats st;
  st.mapping = mapping::map_scene(ctx, in, o, debug ? &*debug : nullptr).stats;
  if (o.debug.dir.empty()) return st;
  PointCloudOptions po;
  po.map = o.out;
  po.backbone = o.backbone;
  po.stop_requested = o.stop_requested;
  st.debug_points = write_point_cloud(ctx, in.frames, po, o.debug.dir + "/points.ply");
  return st;
}

}  // namespace focustune::jobs
