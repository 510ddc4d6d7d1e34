#pragma once
// One iteration of a head's training, as plain data: mapping records it for a MapObserver,
// debug/map_pictures.h plots it.
#include <cstdint>

namespace focustune::records {

// One training iteration of one head.
struct TrainingRow {
  uint32_t head = 0;
  uint64_t iteration = 0;  // of this head
  double lr = 0, loss = 0, valid = 0;
};

}  // namespace focustune::records
