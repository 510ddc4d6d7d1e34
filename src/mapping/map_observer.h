#pragma once
// What a caller may watch of a mapping run beyond its progress: the raw data of the debug
// pictures. The runtime writes no picture; the tools turn these into --debug-dir's files
// (jobs/map_debug_files.h, debug/map_pictures.h).
#include <cstdint>
#include <string>
#include <vector>

#include "mapping/training_buffer.h"
#include "records/training_row.h"
#include "records/visit_picture.h"
#include "scene/dataset.h"

namespace focustune::mapping {

class MapObserver {
 public:
  virtual ~MapObserver() = default;
  // Whether the fill's visit number `visit` (0-based, in fill order) is pictured; its images are
  // then downloaded, which costs a GPU round trip.
  virtual bool wants_visit(uint64_t /*visit*/) const { return false; }
  virtual void on_visit(uint64_t /*visit*/, const scene::Frame& /*frame*/, const records::VisitPicture& /*picture*/) {}
  // Once the fill is done, before training.
  virtual void on_buffers_filled(const TrainingBuffers& /*buffers*/) {}
  // Whether every training iteration's row is kept for on_training_rows (after the map is written).
  virtual bool wants_training_rows() const { return false; }
  virtual void on_training_rows(const std::vector<records::TrainingRow>& /*rows*/) {}
};

}  // namespace focustune::mapping
