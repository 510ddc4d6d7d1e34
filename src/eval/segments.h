#pragma once
// Accuracy per segment of a query split: the average over all queries hides the hard stretches
// (on redkitchen's test split one 100-frame segment holds most misses), so `eval` reports every
// segment and the worst beside the averages.
#include <cstddef>
#include <string>
#include <vector>

#include "eval/metrics.h"

namespace focustune::eval {

// Indices [begin, end) of one segment in the split's order.
struct SegmentRange {
  size_t begin = 0, end = 0;
};

// `names` in the split's order (sorted by name). segment_frames > 0: blocks of that many
// consecutive frames (the last may be shorter). 0: a new segment wherever the folder part of the
// name changes (7-Scenes' seq-XX/) or the frame number (the last run of digits in the file name)
// does not follow the previous one by 1, so each recorded stretch is a segment; names without a
// number stay in one segment per folder.
std::vector<SegmentRange> segment_ranges(const std::vector<std::string>& names, size_t segment_frames);

struct SegmentAccuracy {
  std::string first, last;  // the names of its first and last frames
  Accuracy accuracy;
};

// The accuracy of each segment_ranges() segment; `errors` in the order of `names`.
std::vector<SegmentAccuracy> segment_accuracy(const std::vector<std::string>& names,
                                              const std::vector<PoseError>& errors, size_t segment_frames);

// The segment with the lowest share within 10 cm / 5 deg (ties: within 5 cm / 5 deg, then the
// earlier); nullptr for none.
const SegmentAccuracy* worst_segment(const std::vector<SegmentAccuracy>& segments);

}  // namespace focustune::eval
