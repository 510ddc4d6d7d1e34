#pragma once
// `map --debug-buffer`: a filled training buffer as NumPy arrays, so Python can inspect or train
// on exactly the instances focustune trains on (tools/reference/train_head.py --buffer-prefix).
#include <string>

#include "mapping/training_buffer.h"

namespace focustune::mapping {

// PREFIX_features.npy [N x C], PREFIX_pixels.npy [N x 2] (target pixel of the warped visit),
// PREFIX_visits.npy [N] (row of the visit table, as float32: exact below 2^24 visits) and
// PREFIX_visit_table.npy [V x 16] (row-major 3x4 camera-from-world, then fx fy cx cy), all
// float32. Error(Io) naming the file that cannot be written.
void write_buffer_npy(const TrainingBuffer& buffer, const std::string& prefix);

}  // namespace focustune::mapping
