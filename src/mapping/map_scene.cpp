#include "mapping/map_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "backbone/backbone.h"
#include "common/error.h"
#include "common/statistics.h"
#include "common/stopwatch.h"
#include "debug/debug_dir.h"
#include "debug/map_pictures.h"
#include "gpu/scratch_buffer.h"
#include "head/head_spec.h"
#include "image/image.h"
#include "io/ace_dataset.h"
#include "io/colmap_model.h"
#include "io/image_file.h"
#include "io/sfm_match.h"
#include "map/map_file.h"
#include "mapping/buffer_budget.h"
#include "mapping/buffer_npy.h"
#include "mapping/checkpoint.h"
#include "mapping/clusters.h"
#include "mapping/permutation.h"
#include "mapping/resume.h"
#include "mapping/sample_cells.h"
#include "mapping/train_on_buffer.h"
#include "mapping/training_buffer.h"
#include "nn/ops/image_warp.h"

namespace focustune::mapping {

namespace {

using Clock = SteadyClock;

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
  if (!(o.max_lr > 0) || !std::isfinite(o.max_lr))
    fail(ErrorCode::InvalidArgument, "map: --max-lr must be a positive number");
  if (o.max_passes == 0) fail(ErrorCode::InvalidArgument, "map: max_passes must be positive");
  if (o.clusters == 0) fail(ErrorCode::InvalidArgument, "map: --clusters must be at least 1");
  if (!(o.checkpoint_seconds >= 0) || !std::isfinite(o.checkpoint_seconds))
    fail(ErrorCode::InvalidArgument, "map: --checkpoint-every must be a number of seconds >= 0");
}

// One visit's picture (debug/map_pictures.h): its warped image, validity and mask downloaded
// after the visit's submit, with the cells the buffer drew.
void picture_visit(gpu::Context& ctx, const std::string& path, const CameraView& view,
                   const image::GrayConversion& conversion, const gpu::Buffer& gray, const gpu::Buffer& validity,
                   const gpu::Buffer& mask, const TrainingBuffer& buffer, uint32_t written) {
  debug::MaskPicture p;
  p.width = view.width;
  p.height = view.height;
  p.conversion = conversion;
  p.cells_x = view.cells_x();
  const size_t px = size_t(view.width) * view.height;
  p.gray.resize(px);
  p.validity.resize(px);
  p.mask.resize(view.cells());
  ctx.download(gray, p.gray.data(), px * 4);
  ctx.download(validity, p.validity.data(), px * 4);
  ctx.download(mask, p.mask.data(), VkDeviceSize(view.cells()) * 4);
  p.sampled = buffer.download_sampled_cells(written);
  debug::write_mask_picture(path, p);
}

}  // namespace

