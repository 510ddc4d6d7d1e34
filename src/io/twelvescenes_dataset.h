#pragma once
// 12-Scenes (Valentin et al. 2016) as Stanford ships a scene: scene/data/frame-XXXXXX.color.jpg
// with frame-XXXXXX.pose.txt (4x4 camera-to-world; frames the tracker lost hold -inf/nan),
// scene/info.txt (m_calibrationColorIntrinsic, m_colorWidth, m_colorHeight) and scene/split.txt
// (one line per recorded sequence, "sequence0 [frames=357]  [start=0 ; end=356]"). As DSAC* and
// ACE set it up, the frames of the first sequence are the test split, all others the training
// split.
#include <cstdint>
#include <string>
#include <vector>

#include "scene/dataset.h"

namespace focustune::io {

struct TwelveScenesCalibration {
  geometry::Intrinsics K;          // the colour camera's, from m_calibrationColorIntrinsic
  uint32_t width = 0, height = 0;  // m_colorWidth, m_colorHeight; 0 when info.txt lacks them
};

// Error(Io) if the file cannot be read; Error(Format) with "file:line" for a malformed
// m_calibrationColorIntrinsic (16 values of a 4x4 or 9 of a 3x3 matrix, focal lengths > 0) or
// size, and naming the file when there is no m_calibrationColorIntrinsic line.
TwelveScenesCalibration read_12scenes_info(const std::string& path);

struct FrameRange {
  uint64_t first = 0, last = 0;  // frame numbers, inclusive
};

// The frames of sequence0, the test split: [start, end] of its line, or [0, frames - 1] when
// the line gives only the count. Error(Format) with "file:line" unless the first line is
// "sequence0 [frames=N] ..." with N > 0 and a range (if given) of N frames.
FrameRange read_12scenes_split_file(const std::string& path);

struct TwelveScenes {
  scene::Dataset train, test;  // frames with valid poses, sorted by name, K from info.txt
  // Frames whose pose file holds an infinite or NaN value (the tracker lost them): left out.
  std::vector<std::string> skipped_train, skipped_test;
  TwelveScenesCalibration calibration;
};

// The scene's two splits. Error(Io) naming a missing data/ folder, info.txt or split.txt;
// Error(Format) naming a frame name that is not frame-NUMBER.color.jpg, an image without its
// pose file, and (with "file:line") pose files that are malformed in any other way than
// holding inf/nan (as read_pose_file).
TwelveScenes read_12scenes(const std::string& scene_dir);

}  // namespace focustune::io
