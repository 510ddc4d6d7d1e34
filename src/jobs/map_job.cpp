#include "jobs/map_job.h"

#include <memory>
#include <optional>

#include "backbone/backbone.h"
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

// A part of a plan: the plan's scene and clustering, and its weights.
void use_plan(const mapping::MapPlan* plan, const mapping::MapOptions& o, mapping::MapInputs& in) {
  if (o.part.plan.empty()) return;
  if (!plan) fail(ErrorCode::Internal, "map: --plan " + o.part.plan + " without the plan read");
  mapping::use_plan_clustering(*plan, o.part.plan, in);
  const uint64_t hash = backbone::weights_hash(*o.backbone.in_memory);
  if (hash != plan->backbone_hash)
    fail(ErrorCode::InvalidArgument, "map: " + o.backbone.weights + " are not the " + o.backbone.name +
                                         " weights " + o.part.plan + " was made with (weights hash " +
                                         std::to_string(hash) + ", the plan's " + std::to_string(plan->backbone_hash) +
                                         "): every part of a plan needs the same weights");
}

}  // namespace

MapJobStats map_scene(gpu::Context& ctx, const mapping::MapOptions& options, const mapping::MapPlan* plan) {
  mapping::check_map_options(options);
  check_named_files(options);
  mapping::MapInputs in = read_map_inputs(options.input, options.sampling.mode, options.clusters, options.seed);
  mapping::MapOptions o = options;
  if (!o.backbone.in_memory) o.backbone.in_memory = io::load_backbone_weights(o.backbone.name, o.backbone.weights);
  use_plan(plan, o, in);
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
