#pragma once
// A set of posed, calibrated frames (a mapping or query split), whatever layout it came from
// (ACE/DSAC*, 7-Scenes raw, Cambridge Landmarks). In focustune conventions (geometry/camera.h):
// camera-to-world poses, OpenCV axes; the readers convert.
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/camera.h"

namespace focustune::scene {

struct Frame {
  std::string name;        // relative to the split's image folder ("frame-000000.color.jpg", "seq1/frame00001.png")
  std::string image_path;  // the file to load
  geometry::Pose camera_to_world = geometry::Pose::Identity();
  geometry::Intrinsics K;
  // True when only a focal length is known: K.cx, K.cy are 0 and belong at the image centre,
  // which intrinsics() fills once the image size is known.
  bool principal_point_is_centre = false;

  geometry::Intrinsics intrinsics(uint32_t width, uint32_t height) const {
    geometry::Intrinsics k = K;
    if (principal_point_is_centre) {
      k.cx = width / 2.0;
      k.cy = height / 2.0;
    }
    return k;
  }
};

struct Dataset {
  std::string root;
  std::vector<Frame> frames;  // sorted by name
};

}  // namespace focustune::scene
