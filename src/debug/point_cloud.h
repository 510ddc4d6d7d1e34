#pragma once
// `map --debug-dir`'s points.ply, one localized mapping frame at a time: a cell's scene
// coordinate is kept when it reprojects within ACE's inlier threshold of the cell centre under the
// frame's ground-truth pose, coloured by the frame's pixel there (jobs/map_point_cloud.h runs the
// localizer over the frames and writes the file).
#include <vector>

#include "debug/cell_reprojection.h"
#include "debug/ply_writer.h"
#include "geometry/camera.h"
#include "image/image.h"

namespace focustune::debug {

// The kept cells of one frame (`img` and `K` as given to the localizer).
std::vector<ColouredPoint> frame_points(const PredictedCells& cells, const image::RgbaImage& img,
                                        const geometry::Intrinsics& K, const geometry::Pose& truth,
                                        double threshold_px);

}  // namespace focustune::debug
