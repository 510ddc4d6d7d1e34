#include "mapping/map_scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "backbone/backbone.h"
#include "common/error.h"
#include "common/random.h"
#include "head/head_spec.h"
#include "image/image.h"
#include "image/preprocess.h"
#include "io/ace_dataset.h"
#include "io/colmap_model.h"
#include "io/sfm_match.h"
#include "map/map_file.h"
#include "mapping/sample_cells.h"
#include "mapping/training_buffer.h"
#include "train/head_trainer.h"

namespace focustune::mapping {

namespace {

// Streams of the run's seed, so the frame order, the epoch shuffles and the head initialisation
// never draw the same numbers.
constexpr uint64_t kFrameOrderStream = 0x6f72646572ull;  // "order"
constexpr uint64_t kShuffleStream = 0x73687566ull;       // "shuf"

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Fisher-Yates with counter-based draws: the permutation depends on (seed, stream, round) only.
std::vector<uint32_t> permutation(uint32_t n, uint64_t seed, uint64_t stream, uint64_t round) {
  std::vector<uint32_t> p(n);
  for (uint32_t i = 0; i < n; ++i) p[i] = i;
  CounterRng rng(seed, stream, round);
  for (uint32_t i = n; i > 1; --i) std::swap(p[i - 1], p[rng.next() % i]);
  return p;
}

// Per-visit scratch whose size follows the augmentation's scale: grown, never shrunk.
void ensure(gpu::Context& ctx, gpu::Buffer& b, VkDeviceSize bytes, const char* name) {
  if (b.valid() && b.size() >= bytes) return;
  b = ctx.create_buffer(bytes, name);
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

void check_options(const MapOptions& o) {
  if (o.scene.empty()) fail(ErrorCode::InvalidArgument, "map: no scene folder given");
  if (o.out.empty()) fail(ErrorCode::InvalidArgument, "map: no output map file given");
  if (o.sampling == SamplingMode::Focus && o.sfm.empty())
    fail(ErrorCode::InvalidArgument, "map: --sampling focus needs an SfM model (--sfm)");
  if (o.weights.empty()) fail(ErrorCode::InvalidArgument, "map: no backbone weights given");
  if (o.buffer == 0) fail(ErrorCode::InvalidArgument, "map: the buffer must hold at least one instance");
  if (o.samples_per_image == 0) fail(ErrorCode::InvalidArgument, "map: --samples-per-image must be positive");
  if (o.epochs == 0) fail(ErrorCode::InvalidArgument, "map: --epochs must be positive");
  if (o.batch == 0 || o.batch > 65536) fail(ErrorCode::InvalidArgument, "map: --batch must be in 1..65536");
  if (o.height < 8) fail(ErrorCode::InvalidArgument, "map: --height must be at least 8");
  if (o.head_width == 0) fail(ErrorCode::InvalidArgument, "map: the head width must be positive");
  if (!(o.radius > 0)) fail(ErrorCode::InvalidArgument, "map: --radius must be positive");
  if (o.max_passes == 0) fail(ErrorCode::InvalidArgument, "map: max_passes must be positive");
}

}  // namespace

const char* sampling_name(SamplingMode m) { return m == SamplingMode::Focus ? "focus" : "uniform"; }
const char* seeds_name(SeedMode m) { return m == SeedMode::Observed ? "observed" : "all-visible"; }

MapStats map_scene(gpu::Context& ctx, const MapOptions& o) {
  check_options(o);
  MapStats stats;
  const auto t_fill = Clock::now();

  // Inputs first, so a wrong folder or model is reported before any GPU work.
  io::Dataset scene = io::read_ace_split(o.scene);
  if (o.max_frames > 0 && scene.frames.size() > o.max_frames) scene.frames.resize(o.max_frames);
  const uint32_t frames = static_cast<uint32_t>(scene.frames.size());
  stats.images = frames;

  std::optional<io::SfmModel> model;
  std::vector<int32_t> model_image(frames, -1);
  if (o.sampling == SamplingMode::Focus) {
    model = io::read_colmap_model(o.sfm);
    // Every mapping frame needs its seeds; a frame the model lacks would silently sample nothing.
    model_image = io::match_frames_to_sfm(scene, *model, frames).model_image_of_frame;
  }

  backbone::BackboneOptions bo;
  bo.name = o.backbone;
  bo.weights = o.weights;
  bo.activations = o.activations;
  std::unique_ptr<backbone::Backbone> net = backbone::create_backbone(ctx, bo);
  const nn::DType act = net->feature_dtype();
  const uint32_t C = net->channels();

  std::optional<FocusSeeds> seeds;
  if (model) seeds.emplace(ctx, *model);

  TrainingBufferOptions bopt;
  bopt.capacity = o.buffer;
  bopt.channels = C;
  bopt.feature_type = ctx.info().storage_16bit ? nn::DType::F16 : nn::DType::F32;
  TrainingBuffer buffer(ctx, bopt);

  // --- Buffer fill, as ACE: the frames in a new seeded order each pass, one visit per frame.
  gpu::Buffer gray, validity, features, mask;
  uint64_t cells_total = 0, cells_allowed = 0;
  gpu::Stream s(ctx);
  for (uint32_t pass = 0; pass < o.max_passes && !buffer.full(); ++pass) {
    stats.passes = pass + 1;
    for (uint32_t fi : permutation(frames, o.seed, kFrameOrderStream, pass)) {
      if (buffer.full()) break;
      const io::Frame& f = scene.frames[fi];
      const image::RgbaImage img = image::load_image(f.image_path);
      const image::Augmentation aug = image::sample_augmentation(o.augmentation, o.seed, fi, pass);
      const image::WarpPlan plan =
          image::plan_warp(img.width, img.height, f.intrinsics(img.width, img.height), o.height, aug);
      const CameraView view = warped_view(plan, f.camera_to_world);
      const size_t px = size_t(plan.width) * plan.height;
      const uint32_t cells = view.cells();
      ensure(ctx, gray, px * 4, "map: gray");
      ensure(ctx, validity, px * 4, "map: validity");
      ensure(ctx, features, VkDeviceSize(C) * cells * nn::dtype_bytes(act), "map: features");
      ensure(ctx, mask, VkDeviceSize(cells) * 4, "map: cell mask");
      const gpu::Buffer src = image::upload_image(ctx, img);

      FocusMaskArgs fa;
      fa.sampling = o.sampling;
      fa.seeds = o.seeds;
      fa.radius = o.radius;
      fa.points = seeds ? &*seeds : nullptr;
      fa.model_image = model_image[fi];
      fa.view = view;
      fa.validity = {&validity, 0, px * 4};
      fa.mask = {&mask, 0, VkDeviceSize(cells) * 4};

      VisitInput vi;
      vi.view = view;
      vi.features = {&features, 0, VkDeviceSize(C) * cells * nn::dtype_bytes(act)};
      vi.feature_type = act;
      vi.mask = fa.mask;
      vi.samples = o.samples_per_image;
      vi.key = sampling_key(o.seed, fi, pass);

      image::warp_to_gray(s, src, plan, net->gray_conversion(), img.mean_gray, {&gray, 0, px * 4}, fa.validity);
      net->forward(s, {&gray, 0, px * 4}, plan.height, plan.width, vi.features);
      focus_mask(s, fa);
      buffer.record_visit(s, vi);
      s.submit();  // the backbone reuses its buffers, and commit_visit reads the counts back
      const VisitStats vs = buffer.commit_visit();
      stats.visits++;
      cells_total += cells;
      cells_allowed += vs.allowed;
      if (o.progress) o.progress({MapProgress::Phase::Fill, buffer.size(), buffer.capacity(), 0});
    }
  }
  stats.allowed_cell_fraction = cells_total ? double(cells_allowed) / double(cells_total) : 0;
  stats.instances = buffer.size();
  if (buffer.size() == 0)
    fail(ErrorCode::InvalidArgument, "map: no feature cell of " + o.scene + " was allowed after " +
                                         std::to_string(stats.visits) + " visits (" + sampling_name(o.sampling) +
                                         " sampling, radius " + number(o.radius) + " px): nothing to train on");
  stats.fill_seconds = seconds_since(t_fill);

  // --- Head training: epochs of seeded permutations of the filled instances.
  const auto t_train = Clock::now();
  head::HeadSpec spec;
  spec.in_channels = C;
  spec.width = o.head_width;
  head::HeadParams init = head::init_head(spec, o.seed);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const io::Frame& f : scene.frames) mean += f.camera_to_world.topRightCorner<3, 1>();
  init.mean = mean / double(std::max<uint32_t>(frames, 1));

