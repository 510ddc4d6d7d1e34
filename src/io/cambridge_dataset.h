#pragma once
// Cambridge Landmarks: scene/dataset_train.txt, dataset_test.txt (three header lines, then
// `name x y z qw qx qy qz`: camera centre and world-to-camera rotation) and reconstruction.nvm,
// which holds the focal lengths (io/nvm_model.h; fill them with io/sfm_match.h).
#include <string>

#include "scene/dataset.h"

namespace focustune::io {

// Frames of one list, sorted by name, with camera-to-world poses. The intrinsics are unknown
// (K all 0, principal_point_is_centre) until set from the SfM model (intrinsics_from_sfm).
// Error(Io) if the list cannot be read; Error(Format) with "file:line" on malformed lines,
// quaternions whose norm is not 1 within 1e-3, and names listed twice.
scene::Dataset read_cambridge(const std::string& scene_dir, const std::string& list = "dataset_train.txt");

}  // namespace focustune::io
