#pragma once
// Accuracy per segment of a query split: the average over all queries hides the hard stretches
// (on redkitchen's test split one 100-frame segment holds most misses), so `eval` reports every
// segment and the worst beside the averages.
#include <cstddef>
#include <string>
#include <vector>

#include "eval/metrics.h"

namespace focustune::eval {

struct SegmentAccuracy {
  std::string first, last;  // the names of its first and last frames
  Accuracy accuracy;
};

// `names` and `errors` in the split's order (sorted by name). segment_frames > 0: blocks of that
// many consecutive frames (the last may be shorter). 0: a new segment wherever the folder part of
// the name changes (7-Scenes' seq-XX/) or the frame number (the last run of digits in the file
// name) does not follow the previous one by 1, so each recorded stretch is a segment; names
// without a number stay in one segment per folder.
std::vector<SegmentAccuracy> segment_accuracy(const std::vector<std::string>& names,
                                              const std::vector<PoseError>& errors, size_t segment_frames);

// The segment with the lowest share within 10 cm / 5 deg (ties: within 5 cm / 5 deg, then the
// earlier); nullptr for none.
const SegmentAccuracy* worst_segment(const std::vector<SegmentAccuracy>& segments);

}  // namespace focustune::eval
