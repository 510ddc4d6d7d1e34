#include "jobs/head_sources.h"

#include "backbone/backbone.h"
#include "common/error.h"
#include "common/shared_data.h"
#include "io/ace_head_file.h"
#include "io/backbone_weights_file.h"

namespace focustune::jobs {

std::string backbone_weights_file(const std::string& backbone, const std::string& given, const std::string& shared_flag,
                                  const std::string& option) {
  if (!given.empty()) return given;
  const std::string file = backbone::shared_weights_file(backbone);
  if (file.empty())
    fail(ErrorCode::InvalidArgument, "backbone " + backbone + " needs " + option + " (ACE's ace_encoder_pretrained.pt)");
  return find_shared_file(file, shared_flag);
}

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
