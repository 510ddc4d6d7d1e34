#pragma once
// Mapping's inputs from files: an ACE split folder's frames, decoded from their image files when
// the fill reaches them, and for focus sampling the COLMAP model, matched to the frames by name.
// Everything is read and checked before any GPU work, so a wrong folder, a frame that does not
// decode or a model that does not know a frame is reported in seconds.
#include <cstdint>

#include "mapping/map_inputs.h"
#include "mapping/map_options.h"

namespace focustune::jobs {

// The split's frames (the first max_frames of them when set) with their images read on demand.
// Error(Io/Format) naming the folder, file or model; Error(InvalidArgument) when a frame's image
// does not decode, there are more clusters than frames, or the model lacks a mapping frame.
mapping::MapInputs read_map_inputs(const mapping::InputOptions& input, mapping::SamplingMode sampling,
                                   uint32_t clusters, uint64_t seed);

}  // namespace focustune::jobs
