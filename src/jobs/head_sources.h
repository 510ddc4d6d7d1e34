#pragma once
// Heads and backbone weights from the files a user names: ACE's head.pt, and the backbone's
// weights file for a map that does not embed them. The runtime (localize/localizer.h) takes both
// in memory; this is where the tools read them.
#include <cstdint>
#include <functional>
#include <string>

#include "localize/localizer.h"

namespace focustune::jobs {

// The rows ACE's code maps and queries at (its image_height), so the rows its heads expect.
constexpr uint32_t kAceHeadHeight = 480;

// The weights file a backbone runs with: `given` when not empty, else its default under the
// shared folder (backbone::shared_weights_file, found through `shared_flag`: find_shared_file);
// Error(InvalidArgument) for a backbone without a default (ACE's encoder), saying to give it with
// `option` ("--weights" for the command, "weights=" in Python); Error(Io) when the default is
// not there.
std::string backbone_weights_file(const std::string& backbone, const std::string& given, const std::string& shared_flag,
                                  const std::string& option);

// ACE's head.pt (a single head), trained at kAceHeadHeight rows on luma gray, with no backbone
// weights yet (choose_backbone_weights reads them).
localize::HeadSource head_source_from_ace_head(const std::string& head_path, const std::string& backbone_name);

// The weights a localizer uses: the file `given` when not empty (the user's choice wins, checked
// against the map's hash), else the map's embedded ones, else the file `fallback()` names (the
// default). A file is read here: Error(Io/Format) naming it.
void choose_backbone_weights(localize::HeadSource& source, const std::string& given,
                             const std::function<std::string()>& fallback);

}  // namespace focustune::jobs