  const uint32_t size = static_cast<uint32_t>(buffer.size());
  const uint32_t batch = std::min(o.batch, size);
  const uint64_t per_epoch = std::max<uint64_t>(1, size / batch);
  const uint64_t total = std::max<uint64_t>(1, uint64_t(o.epochs) * (size / batch));
  stats.iterations = total;

  train::HeadTrainerOptions topt;
  topt.max_batch = batch;
  train::HeadTrainer trainer(ctx, init, topt);
  const nn::DType bt = buffer.feature_type();
  const gpu::Buffer table = buffer.upload_visit_table();
  const uint32_t visit_count = static_cast<uint32_t>(buffer.visits().size());
  gpu::Buffer bf = ctx.create_buffer(VkDeviceSize(batch) * C * nn::dtype_bytes(bt), "map: batch features");
  gpu::Buffer bp = ctx.create_buffer(VkDeviceSize(batch) * 8, "map: batch pixels");
  gpu::Buffer bv = ctx.create_buffer(VkDeviceSize(batch) * 4, "map: batch visits");
  gpu::Buffer pairs_buffer = ctx.create_buffer(VkDeviceSize(batch) * 8, "map: batch pairs");

  train::HeadBatch hb;
  hb.size = batch;
  hb.features = {&bf};
  hb.feature_type = bt;
  hb.pixels = {&bp};
  hb.visits = {&bv};
  hb.visit_table = {&table};
  hb.visit_count = visit_count;

