#pragma once
// `map --debug-dir`: a MapObserver that writes what it is shown (debug/map_pictures.h):
// masks/*.png for the first DebugOptions::visits visits, bufferN_*.npy with DebugOptions::buffer,
// and training.svg / training.tsv once the map is written.
#include <cstdint>
#include <string>
#include <vector>

#include "mapping/map_observer.h"
#include "mapping/map_options.h"

namespace focustune::jobs {

class MapDebugFiles final : public mapping::MapObserver {
 public:
  // Creates DIR/masks; Error(Io) naming it.
  explicit MapDebugFiles(const mapping::DebugOptions& options);

  bool wants_visit(uint64_t visit) const override { return visit < options_.visits; }
  void on_visit(uint64_t visit, const scene::Frame& frame, const records::VisitPicture& picture) override;
  void on_buffers_filled(const mapping::TrainingBuffers& buffers) override;
  bool wants_training_rows() const override { return true; }
  void on_training_rows(const std::vector<records::TrainingRow>& rows) override;

 private:
  mapping::DebugOptions options_;
};

}  // namespace focustune::jobs
