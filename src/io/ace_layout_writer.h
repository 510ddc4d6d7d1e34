#pragma once
// Writes a scene::Dataset as one split of the ACE / DSAC* layout (io/ace_dataset.h): rgb/ (links to the
// source images, or copies), poses/ (4x4 camera-to-world) and calibration/ (the focal length, or
// a 3x3 K), named so that read_ace_split pairs them with their images again.
#include <string>

#include "scene/dataset.h"

namespace focustune::io {

enum class ImageTransfer {
  RelativeLink,  // a symlink relative to the split's final rgb/ folder: the two trees can move together
  AbsoluteLink,  // a symlink to the source's absolute path: the output can move alone
  Copy,          // a copy: nothing depends on the source afterwards
};

// Writes `dataset` into `dir` (created, may already exist empty): a staging folder, since the
// files are written plainly, to be flushed and renamed into place by the caller;
// `final_dir` is where the split will live once renamed into place (relative links are made
// for it). scene::Frame names must be unique plain file names (no '/': see flatten_frame_name) that
// read_ace_split takes as images. A frame with principal_point_is_centre gets a focal-length
// file (fx == fy required), any other a 3x3 K. Error(InvalidArgument) naming the frame for a
// bad name or focal; Error(Io) naming the file that could not be written or linked.
void write_ace_split(const scene::Dataset& dataset, const std::string& dir, const std::string& final_dir,
                     ImageTransfer images = ImageTransfer::RelativeLink);

// A relative image path as one file name: "seq-01/frame-000000.color.png" ->
// "seq-01-frame-000000.color.png" with separator '-' (also '\\' and a leading "./" handled).
std::string flatten_frame_name(const std::string& relative_path, char separator);

}  // namespace focustune::io
