#pragma once
// Mapping's last step: the trained heads into a map (map/map_file.h), with the backbone's
// identity and what made the map, only what the inputs and seed determine, so the same settings
// give a bit-identical file.
#include <cstdint>

#include "backbone/backbone.h"
#include "map/map_file.h"
#include "mapping/map_options.h"
#include "mapping/map_scene.h"
#include "mapping/train_heads.h"

namespace focustune::mapping {

// A part map (one cluster of a plan, map_plan.h) is a map with one head whose metadata also
// holds these keys, so that merge_parts.h can check where it came from and write the whole map's
// metadata exactly as one process would (from the exact counts and loss, not the 6-digit ones).
namespace part_key {
constexpr const char* kPlan = "part_of_plan";           // the plan's id
constexpr const char* kCluster = "part_cluster";        // its cluster
constexpr const char* kCells = "part_cells";            // feature cells of its visits
constexpr const char* kAllowedCells = "part_allowed_cells";
constexpr const char* kFinalLoss = "part_final_loss";   // 17 digits
constexpr const char* kMadeBy = "part_made_by";         // the focustune build
constexpr const char* kDevice = "part_device";          // the device and driver it ran on
}  // namespace part_key

// The metadata keys a map's stats fill (beside its settings): what merging parts sums up.
namespace stat_key {
constexpr const char* kImages = "images";
constexpr const char* kVisits = "visits";
constexpr const char* kInstances = "instances";
constexpr const char* kIterations = "iterations";
constexpr const char* kAllowedCells = "allowed_cells";
constexpr const char* kFinalLoss = "final_loss";
}  // namespace stat_key

struct PartRecord {
  std::string plan_id;
  uint32_t cluster = 0;
  std::string device;
};

// The metadata holds the settings map_settings.h marks for it as they took effect (the buffer
// allocated, the batch used) and the fill's and training's results; `weights` (those `net` was
// made from) go in as options.embed_backbone says. `part` (may be null) makes it a part map.
map::Map make_scene_map(const MapOptions& options, const backbone::Backbone& net, const weights::BackboneWeights& weights,
                        const TrainedHeads& trained, const MapStats& stats, const PartRecord* part);

}  // namespace focustune::mapping
