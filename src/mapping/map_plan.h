#pragma once
// A mapping plan (`focustune plan`): a scene's clusters decided once, with every setting their
// heads share, so that each head can be mapped by a job of its own on any machine
// (`focustune map --plan PLAN --cluster I`, a Slurm array task, a Kubernetes index) and the part
// maps joined by `focustune merge` (merge_parts.h) into the map one process would have written
// with `--clusters N`. A text file (docs/clusters.md#plans):
//
//   focustune-plan 1
//   id 16 hex digits              the FNV-1a hash of everything below it, as this file writes it
//   clusters N | frames F | scene_fingerprint H | backbone_hash B
//   setting NAME VALUE            every setting map_settings.h marks kPlan, exact
//   cluster I FRAMES MX MY MZ     per cluster: its frame count and mean camera centre (17 digits)
//   frame I NAME                  per mapping frame, in the split's order: its cluster
//
// A part carries the plan's id; a plan made again from a changed scene or other settings has
// another id, so its parts cannot be mixed with the old ones.
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "mapping/clusters.h"
#include "mapping/map_inputs.h"
#include "mapping/map_options.h"
#include "scene/dataset.h"
#include "scene/sfm_model.h"

namespace focustune::mapping {

constexpr uint32_t kPlanVersion = 1;

struct MapPlan {
  std::map<std::string, std::string> settings;  // name -> exact value
  uint64_t scene_fingerprint = 0;               // scene_fingerprint() of the inputs it was made of
  uint64_t backbone_hash = 0;                   // backbone::weights_hash() of the weights
  std::vector<std::string> frames;              // the mapping frames' names, in the split's order
  Clustering clustering;                        // per frame, and per cluster: mean and size
  std::string id;                               // plan_id(): what its parts carry
};

// A hash of what determines the fill besides the settings: each frame's name, pose and
// calibration and, for focus sampling, the SfM model's images, observations and points. The
// images' pixels are not read (the buffer hash of a checkpoint and the merge's checks of the
// parts cover a changed image file).
uint64_t scene_fingerprint(const scene::Dataset& frames, const scene::SfmModel* model);

// The plan of `inputs` (clustered as options say) under `options`' settings.
MapPlan make_map_plan(const MapOptions& options, const MapInputs& inputs, uint64_t backbone_hash);

// 16 hex digits of the hash of the plan's content.
std::string plan_id(const MapPlan& plan);

void write_map_plan(const std::string& path, const MapPlan& plan);  // atomically; Error(Io) naming it
// Error(Io) when unreadable; Error(Format) naming the file and line: not a plan, a newer version,
// a line that does not parse, frames or clusters that contradict the counts, or an id that does
// not match the content (edited by hand, or damaged).
MapPlan read_map_plan(const std::string& path);

// Puts the plan's settings into `options`. Error(InvalidArgument) naming the flag of the first
// setting in `given` (those the command line set) whose value differs from the plan's, and
// Error(Format) for a setting this build does not know.
void apply_plan_settings(const MapPlan& plan, const std::string& plan_path, const std::set<std::string>& given,
                         MapOptions& options);

// Error(InvalidArgument) unless `inputs` are the scene the plan was made of (same frames, poses,
// calibration and model); then gives them the plan's clustering and id.
void use_plan_clustering(const MapPlan& plan, const std::string& plan_path, MapInputs& inputs);

}  // namespace focustune::mapping
