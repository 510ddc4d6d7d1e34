#include "jobs/plan_job.h"

#include <utility>

#include "backbone/backbone.h"
#include "common/error.h"
#include "io/backbone_weights_file.h"
#include "jobs/scene_inputs.h"
#include "map/map_file.h"
#include "mapping/map_settings.h"

namespace focustune::jobs {

mapping::MapPlan plan_scene(const mapping::MapOptions& o, const std::string& plan_path) {
  mapping::check_map_options(o);
  if (o.input.scene.empty()) fail(ErrorCode::InvalidArgument, "plan: no scene folder given");
  if (o.sampling.mode == mapping::SamplingMode::Focus && o.input.sfm.empty())
    fail(ErrorCode::InvalidArgument, "plan: --sampling focus needs an SfM model (--sfm)");
  const mapping::MapInputs in = read_map_inputs(o.input, o.sampling.mode, o.clusters, o.seed);
  const auto weights = o.backbone.in_memory ? o.backbone.in_memory
                                            : io::load_backbone_weights(o.backbone.name, o.backbone.weights);
  const mapping::MapPlan plan = mapping::make_map_plan(o, in, backbone::weights_hash(*weights));
  mapping::write_map_plan(plan_path, plan);
  return plan;
}

mapping::MergeStats merge_part_files(const std::string& plan_path, const std::vector<std::string>& part_paths,
                                     const std::string& map_path) {
  const mapping::MapPlan plan = mapping::read_map_plan(plan_path);
  std::vector<mapping::NamedPart> parts;
  for (const std::string& p : part_paths) parts.push_back({p, map::read_map(p)});
  mapping::MergeStats stats;
  const map::Map merged = mapping::merge_parts(plan, plan_path, std::move(parts), &stats);
  map::write_map(map_path, merged);
  return stats;
}

}  // namespace focustune::jobs
