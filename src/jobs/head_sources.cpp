#include "jobs/head_sources.h"

#include "io/ace_head_file.h"
#include "io/backbone_weights_file.h"

namespace focustune::jobs {

localize::HeadSource head_source_from_ace_head(const std::string& head_path, const std::string& backbone_name) {
  localize::HeadSource s;
  s.heads.push_back(io::load_ace_head(head_path));
  s.backbone.name = backbone_name;
  // ACE's loader converts to gray with luma weights before its encoder (or XFeat).
  s.gray = image::GrayMode::Luma;
  s.height = kAceHeadHeight;
  s.origin = head_path;
  return s;
}

void choose_backbone_weights(localize::HeadSource& source, const std::string& given,
                             const std::function<std::string()>& fallback) {
  if (given.empty() && source.embedded_weights) return;
  source.embedded_weights = false;
  source.backbone.weights = given.empty() ? fallback() : given;
  source.backbone.in_memory = io::load_backbone_weights(source.backbone.name, source.backbone.weights);
}

}  // namespace focustune::jobs
