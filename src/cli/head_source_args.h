#pragma once
// Where `eval` and `localize` get their heads: a focustune map (positional), or ACE's head.pt
// (--ace-head) on the backbone given by --backbone/--weights. Both commands take the same flags.
#include <string>

#include "cli/common.h"
#include "localize/localizer.h"
#include "pose/ransac.h"

namespace CLI {
class App;
}

namespace focustune::cli {

struct HeadSourceArgs {
  std::string map;       // the map file (when not --ace-head)
  std::string ace_head;  // ACE's head.pt
  std::string backbone;  // "": the map's (xfeat for --ace-head)
  std::string weights;   // "": the default for the backbone
  std::string gray;      // "", luma or mean: overrides the source's gray conversion
  nn::Precision precision = nn::Precision::Fp32;
};

void add_head_source_options(CLI::App* cmd, HeadSourceArgs& a);

// --hypotheses, --threshold and --seed of RANSAC (pose/ransac.h), with its defaults.
void add_ransac_options(CLI::App* cmd, pose::RansacOptions& ransac);

// --top-clusters: the heads of how many clusters a query runs (localize/cluster_selection.h).
void add_cluster_selection_option(CLI::App* cmd, uint32_t& top_clusters);

// Reads the map or ACE's head and fills in the backbone weights. Error(InvalidArgument) when
// --backbone contradicts the map.
localize::HeadSource resolve_head_source(const GlobalOptions& g, const HeadSourceArgs& a);

}  // namespace focustune::cli
