#include "cli/head_source_args.h"

#include <CLI/CLI.hpp>

#include "backbone/backbone.h"
#include "weights/architecture.h"
#include "common/number_text.h"
#include "common/word_list.h"
#include "image/gray_conversion.h"
#include "jobs/head_sources.h"

namespace focustune::cli {

void add_head_source_options(CLI::App* cmd, HeadSourceArgs& a) {
  cmd->add_option("--ace-head", a.ace_head, "ACE's head file (head.pt) instead of a map");
  cmd->add_option("--backbone", a.backbone,
                  or_list(weights::backbone_names()) + " (default: the map's; for --ace-head " +
                      backbone::BackboneOptions{}.name + ")")
      ->check(CLI::IsMember(weights::backbone_names()));
  cmd->add_option("--weights", a.weights, backbone::weights_help());
  cmd->add_option("--gray", a.gray,
                  "Grayscale conversion: " + or_list(image::gray_mode_names()) +
                      " (default: the map's; for --ace-head " + image::gray_mode_name(image::GrayMode::Luma) + ")")
      ->check(CLI::IsMember(image::gray_mode_names()));
  add_precision_option(cmd, a.precision);
}

void add_ransac_options(CLI::App* cmd, pose::RansacOptions& r) {
  const pose::RansacOptions dsac;
  cmd->add_option("--hypotheses", r.hypotheses,
                  "RANSAC hypotheses (default: the map's, else DSAC*'s " + std::to_string(dsac.hypotheses) + ")")
      ->check(CLI::Range(1u, 1u << 20));
  cmd->add_option("--threshold", r.threshold_px,
                  "RANSAC inlier threshold in pixels (default: the map's, else DSAC*'s " +
                      number_text(dsac.threshold_px, 6) + ")")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--refine-threshold", r.refine_threshold_px,
                  "Refine RANSAC's pose again on the correspondences within this many pixels (below --threshold; "
                  "0: DSAC*'s one refinement) (default: the map's, else 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", r.seed, with_default("RANSAC seed", r.seed));
}

void add_cluster_selection_option(CLI::App* cmd, uint32_t& top) {
  cmd->add_option("--top-clusters", top,
                  with_default("Run the heads of only this many clusters per query, those whose mapping views look "
                               "most like it (maps with views; 0: every head)",
                               top));
}

localize::HeadSource resolve_head_source(const GlobalOptions& g, const HeadSourceArgs& a) {
  localize::HeadSource s;
  if (!a.ace_head.empty()) {
    s = jobs::head_source_from_ace_head(a.ace_head, a.backbone.empty() ? backbone::BackboneOptions{}.name : a.backbone);
  } else {
    s = localize::head_source_from_map(a.map);
    if (!a.backbone.empty() && a.backbone != s.backbone.name)
      fail(ErrorCode::InvalidArgument, a.map + " was made with the " + s.backbone.name + " backbone, not " +
                                           a.backbone + " (leave out --backbone)");
  }
  if (!a.gray.empty()) s.gray = image::gray_mode_from_name(a.gray);
  jobs::choose_backbone_weights(s, a.weights, [&] { return backbone_weights(g, s.backbone.name, ""); });
  s.backbone.precision = a.precision;
  return s;
}

}  // namespace focustune::cli
