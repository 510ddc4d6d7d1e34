#pragma once
// FocusTune's focus mask on the GPU (docs/method.md#focus-sampling): per augmented image, the SfM
// points the image observes are projected with the augmented pose and intrinsics; points behind the
// camera or outside the frame are dropped; a feature cell is allowed when its centre pixel (8x + 4,
// 8y + 4) lies within `radius` px of a projected point and the augmentation's validity mask is 1
// there. Uniform sampling (plain ACE) allows every valid cell.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "geometry/camera.h"
#include "gpu/stream.h"
#include "image/augment.h"
#include "scene/sfm_model.h"
#include "mapping/sampling_options.h"

namespace focustune::mapping {

// The camera of one warped (augmented) image.
struct CameraView {
  Eigen::Matrix<double, 3, 4> camera_from_world = Eigen::Matrix<double, 3, 4>::Identity();
  geometry::Intrinsics K;
  uint32_t width = 0, height = 0;  // of the warped image
  uint32_t cells_x() const { return (width + 7) / 8; }  // the backbone's feature grid
  uint32_t cells_y() const { return (height + 7) / 8; }
  uint32_t cells() const { return cells_x() * cells_y(); }
};

// The view of `plan`'s output image for a source camera at `camera_to_world`: the pose rotated
// with the image (WarpPlan::warp_pose), the warped image's intrinsics and size.
CameraView warped_view(const image::WarpPlan& plan, const geometry::Pose& camera_to_world);

// The SfM model's points (fp32 xyz) and every image's observed point indices, uploaded once.
class FocusSeeds {
 public:
  FocusSeeds(gpu::Context& ctx, const scene::SfmModel& model);
  uint32_t points() const { return points_; }
  size_t images() const { return first_.size() - 1; }
  uint32_t first_observation(size_t image) const { return first_.at(image); }
  uint32_t observations(size_t image) const { return first_.at(image + 1) - first_.at(image); }
  const gpu::Buffer& point_buffer() const { return point_buffer_; }
  const gpu::Buffer& index_buffer() const { return index_buffer_; }

 private:
  uint32_t points_ = 0;
  std::vector<uint32_t> first_;  // CSR offsets, images + 1 entries
  gpu::Buffer point_buffer_, index_buffer_;
};

struct FocusMaskArgs {
  SamplingOptions sampling;           // its mode, seeds and radius (samples_per_image is the draw's)
  const FocusSeeds* points = nullptr; // unused for Uniform
  int64_t model_image = -1;           // the SfM image of this frame (SeedMode::Observed)
  CameraView view;
  gpu::BufferRange validity;  // view.width * view.height fp32, 1 = inside the source frame
  gpu::BufferRange mask;      // out: view.cells() uint32, 1 = allowed
};

// Records the mask: a fill, a scatter of the seed points (Focus only) and the combination with
// the validity mask. Error(InvalidArgument) on missing seeds, a bad image index, a radius that
// is not positive, or buffers smaller than the shapes need.
void focus_mask(gpu::Stream& s, const FocusMaskArgs& args);

}  // namespace focustune::mapping
