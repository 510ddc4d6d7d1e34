#include "mapping/scene_map.h"

#include <memory>

#include "common/number_text.h"
#include "map/map_file.h"
#include "mapping/map_settings.h"

namespace focustune::mapping {

map::Map make_scene_map(const MapOptions& o, const backbone::Backbone& net, const weights::BackboneWeights& weights,
                         const TrainedHeads& trained, const MapStats& stats) {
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
  m.metadata["images"] = std::to_string(stats.images);
  m.metadata["visits"] = std::to_string(stats.visits);
  m.metadata["instances"] = std::to_string(stats.instances);
  m.metadata["iterations"] = std::to_string(stats.iterations);
  m.metadata["allowed_cells"] = number_text(stats.allowed_cell_fraction);
  m.metadata["final_loss"] = number_text(stats.final_loss);
  return m;
}

}  // namespace focustune::mapping
