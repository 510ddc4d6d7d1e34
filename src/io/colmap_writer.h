#pragma once
// COLMAP sparse models as text (cameras.txt, images.txt, points3D.txt), the inverse of
// io::read_colmap_model for what an scene::SfmModel holds: `map --sfm` reads what prepare writes, and
// COLMAP's point_triangulator takes a model with poses and no points as its input.
#include <cstdint>
#include <string>
#include <vector>

#include "scene/sfm_model.h"

namespace focustune::io {

struct ColmapWriteOptions {
  // IMAGE_ID per model image (COLMAP's database ids, when the model is to be triangulated
  // against a database); empty: 1, 2, ... in model order. Must be positive and unique.
  std::vector<uint32_t> image_ids;
};

// Writes the three files into the existing folder `dir`, each atomically. Camera i gets
// CAMERA_ID i + 1 and keeps its COLMAP model and parameters when it has them; any other camera
// (NVM's focal-only ones) becomes PINHOLE fx fy cx cy, which needs its size and principal point
// (scene::set_image_size). Poses become world-to-camera quaternions (w >= 0) and translations; points
// get POINT3D_ID i + 1, colour 128 128 128, error 0, and their tracks from the images'
// observations. Error(InvalidArgument) for a camera that cannot be written, bad ids or indices;
// Error(Io) naming a file that could not be written.
void write_colmap_text_model(const scene::SfmModel& model, const std::string& dir, const ColmapWriteOptions& options = {});

}  // namespace focustune::io
