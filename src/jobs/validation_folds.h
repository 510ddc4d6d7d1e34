#pragma once
// Validation folds made from a mapping split alone (issue 24): every setting is chosen on them, and
// the real query split is evaluated once per chosen configuration, for the record. Fold k holds out
// the middle `gap` frames of the split's segment k from mapping and queries the held-out frames
// but `margin` at each end, so its queries sit between mapped stretches as a scene's real queries
// do, and frames next to a mapped one (near-duplicates of it) never become queries.
#include <cstddef>
#include <string>
#include <vector>

namespace focustune::jobs {

struct FoldOptions {
  size_t gap = 80;     // frames held out of mapping per fold (the whole segment when larger)
  size_t margin = 10;  // held-out frames at each end of the gap that are not queried
  size_t segment_frames = 0;  // as eval's --segment-frames: 0 = each recorded stretch is a segment
};

struct ValidationFold {
  std::string segment_first, segment_last;   // names of the segment's first and last frames
  std::vector<size_t> mapping, queries;      // indices into the split's frames, ascending
};

// One fold per segment of `names` (the split's frame names in its order; eval::segment_ranges).
// Error(InvalidArgument) for a zero gap, or naming the first segment too short to leave a query
// (fewer than 2 * margin + 1 frames in its gap) or whose gap would hold out every mapping frame.
std::vector<ValidationFold> plan_validation_folds(const std::vector<std::string>& names, const FoldOptions& options);

}  // namespace focustune::jobs
