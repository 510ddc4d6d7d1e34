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

// The metadata holds the settings map_settings.h marks for it as they took effect (the buffer
// allocated, the batch used) and the fill's and training's results; `weights` (those `net` was
// made from) go in as options.embed_backbone says.
map::Map make_scene_map(const MapOptions& options, const backbone::Backbone& net, const weights::BackboneWeights& weights,
                         const TrainedHeads& trained, const MapStats& stats);

}  // namespace focustune::mapping
