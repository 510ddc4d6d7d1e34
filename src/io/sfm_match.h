#pragma once
// Which SfM model image each dataset frame is: the FocusTune mask needs the model's
// observations per mapping frame, and the two come from different files with their own names.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "scene/dataset.h"
#include "scene/sfm_model.h"

namespace focustune::io {

struct SfmMatch {
  std::vector<int32_t> model_image_of_frame;  // per frame: index into model.images, or -1
  size_t matched = 0;
  // How each match was made, in this order of preference; a model image is matched at most once.
  size_t by_exact_path = 0;     // same relative path ('\\' read as '/', a leading "./" dropped)
  size_t by_path_stem = 0;      // same path but for the extension (Cambridge: .png list, .jpg model)
  size_t by_basename = 0;       // same file name in another folder
  size_t by_basename_stem = 0;  // same file name but for the extension
};

// Matches on the exact relative path first, then on the path without its extension, then on
// the basename, then on the basename without its extension. The looser keys only match when
// they are unique among both the frames and the model images (an ambiguous basename is not a
// match). Error(InvalidArgument) when fewer than `min_matched` frames match, saying how many
// did and giving an example name from each side.
SfmMatch match_frames_to_sfm(const scene::Dataset& dataset, const scene::SfmModel& model, size_t min_matched = 1);

// Sets each frame's intrinsics from its matched model image's camera (Cambridge: the NVM
// focal lengths), scaled by `focal_scale` (the dataset images' size over the model's). An
// unknown principal point stays unknown (principal_point_is_centre). Error(InvalidArgument)
// naming the first frame without a match.
void intrinsics_from_sfm(scene::Dataset& dataset, const scene::SfmModel& model, const SfmMatch& match, double focal_scale = 1.0);

}  // namespace focustune::io