bool training_diverged(double first_loss, double final_loss) {
  return !std::isfinite(final_loss) || final_loss > 10 * first_loss;
}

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
  for (const io::Frame& f : scene.frames) io::check_image_decodes(f.image_path);
  if (o.clusters > frames)
    fail(ErrorCode::InvalidArgument, "map: " + std::to_string(o.clusters) + " clusters for " +
                                         std::to_string(frames) + " mapping frames of " + o.scene);
  std::vector<Eigen::Vector3d> centres;
  for (const io::Frame& f : scene.frames) centres.push_back(f.camera_to_world.topRightCorner<3, 1>());
  const Clustering clustering = cluster_cameras(centres, o.clusters, o.seed);

  std::optional<io::SfmModel> model;
  std::vector<int32_t> model_image(frames, -1);
  if (o.sampling == SamplingMode::Focus) {
    model = io::read_colmap_model(o.sfm);
    // Every mapping frame needs its seeds; a frame the model lacks would silently sample nothing.
    model_image = io::match_frames_to_sfm(scene, *model, frames).model_image_of_frame;
  }
  const bool debug = !o.debug_dir.empty();
  if (debug) debug::make_directory(o.debug_dir + "/masks");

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
  bopt.channels = C;
  bopt.feature_type = ctx.info().storage_16bit ? nn::DType::F16 : nn::DType::F32;
  BufferBudgetRequest budget;
  budget.instances = o.buffer;
  budget.clusters = o.clusters;
  budget.channels = C;
  budget.feature_type = bopt.feature_type;
  budget.batch = o.batch;
  budget.head_width = o.head_width;
  budget.allow_fewer = o.fit_buffer;

  // A checkpoint to go on from is checked before the fill, so wrong settings fail in seconds.
  const bool checkpointing = !o.checkpoint.empty();
  std::optional<MapCheckpoint> resume;
  if (checkpointing && std::filesystem::exists(o.checkpoint)) resume = read_checkpoint(o.checkpoint);
  // --fit-buffer fits the buffer to the memory free now; a resume keeps the capacity it trained on.
  if (resume && o.fit_buffer) {
    const uint64_t saved = checkpoint_buffer_capacity(*resume);
    if (saved > 0 && saved <= o.buffer) {
      budget.instances = saved;
      budget.allow_fewer = false;
    }
  }
  bopt.capacity = plan_training_buffers(ctx, budget).instances;
  stats.buffer_capacity = bopt.capacity;
  std::map<std::string, std::string> settings;
  if (checkpointing) {
    RunFacts facts;
    facts.backbone = net->name();
    facts.backbone_hash = net->weights_hash();
    facts.device = ctx.info().name;
    facts.driver = ctx.info().driver_info;
    facts.buffer_capacity = bopt.capacity;
    facts.buffer_type = bopt.feature_type;
    facts.frames = frames;
    facts.cluster_means = clustering.means;
    settings = checkpoint_settings(o, facts);
  }
  if (resume) {
    check_same_settings(o.checkpoint, resume->settings, settings);
    if (resume->buffer_hashes.size() != o.clusters)
      fail(ErrorCode::Format, o.checkpoint + ": holds " + std::to_string(resume->buffer_hashes.size()) +
                                  " buffer hashes for " + std::to_string(o.clusters) + " clusters");
    if (o.on_resume) {
      uint64_t done = 0;
      for (const TrainingProgress& h : resume->heads) done += h.history.iterations();
      o.on_resume(done);
    }
  }
  std::vector<std::unique_ptr<TrainingBuffer>> buffers;
  for (uint32_t c = 0; c < o.clusters; ++c) buffers.push_back(std::make_unique<TrainingBuffer>(ctx, bopt));
  auto all_full = [&] {
    for (const auto& b : buffers)
      if (!b->full()) return false;
    return true;
  };
  auto filled = [&] {
    uint64_t n = 0;
    for (const auto& b : buffers) n += b->size();
    return n;
  };
  const uint64_t capacity = bopt.capacity * o.clusters;

  // --- Buffer fill, as ACE: the frames in a new seeded order each pass, one visit per frame,
  // into the buffer of the frame's cluster.
  gpu::Buffer gray, validity, features, mask;
  uint64_t cells_total = 0, cells_allowed = 0;
  std::vector<double> visit_seconds;  // decode to committed samples, for the median
  gpu::Stream s(ctx);
  for (uint32_t pass = 0; pass < o.max_passes && !all_full(); ++pass) {
    stats.passes = pass + 1;
    for (uint32_t fi : permutation(frames, o.seed, kFrameOrderStream, pass)) {
      if (o.stop_requested && o.stop_requested())
        fail(ErrorCode::Interrupted, "map: interrupted during the buffer fill after " + std::to_string(stats.visits) +
                                         " visits; " + o.out + " was not written");
      TrainingBuffer& buffer = *buffers[clustering.cluster_of[fi]];
      if (buffer.full()) continue;
      const auto t_visit = Clock::now();
      const io::Frame& f = scene.frames[fi];
      const image::RgbaImage img = io::load_image(f.image_path);
      const image::Augmentation aug = image::sample_augmentation(o.augmentation, o.seed, fi, pass);
      const image::WarpPlan plan =
          image::plan_warp(img.width, img.height, f.intrinsics(img.width, img.height), o.height, aug);
      const CameraView view = warped_view(plan, f.camera_to_world);
      const size_t px = size_t(plan.width) * plan.height;
      const uint32_t cells = view.cells();
      gpu::ensure_buffer_size(ctx, gray, px * 4, "map: gray");
      gpu::ensure_buffer_size(ctx, validity, px * 4, "map: validity");
      gpu::ensure_buffer_size(ctx, features, VkDeviceSize(C) * cells * nn::dtype_bytes(act), "map: features");
      gpu::ensure_buffer_size(ctx, mask, VkDeviceSize(cells) * 4, "map: cell mask");
      const gpu::Buffer src = nn::upload_image(ctx, img);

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

      nn::warp_to_gray(s, src, plan, net->gray_conversion(), img.mean_gray, {&gray, 0, px * 4}, fa.validity);
      net->forward(s, {&gray, 0, px * 4}, plan.height, plan.width, vi.features);
      focus_mask(s, fa);
      buffer.record_visit(s, vi);
      s.submit();  // the backbone reuses its buffers, and commit_visit reads the counts back
      const VisitStats vs = buffer.commit_visit();
      visit_seconds.push_back(seconds_since(t_visit));
      if (debug && stats.visits < o.debug_visits)
        picture_visit(ctx, debug::mask_picture_path(o.debug_dir, stats.visits, f.name), view, net->gray_conversion(),
                      gray, validity, mask, buffer, vs.written);
      stats.visits++;
      cells_total += cells;
      cells_allowed += vs.allowed;
      if (o.progress) o.progress({MapProgress::Phase::Fill, filled(), capacity, 0});
    }
  }
  stats.allowed_cell_fraction = cells_total ? double(cells_allowed) / double(cells_total) : 0;
  stats.instances = filled();
  for (uint32_t c = 0; c < o.clusters; ++c)
    if (buffers[c]->size() == 0)
      fail(ErrorCode::InvalidArgument,
           "map: no feature cell of " + o.scene + (o.clusters > 1 ? " (cluster " + std::to_string(c) + ")" : "") +
               " was allowed after " + std::to_string(stats.visits) + " visits (" + sampling_name(o.sampling) +
               " sampling, radius " + number(o.radius) + " px): nothing to train on");
  stats.fill_seconds = seconds_since(t_fill);
  stats.median_visit_seconds = median(std::move(visit_seconds));
  if (debug && o.debug_buffer)
    for (uint32_t c = 0; c < o.clusters; ++c)
      write_buffer_npy(*buffers[c], o.debug_dir + "/buffer" + std::to_string(c));
  std::vector<uint64_t> buffer_hashes;
  if (checkpointing)
    for (uint32_t c = 0; c < o.clusters; ++c) {
      buffer_hashes.push_back(buffers[c]->content_hash());
      if (resume && resume->buffer_hashes[c] != buffer_hashes[c])
        fail(ErrorCode::InvalidArgument,
             "map: the training buffer" + (o.clusters > 1 ? " of cluster " + std::to_string(c) : std::string()) +
                 " filled differently from the run that wrote " + o.checkpoint +
                 " (another device, driver or input files?), so its training cannot go on here; delete the "
                 "checkpoint to start over");
    }

  // --- Head training, one head per cluster, each on its own buffer.
  const auto t_train = Clock::now();
  head::HeadSpec spec;
  spec.in_channels = C;
  spec.width = o.head_width;
  TrainOnBufferOptions topt;
  topt.epochs = o.epochs;
  topt.batch = o.batch;
  topt.max_lr = o.max_lr;
  topt.seed = o.seed;
  topt.stop_requested = o.stop_requested;
  std::vector<uint64_t> iterations;
  for (const auto& b : buffers) iterations.push_back(training_iterations(b->size(), topt));
  uint64_t all_iterations = 0;
  for (uint64_t n : iterations) all_iterations += n;
  stats.iterations = all_iterations;
  if (resume) check_resumed_heads(o.checkpoint, *resume, head::parameter_count(spec), iterations);

  map::Map m;
  uint32_t batch = 0;
  uint64_t done = 0;
  std::vector<double> step_seconds;  // every iteration this run made, for the median
  std::vector<debug::TrainingRow> curve;  // per iteration of every head, for the debug curve and table
  // Checkpoints: the heads trained so far plus the one in training.
  std::vector<TrainingProgress> finished;
  const double seconds_before = resume ? resume->train_seconds : 0;
  auto last_checkpoint = Clock::now();
  if (checkpointing) {
    topt.checkpoint_due = [&] { return seconds_since(last_checkpoint) >= o.checkpoint_seconds; };
    topt.checkpoint = [&](const TrainingProgress& current) {
      MapCheckpoint ck;
      ck.settings = settings;
      ck.buffer_hashes = buffer_hashes;
      ck.train_seconds = seconds_before + seconds_since(t_train);
      ck.heads = finished;
      ck.heads.push_back(current);
      write_checkpoint(o.checkpoint, ck);
      last_checkpoint = Clock::now();
    };
  }
  for (uint32_t c = 0; c < o.clusters; ++c) {
    // Cluster 0 draws exactly what a single-head map draws, so --clusters 1 changes nothing.
    head::HeadParams init = head::init_head(spec, o.seed + c);
    init.mean = clustering.means[c];
    topt.shuffle_stream = c;
    const auto record = [&](uint64_t it, double loss, double valid) {
      if (debug) curve.push_back({c, it, train::one_cycle_lr(it, iterations[c], {topt.max_lr}), loss, valid});
    };
    topt.resume = resume && c < resume->heads.size() ? &resume->heads[c] : nullptr;
    if (topt.resume) {
      const TrainingHistory& h = topt.resume->history;
      done += h.iterations();
      stats.resumed_iterations += h.iterations();
      for (uint64_t it = 0; it < h.iterations(); ++it) record(it, h.loss[it], h.valid[it]);
    }
    topt.on_iteration = [&](uint64_t it, uint64_t, double loss, double valid) {
      ++done;
      record(it, loss, valid);
      if (o.progress) o.progress({MapProgress::Phase::Train, done, all_iterations, loss, valid});
    };
    TrainedHead trained = [&] {
      try {
        return train_on_buffer(ctx, *buffers[c], init, topt);
      } catch (const Error& e) {
        if (e.code() != ErrorCode::Interrupted) throw;
        fail(ErrorCode::Interrupted, std::string("map: ") + e.what() + "; " + o.out + " was not written" +
                                         (checkpointing ? "; the progress is kept in " + o.checkpoint +
                                                              ", and the same command goes on from there"
                                                        : std::string()));
      }
    }();
    if (checkpointing) finished.push_back(std::move(trained.progress));
    step_seconds.insert(step_seconds.end(), trained.step_seconds.begin(), trained.step_seconds.end());
    if (c == 0) stats.first_loss = trained.first_loss;
    stats.final_loss += trained.final_loss / o.clusters;
    stats.valid_fraction += trained.valid_fraction / o.clusters;
    batch = trained.batch;
    // A head whose weights overflowed cannot be stored (the map writer refuses non-finite
    // values): say why instead of letting the writer complain about a layer.
    if (const head::Layer* l = head::first_non_finite_layer(trained.params)) {
      // Its checkpoint holds the same overflowed weights; the advice below means a new run.
      std::error_code ignored;
      if (checkpointing) std::filesystem::remove(o.checkpoint, ignored);
      fail(ErrorCode::InvalidArgument,
           "map: training diverged" + (o.clusters > 1 ? " (cluster " + std::to_string(c) + ")" : std::string()) +
               ": the head's weights are no longer finite (layer " + l->name + "; batch loss " +
               number(trained.first_loss) + " -> " + number(trained.final_loss) + "), so " + o.out +
               " was not written; lower --max-lr (now " + number(o.max_lr) + ") or raise --batch (now " +
               std::to_string(trained.batch) + ")");
    }
    const bool diverged = training_diverged(trained.first_loss, trained.final_loss);
    stats.diverged = stats.diverged || diverged;
    stats.clusters.push_back({clustering.sizes[c], buffers[c]->size(), trained.iterations, trained.final_loss,
                              trained.valid_fraction, diverged});
    m.clusters.push_back(std::move(trained.params));
  }

  m.backbone = net->name();
  m.backbone_hash = net->weights_hash();
  m.image_height = o.height;
  m.gray_mode = net->gray_conversion().mode == image::GrayMode::Luma ? "luma" : "mean";
  // Only what the seed determines: the same settings must give a bit-identical file.
  m.metadata["sampling"] = sampling_name(o.sampling);
  if (o.sampling == SamplingMode::Focus) {
    m.metadata["seeds"] = seeds_name(o.seeds);
    m.metadata["radius"] = number(o.radius);
  }
  m.metadata["buffer"] = std::to_string(stats.buffer_capacity);
  m.metadata["clusters"] = std::to_string(o.clusters);
  m.metadata["samples_per_image"] = std::to_string(o.samples_per_image);
  m.metadata["epochs"] = std::to_string(o.epochs);
  m.metadata["batch"] = std::to_string(batch);
  m.metadata["max_lr"] = number(o.max_lr);
  m.metadata["seed"] = std::to_string(o.seed);
  m.metadata["images"] = std::to_string(stats.images);
  m.metadata["visits"] = std::to_string(stats.visits);
  m.metadata["instances"] = std::to_string(stats.instances);
  m.metadata["iterations"] = std::to_string(stats.iterations);
  m.metadata["allowed_cells"] = number(stats.allowed_cell_fraction);
  m.metadata["final_loss"] = number(stats.final_loss);
  map::write_map(o.out, m);
  stats.map_bytes = std::filesystem::file_size(o.out);
  stats.train_seconds = seconds_before + seconds_since(t_train);
  stats.median_step_seconds = median(std::move(step_seconds));
  if (checkpointing) {
    std::error_code ignored;  // one left behind would only make the same command skip its training
    std::filesystem::remove(o.checkpoint, ignored);
  }
  if (debug) {
    debug::write_training_curve(o.debug_dir + "/training.svg", curve);
    debug::write_training_table(o.debug_dir + "/training.tsv", curve);
  }
  return stats;
}

}  // namespace focustune::mapping
