#include "jobs/map_debug_files.h"

#include "debug/debug_dir.h"
#include "debug/map_pictures.h"
#include "mapping/buffer_npy.h"

namespace focustune::jobs {

MapDebugFiles::MapDebugFiles(const mapping::DebugOptions& options) : options_(options) {
  debug::make_directory(options_.dir + "/masks");
}

void MapDebugFiles::on_visit(uint64_t visit, const scene::Frame& frame, const records::VisitPicture& picture) {
  debug::write_mask_picture(debug::mask_picture_path(options_.dir, visit, frame.name), picture);
}

void MapDebugFiles::on_buffers_filled(const mapping::TrainingBuffers& buffers) {
  if (!options_.buffer) return;
  for (size_t c = 0; c < buffers.size(); ++c)
    mapping::write_buffer_npy(*buffers[c], options_.dir + "/buffer" + std::to_string(c));
}

void MapDebugFiles::on_training_rows(const std::vector<records::TrainingRow>& rows) {
  debug::write_training_curve(options_.dir + "/training.svg", rows);
  debug::write_training_table(options_.dir + "/training.tsv", rows);
}

}  // namespace focustune::jobs
