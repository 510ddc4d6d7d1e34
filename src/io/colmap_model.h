#pragma once
// COLMAP sparse models (cameras, images, points3D; .txt or .bin as COLMAP 3.x writes them).
#include <string>

#include "scene/sfm_model.h"

namespace focustune::io {

enum class ColmapFormat { Auto, Text, Binary };

// `path` is the model folder (holding cameras/images/points3D), or one of its files (which then
// picks the format). Auto prefers .bin when all three .bin files are there, else .txt.
// COLMAP ids become dense indices (cameras, images and points each sorted by id, so the .txt
// and .bin of one model read to identical SfmModels); images.txt's world-to-camera quaternion
// (w x y z) and translation become camera-to-world. Only 2D points with a 3D point become
// observations. COLMAP's pixel convention is ours (pixel centres at +0.5), so K is as written.
// Error(Io) naming the file if one is missing or unreadable; Error(Format) with "file:line"
// (text) or "file: byte offset N" (binary) on malformed content, unknown camera models,
// quaternions whose norm is not 1 within 1e-3, and ids that refer to nothing.
scene::SfmModel read_colmap_model(const std::string& path, ColmapFormat format = ColmapFormat::Auto);

// The number of parameters of a COLMAP camera model, or -1 if the name is unknown.
int colmap_model_param_count(const std::string& model);

}  // namespace focustune::io
