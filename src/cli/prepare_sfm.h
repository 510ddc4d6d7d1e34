#pragma once
// SfM models for prepared splits: the part of a model that one split's frames observe, under the
// frames' names, and COLMAP database ids for a seed model.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "scene/dataset.h"
#include "scene/sfm_model.h"

namespace focustune::cli {

// A model with one image per frame (in frame order, named as the frame, with the frame's pose)
// holding the camera and observations of its matched image in `model`
// (`model_image_of_frame[f]`, as io::match_frames_to_sfm gives), and only the points these
// images observe. Error(InvalidArgument) naming a frame without a match.
scene::SfmModel sfm_for_frames(const scene::SfmModel& model, const std::vector<int32_t>& model_image_of_frame,
                            const scene::Dataset& frames);

// `model` without the points fewer than `min_views` of its images observe (observations of one
// point twice by one image count once), and without those points' observations: what a model of
// just these images would have triangulated (validation folds drop the held-out frames' images).
scene::SfmModel drop_short_tracks(const scene::SfmModel& model, size_t min_views);

// A model of the frames' cameras (PINHOLE, one per frame, sized from the image files) and poses,
// with no points: the seed of COLMAP's point_triangulator.
scene::SfmModel known_poses_model(const scene::Dataset& frames);

// Per frame, its id in `path`: lines "IMAGE_ID NAME" (COLMAP's database images table; '#'
// comments and blank lines skipped, names may hold spaces). Ids of names that are not frames are
// ignored. Error(Format) with "file:line" for a malformed line or a name or id given twice;
// Error(InvalidArgument) naming the first frame without an id.
std::vector<uint32_t> read_image_ids(const std::string& path, const scene::Dataset& frames);

}  // namespace focustune::cli
