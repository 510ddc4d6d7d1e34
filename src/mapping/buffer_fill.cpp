#include "mapping/buffer_fill.h"

#include <algorithm>
#include <string>

#include "backbone/global_descriptor.h"
#include "common/statistics.h"
#include "common/stopwatch.h"
#include "gpu/scratch_buffer.h"
#include "mapping/permutation.h"
#include "mapping/sample_cells.h"
#include "nn/ops/image_warp.h"

namespace focustune::mapping {

namespace {

// What one visit writes on the GPU, grown to the largest visit and reused.
struct VisitScratch {
  gpu::Buffer gray, validity, features, mask;
};

struct Visit {
  CameraView view;
  VisitStats stats;
};

// One augmented visit of frame `fi` in pass `pass`, recorded and submitted, its samples committed.
Visit visit_frame(gpu::Context& ctx, gpu::Stream& s, VisitScratch& b, const FillSources& src, uint32_t fi,
                  uint32_t pass, const FillOptions& fill, const SamplingOptions& sampling, uint64_t seed,
                  TrainingBuffer& buffer) {
  const scene::Frame& f = src.inputs.frames.frames[fi];
  const image::RgbaImage img = src.inputs.images(fi);
  const image::Augmentation aug = image::sample_augmentation(fill.augmentation, seed, fi, pass);
  const image::WarpPlan plan =
      image::plan_warp(img.width, img.height, f.intrinsics(img.width, img.height), fill.height, aug);
  const CameraView view = warped_view(plan, f.camera_to_world);
  const VkDeviceSize px_bytes = VkDeviceSize(plan.width) * plan.height * 4, mask_bytes = VkDeviceSize(view.cells()) * 4;
  const VkDeviceSize feature_bytes = VkDeviceSize(src.net.channels()) * view.cells() * nn::dtype_bytes(src.net.feature_dtype());
  gpu::ensure_buffer_size(ctx, b.gray, px_bytes, "map: gray");
  gpu::ensure_buffer_size(ctx, b.validity, px_bytes, "map: validity");
  gpu::ensure_buffer_size(ctx, b.features, feature_bytes, "map: features");
  gpu::ensure_buffer_size(ctx, b.mask, mask_bytes, "map: cell mask");
  const gpu::Buffer rgba = nn::upload_image(ctx, img);

  FocusMaskArgs mask;
  mask.sampling = sampling;
  mask.points = src.seeds;
  mask.model_image = src.inputs.model_image[fi];
  mask.view = view;
  mask.validity = {&b.validity, 0, px_bytes};
  mask.mask = {&b.mask, 0, mask_bytes};
  const VisitInput visit{view,      {&b.features, 0, feature_bytes}, src.net.feature_dtype(), mask.mask,
                         sampling.samples_per_image, sampling_key(seed, fi, pass)};

  nn::warp_to_gray(s, rgba, plan, src.net.gray_conversion(), img.mean_gray, {&b.gray, 0, px_bytes}, mask.validity);
  src.net.forward(s, {&b.gray, 0, px_bytes}, plan.height, plan.width, visit.features);
  focus_mask(s, mask);
  buffer.record_visit(s, visit);
  s.submit();  // the backbone reuses its buffers, and commit_visit reads the counts back
  return {view, buffer.commit_visit()};
}

// The visit's picture: its warped image, validity and mask downloaded after its submit, with the
// cells the buffer drew.
records::VisitPicture picture_visit(gpu::Context& ctx, const Visit& v, const image::GrayConversion& conversion,
                           const VisitScratch& b, const TrainingBuffer& buffer) {
  records::VisitPicture p;
  p.width = v.view.width;
  p.height = v.view.height;
  p.conversion = conversion;
  p.cells_x = v.view.cells_x();
  const size_t px = size_t(v.view.width) * v.view.height;
  p.gray.resize(px);
  p.validity.resize(px);
  p.mask.resize(v.view.cells());
  ctx.download(b.gray, p.gray.data(), px * 4);
  ctx.download(b.validity, p.validity.data(), px * 4);
  ctx.download(b.mask, p.mask.data(), VkDeviceSize(v.view.cells()) * 4);
  p.sampled = buffer.download_sampled_cells(v.stats.written);
  return p;
}

// The visit's global descriptor over the cells whose centre pixel came from inside the image.
std::vector<float> visit_descriptor(gpu::Context& ctx, const Visit& v, const VisitScratch& b,
                                    const backbone::Backbone& net) {
  const CameraView& view = v.view;
  std::vector<float> validity(size_t(view.width) * view.height);
  ctx.download(b.validity, validity.data(), validity.size() * 4);
  std::vector<uint8_t> valid(view.cells());
  for (uint32_t y = 0; y < view.cells_y(); ++y)
    for (uint32_t x = 0; x < view.cells_x(); ++x) {
      const uint32_t px = std::min(8 * x + 4, view.width - 1), py = std::min(8 * y + 4, view.height - 1);
      valid[size_t(y) * view.cells_x() + x] = validity[size_t(py) * view.width + px] > 0.5f;
    }
  return backbone::download_global_descriptor(ctx, b.features, net.feature_dtype(), net.channels(), view.cells(), valid);
}

uint64_t instances(const TrainingBuffers& buffers) {
  uint64_t n = 0;
  for (const auto& b : buffers) n += b->size();
  return n;
}

bool all_full(const TrainingBuffers& buffers) {
  for (const auto& b : buffers)
    if (!b->full()) return false;
  return true;
}

}  // namespace

FillStats fill_buffers(gpu::Context& ctx, const FillSources& src, const FillOptions& fill,
                       const SamplingOptions& sampling, uint64_t seed, MapObserver* observer,
                       const MapMonitor& monitor, TrainingBuffers& buffers) {
  FillStats st;
  const uint32_t frames = static_cast<uint32_t>(src.inputs.frames.frames.size());
  st.views.resize(frames);
  uint64_t capacity = 0;
  for (const auto& b : buffers) capacity += b->capacity();
  VisitScratch scratch;
  std::vector<double> visit_seconds;
  gpu::Stream s(ctx);
  for (uint32_t pass = 0; pass < fill.max_passes && !all_full(buffers); ++pass) {
    st.passes = pass + 1;
    for (uint32_t fi : permutation(frames, seed, kFrameOrderStream, pass)) {
      if (monitor.stop_requested())
        monitor.interrupted("interrupted during the buffer fill after " + std::to_string(st.visits) + " visits");
      const int32_t slot = src.buffer_of_cluster[src.inputs.clustering.cluster_of[fi]];
      if (slot < 0 || buffers[size_t(slot)]->full()) continue;
      TrainingBuffer& buffer = *buffers[size_t(slot)];
      const auto t_visit = SteadyClock::now();
      const Visit v = visit_frame(ctx, s, scratch, src, fi, pass, fill, sampling, seed, buffer);
      if (pass == 0) st.views[fi] = visit_descriptor(ctx, v, scratch, src.net);
      visit_seconds.push_back(seconds_since(t_visit));
      if (observer && observer->wants_visit(st.visits))
        observer->on_visit(st.visits, src.inputs.frames.frames[fi],
                           picture_visit(ctx, v, src.net.gray_conversion(), scratch, buffer));
      st.visits++;
      st.cells += v.view.cells();
      st.allowed_cells += v.stats.allowed;
      monitor.report({MapProgress::Phase::Fill, instances(buffers), capacity, 0});
    }
  }
  st.median_visit_seconds = median(std::move(visit_seconds));
  return st;
}

}  // namespace focustune::mapping
