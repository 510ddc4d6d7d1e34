#pragma once
// `focustune merge PLAN PART... MAP`: the part maps of a plan (map_plan.h; one head each, made by
// `map --plan PLAN --cluster I`) joined into one map, the one `map --clusters N` writes in one
// process: the heads in cluster order, the backbone and settings the parts share, and the stats
// summed from the parts' exact counts, so that the merged file is bit for bit the one-process
// file when the parts ran on the same device and driver (docs/clusters.md#plans).
#include <string>
#include <vector>

#include "map/map_file.h"
#include "mapping/map_plan.h"

namespace focustune::mapping {

struct NamedPart {
  std::string name;  // its file, for messages
  map::Map map;
};

struct MergeStats {
  std::vector<std::string> devices;  // the distinct devices (and drivers) the parts ran on
};

// Error(InvalidArgument) naming the part and the mismatch, before anything is written: a file
// that is not a part map, a part of another plan, a cluster given twice or missing, a part made
// with another backbone, other weights or other settings than the plan's or the other parts'.
map::Map merge_parts(const MapPlan& plan, const std::string& plan_path, std::vector<NamedPart> parts,
                     MergeStats* stats = nullptr);

}  // namespace focustune::mapping