  const uint64_t chunk_capacity = buffer.chunk_capacity();
  const size_t chunks = buffer.chunks();
  std::vector<uint32_t> perm, pairs(size_t(batch) * 2), per_chunk(chunks + 1);
  std::vector<double> recent;
  for (uint64_t it = 0; it < total; ++it) {
    const uint64_t epoch = it / per_epoch, k = it % per_epoch;
    if (k == 0) perm = permutation(size, o.seed, kShuffleStream, epoch);
    // (index in its chunk, slot) pairs, grouped by chunk so each chunk is one gather.
    std::fill(per_chunk.begin(), per_chunk.end(), 0u);
    for (uint32_t j = 0; j < batch; ++j) per_chunk[perm[k * batch + j] / chunk_capacity + 1]++;
    for (size_t c = 0; c < chunks; ++c) per_chunk[c + 1] += per_chunk[c];
    std::vector<uint32_t> fill(per_chunk.begin(), per_chunk.end() - 1);
    for (uint32_t j = 0; j < batch; ++j) {
      const uint32_t idx = perm[k * batch + j];
      const size_t c = idx / chunk_capacity;
      const uint32_t at = fill[c]++;
      pairs[2 * size_t(at)] = static_cast<uint32_t>(idx - buffer.chunk(c).first);
      pairs[2 * size_t(at) + 1] = j;
    }
    ctx.upload(pairs_buffer, pairs.data(), pairs.size() * 4);
    for (size_t c = 0; c < chunks; ++c) {
      const uint32_t count = per_chunk[c + 1] - per_chunk[c];
      if (count == 0) continue;
      const BufferChunk& ch = buffer.chunk(c);
      train::GatherArgs ga;
      ga.count = count;
      ga.channels = C;
      ga.feature_type = bt;
      ga.capacity = ch.capacity;
      ga.src_features = ch.features();
      ga.src_pixels = ch.pixels();
      ga.src_visits = ch.visits();
      ga.pairs = {&pairs_buffer, VkDeviceSize(per_chunk[c]) * 8, VkDeviceSize(count) * 8};
      ga.slots = batch;
      ga.dst_features = hb.features;
      ga.dst_pixels = hb.pixels;
      ga.dst_visits = hb.visits;
      train::gather_batch(s, ga);
    }
    trainer.step(s, hb, it, total);
    s.submit();
    const train::HeadStepStats st = trainer.download_stats();
    if (it == 0) stats.first_loss = st.mean_loss;
    recent.push_back(st.mean_loss);
    if (recent.size() > 10) recent.erase(recent.begin());
    stats.valid_fraction = st.valid_fraction;
    if (o.progress) o.progress({MapProgress::Phase::Train, it + 1, total, st.mean_loss});
  }
  for (double l : recent) stats.final_loss += l / double(recent.size());

  map::Map m;
  m.backbone = net->name();
  m.backbone_hash = net->weights_hash();
  m.image_height = o.height;
  m.gray_mode = net->gray_conversion().mode == image::GrayMode::Luma ? "luma" : "mean";
  head::HeadParams trained = trainer.download_params();
  trained.mean = init.mean;
  m.clusters.push_back(std::move(trained));
  // Only what the seed determines: the same settings must give a bit-identical file.
  m.metadata["sampling"] = sampling_name(o.sampling);
  if (o.sampling == SamplingMode::Focus) {
    m.metadata["seeds"] = seeds_name(o.seeds);
    m.metadata["radius"] = number(o.radius);
  }
  m.metadata["buffer"] = std::to_string(o.buffer);
  m.metadata["samples_per_image"] = std::to_string(o.samples_per_image);
  m.metadata["epochs"] = std::to_string(o.epochs);
  m.metadata["batch"] = std::to_string(batch);
  m.metadata["seed"] = std::to_string(o.seed);
  m.metadata["images"] = std::to_string(stats.images);
  m.metadata["visits"] = std::to_string(stats.visits);
  m.metadata["instances"] = std::to_string(stats.instances);
  m.metadata["iterations"] = std::to_string(stats.iterations);
  m.metadata["allowed_cells"] = number(stats.allowed_cell_fraction);
  m.metadata["final_loss"] = number(stats.final_loss);
  map::write_map(o.out, m);
  stats.map_bytes = std::filesystem::file_size(o.out);
  stats.train_seconds = seconds_since(t_train);
  return stats;
}

}  // namespace focustune::mapping
