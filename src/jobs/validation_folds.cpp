#include "jobs/validation_folds.h"

#include <algorithm>

#include "common/error.h"
#include "eval/segments.h"

namespace focustune::jobs {

std::vector<ValidationFold> plan_validation_folds(const std::vector<std::string>& names, const FoldOptions& options) {
  if (options.gap == 0) fail(ErrorCode::InvalidArgument, "validation folds: the gap must hold at least one frame");
  std::vector<ValidationFold> folds;
  for (const eval::SegmentRange& segment : eval::segment_ranges(names, options.segment_frames)) {
    const size_t frames = segment.end - segment.begin;
    const size_t gap = std::min(options.gap, frames);
    const size_t gap_begin = segment.begin + (frames - gap) / 2, gap_end = gap_begin + gap;
    const std::string where = "validation folds: segment " + names[segment.begin] + " .. " + names[segment.end - 1];
    if (gap <= 2 * options.margin)
      fail(ErrorCode::InvalidArgument, where + " (" + std::to_string(frames) + " frames) leaves no query: its gap of " +
                                           std::to_string(gap) + " frames is within the margin of " +
                                           std::to_string(options.margin) + " at each end");
    if (gap == names.size())
      fail(ErrorCode::InvalidArgument, where + " is the whole split: holding out " + std::to_string(gap) +
                                           " frames leaves nothing to map (use a smaller --gap)");
    ValidationFold fold;
    fold.segment_first = names[segment.begin];
    fold.segment_last = names[segment.end - 1];
    for (size_t i = 0; i < names.size(); ++i) {
      if (i < gap_begin || i >= gap_end)
        fold.mapping.push_back(i);
      else if (i >= gap_begin + options.margin && i < gap_end - options.margin)
        fold.queries.push_back(i);
    }
    folds.push_back(std::move(fold));
  }
  return folds;
}

}  // namespace focustune::jobs
