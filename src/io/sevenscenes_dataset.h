#pragma once
// 7-Scenes as Microsoft ships it: scene/seq-XX/frame-XXXXXX.color.png with frame-XXXXXX.pose.txt
// (4x4 camera-to-world), RGB intrinsics focal 525, principal point (320, 240).
#include <string>
#include <vector>

#include "scene/dataset.h"

namespace focustune::io {

// Frames of the given sequences ("seq-01", ...; all seq-* folders when empty), sorted by name
// ("seq-01/frame-000000.color.png"). Error(Io) naming a missing sequence folder; Error(Format)
// naming an image without its pose file; pose errors as read_pose_file (io/ace_dataset.h).
scene::Dataset read_7scenes_sequences(const std::string& scene_dir, const std::vector<std::string>& sequences = {});

// The sequences a split file lists (TrainSplit.txt / TestSplit.txt: lines "sequence1", ...) as
// folder names ("seq-01"). Error(Format) with "file:line" on other lines.
std::vector<std::string> read_7scenes_split_file(const std::string& path);

}  // namespace focustune::io
