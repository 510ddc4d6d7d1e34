#include "mapping/focus_mask.h"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "common/error.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"
#include "nn/tensor_io.h"
#include "push_constants/focus_mask.h"
#include "push_constants/focus_mask_valid.h"

namespace focustune::mapping {

CameraView warped_view(const image::WarpPlan& plan, const geometry::Pose& camera_to_world) {
  const geometry::Pose pose = plan.warp_pose(camera_to_world);
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>().transpose();
  CameraView v;
  v.camera_from_world.leftCols<3>() = r;
  v.camera_from_world.col(3) = -r * pose.topRightCorner<3, 1>();
  v.K = plan.intrinsics;
  v.width = plan.width;
  v.height = plan.height;
  return v;
}

FocusSeeds::FocusSeeds(gpu::Context& ctx, const scene::SfmModel& model) {
  const std::string op = "focus seeds";
  points_ = nn::checked_count(model.points.size(), op, "points");
  std::vector<float> xyz;
  xyz.reserve(model.points.size() * 3 + 3);
  for (const Eigen::Vector3d& p : model.points)
    for (int i = 0; i < 3; ++i) xyz.push_back(float(p[i]));
  if (xyz.empty()) xyz.assign(3, 0.0f);  // a buffer of size 0 cannot be bound
  std::vector<uint32_t> indices;
  first_.push_back(0);
  for (const scene::SfmImage& im : model.images) {
    for (uint32_t p : im.observed_points) {
      if (p >= points_)
        fail(ErrorCode::InvalidArgument, op + ": image '" + im.name + "' observes point " + std::to_string(p) +
                                             " of " + std::to_string(points_));
      indices.push_back(p);
    }
    first_.push_back(nn::checked_count(indices.size(), op, "observations"));
  }
  if (indices.empty()) indices.push_back(0);
  for (uint64_t bytes : {uint64_t(xyz.size()) * 4, uint64_t(indices.size()) * 4})
    if (bytes > ctx.info().max_storage_buffer_range)
      fail(ErrorCode::Unsupported, op + ": the SfM model needs a buffer of " + std::to_string(bytes) +
                                       " bytes, more than the device binds at once");
  point_buffer_ = nn::upload_floats(ctx, xyz, nn::DType::F32, "sfm points");
  index_buffer_ = ctx.create_buffer(indices.size() * 4, "sfm observations");
  ctx.upload(index_buffer_, indices.data(), indices.size() * 4);
}

void focus_mask(gpu::Stream& s, const FocusMaskArgs& a) {
  const std::string op = "focus_mask";
  gpu::Context& ctx = s.context();
  const CameraView& v = a.view;
  if (v.width == 0 || v.height == 0) fail(ErrorCode::InvalidArgument, op + ": empty image");
  const uint32_t cells = nn::checked_count(uint64_t(v.cells_x()) * v.cells_y(), op, "cells");
  const auto validity = nn::checked_tensor(ctx, a.validity, uint64_t(v.width) * v.height, nn::DType::F32, op,
                                           "validity");
  const auto mask = nn::checked_tensor(ctx, a.mask, cells, nn::DType::F32 /* 4-byte elements */, op, "mask");
  const uint32_t local = nn::local_size_1d(ctx);
  const bool uniform = a.sampling.mode == SamplingMode::Uniform;

  if (!uniform) {
    if (!(a.sampling.radius > 0.0) || std::isnan(a.sampling.radius))
      fail(ErrorCode::InvalidArgument, op + ": radius must be positive, got " + std::to_string(a.sampling.radius));
    if (!a.points) fail(ErrorCode::InvalidArgument, op + ": focus sampling needs the SfM points");
    uint32_t seeds = a.points->points(), first = 0, use_indices = 0;
    if (a.sampling.seeds == SeedMode::Observed) {
      if (a.model_image < 0 || uint64_t(a.model_image) >= a.points->images())
        fail(ErrorCode::InvalidArgument, op + ": SfM image " + std::to_string(a.model_image) + " is not in the model (" +
                                             std::to_string(a.points->images()) + " images)");
      seeds = a.points->observations(size_t(a.model_image));
      first = a.points->first_observation(size_t(a.model_image));
      use_indices = 1;
    }
    // The exact range: mask.range may start lower, at the binding's alignment.
    s.fill(nn::checked_range(a.mask, uint64_t(cells) * 4, op, "mask"), 0u);
    if (seeds > 0) {
      const auto m = [&v](int i, int j) { return float(v.camera_from_world(i, j)); };
      push_constants::FocusMaskPush push{};
      push.r00 = m(0, 0), push.r01 = m(0, 1), push.r02 = m(0, 2), push.t0 = m(0, 3);
      push.r10 = m(1, 0), push.r11 = m(1, 1), push.r12 = m(1, 2), push.t1 = m(1, 3);
      push.r20 = m(2, 0), push.r21 = m(2, 1), push.r22 = m(2, 2), push.t2 = m(2, 3);
      push.fx = float(v.K.fx);
      push.fy = float(v.K.fy);
      push.cx = float(v.K.cx);
      push.cy = float(v.K.cy);
      push.width = v.width;
      push.height = v.height;
      push.cells_x = v.cells_x();
      push.cells_y = v.cells_y();
      // A radius beyond the image diagonal allows every projected cell; clamping keeps r^2 finite.
      const double r = std::min(a.sampling.radius, 1e7);
      push.radius = float(r);
      push.radius2 = push.radius * push.radius;
      push.seeds = seeds;
      push.use_indices = use_indices;
      push.index_first = first;
      push.hit_first = mask.first;
      const gpu::Pipeline& p = ctx.pipeline({"focus_mask", {local, 1, 1}, {}, 0, 3, sizeof(push)});
      s.dispatch(p, {gpu::in(a.points->point_buffer()), gpu::in(a.points->index_buffer()), gpu::inout(mask.range)},
                 push, gpu::fold_groups(nn::ceil_div(seeds, local), ctx));
    }
  }
  const push_constants::FocusMaskValidPush push{v.width,          v.height,       v.cells_x(), cells,
                                                uniform ? 1u : 0u, validity.first, mask.first};
  const gpu::Pipeline& p = ctx.pipeline({"focus_mask_valid", {local, 1, 1}, {}, 0, 2, sizeof(push)});
  s.dispatch(p, {gpu::in(validity.range), uniform ? gpu::out(mask.range) : gpu::inout(mask.range)}, push,
             gpu::fold_groups(nn::ceil_div(cells, local), ctx));
}

}  // namespace focustune::mapping
