#pragma once
// VisualSfM NVM_V3 models (Cambridge Landmarks' reconstruction.nvm, Aachen's database model).
#include <string>
#include <vector>

#include "scene/sfm_model.h"

namespace focustune::io {

// Every model in the file, in file order (a file may hold several; an empty model or the end of
// the file ends the list; a PLY section after it is ignored). Camera lines
// `name focal qw qx qy qz cx cy cz radial 0` hold the world-to-camera rotation and the camera
// centre, and become camera-to-world poses. NVM gives a focal length per image and no image
// size, so each image gets its own scene::SfmCamera (model "NVM", params {focal, radial}) with
// principal_point_known = false and observations relative to the image centre, unless the
// header is `NVM_V3 FixedK fx cx fy cy [r]`, which gives the full K. Error(Io) if the file cannot
// be read, Error(Format) with "file:line" on malformed content (wrong counts, non-numeric
// values, quaternions whose norm is not 1 within 1e-3, indices out of range).
std::vector<scene::SfmModel> read_nvm(const std::string& path);

}  // namespace focustune::io
