#include "mapping/scene_map.h"

#include <memory>

#include "common/number_text.h"
#include "common/version.h"
#include "map/map_file.h"
#include "mapping/map_settings.h"

namespace focustune::mapping {

map::Map make_scene_map(const MapOptions& o, const backbone::Backbone& net, const weights::BackboneWeights& weights,
                        const TrainedHeads& trained, const MapStats& stats, const PartRecord* part) {
  map::Map m;
  for (const TrainedHead& h : trained.heads) m.clusters.push_back(h.params);
  m.backbone = net.name();
  m.backbone_hash = net.weights_hash();
  m.image_height = o.fill.height;
  m.gray_mode = image::gray_mode_name(net.gray_conversion().mode);
  if (o.embed_backbone != map::BackboneEmbedding::Off) {
    const bool fp16 = o.embed_backbone == map::BackboneEmbedding::Fp16 ||
                      (o.embed_backbone == map::BackboneEmbedding::Auto && net.feature_dtype() == nn::DType::F16);
    m.embedded_backbone = map::EmbeddedBackbone{std::make_shared<weights::BackboneWeights>(weights), fp16};
  }
  MapOptions took_effect = o;
  took_effect.fill.buffer = stats.buffer_capacity;
  took_effect.training.batch = trained.heads.back().batch;
  m.metadata = recorded_settings(took_effect, settings::kMapMetadata);
  m.metadata[stat_key::kImages] = std::to_string(stats.images);
  m.metadata[stat_key::kVisits] = std::to_string(stats.visits);
  m.metadata[stat_key::kInstances] = std::to_string(stats.instances);
  m.metadata[stat_key::kIterations] = std::to_string(stats.iterations);
  m.metadata[stat_key::kAllowedCells] = number_text(stats.allowed_cell_fraction);
  m.metadata[stat_key::kFinalLoss] = number_text(stats.final_loss);
  if (part) {
    m.metadata[part_key::kPlan] = part->plan_id;
    m.metadata[part_key::kCluster] = std::to_string(part->cluster);
    m.metadata[part_key::kCells] = std::to_string(stats.cells);
    m.metadata[part_key::kAllowedCells] = std::to_string(stats.allowed_cells);
    m.metadata[part_key::kFinalLoss] = number_text(stats.final_loss, 17);
    m.metadata[part_key::kMadeBy] = version_string();
    m.metadata[part_key::kDevice] = part->device;
  }
  return m;
}

}  // namespace focustune::mapping
