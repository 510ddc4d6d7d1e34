#pragma once
// `focustune plan` and `focustune merge` as jobs on files (mapping/map_plan.h,
// mapping/merge_parts.h): a scene folder and its model read and clustered into a plan file, and
// part map files joined into one map file.
#include <string>
#include <vector>

#include "mapping/map_options.h"
#include "mapping/map_plan.h"
#include "mapping/merge_parts.h"

namespace focustune::jobs {

// The plan of options.input's scene under the options' settings (the weights are read for their
// hash; no GPU work), written to `plan_path`. Error(InvalidArgument) as map's checks of the
// options and files; the readers' errors naming the file.
mapping::MapPlan plan_scene(const mapping::MapOptions& options, const std::string& plan_path);

// Reads the plan and the parts, merges them and writes `map_path` atomically: nothing is written
// when any check fails (merge_parts's errors, the readers' naming the file).
mapping::MergeStats merge_part_files(const std::string& plan_path, const std::vector<std::string>& part_paths,
                                     const std::string& map_path);

}  // namespace focustune::jobs
