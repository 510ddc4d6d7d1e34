#include "mapping/map_scene.h"

#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "backbone/backbone.h"
#include "common/error.h"
#include "common/statistics.h"
#include "common/stopwatch.h"
#include "storage/atomic_file.h"
#include "mapping/buffer_budget.h"
#include "mapping/buffer_fill.h"
#include "mapping/map_inputs.h"
#include "mapping/map_monitor.h"
#include "mapping/map_settings.h"
#include "mapping/resume.h"
#include "mapping/scene_map.h"
#include "mapping/train_heads.h"
#include "mapping/training_checkpoints.h"

namespace focustune::mapping {

namespace {

// The clusters this run maps, in buffer order: every cluster, or a plan's one (options.part).
std::vector<uint32_t> mapped_clusters(const MapOptions& o, const MapInputs& in) {
  const uint32_t n = uint32_t(in.clustering.means.size());
  if (o.part.plan.empty()) {
    std::vector<uint32_t> all(n);
    for (uint32_t c = 0; c < n; ++c) all[c] = c;
    return all;
  }
  if (in.plan_id.empty())
    fail(ErrorCode::InvalidArgument, "map: --plan " + o.part.plan + ": the inputs do not hold its clustering");
  if (o.part.cluster >= n)
    fail(ErrorCode::InvalidArgument, "map: --cluster " + std::to_string(o.part.cluster) + ", but " + o.part.plan +
                                         " has clusters 0 to " + std::to_string(n - 1));
  return {o.part.cluster};
}

std::vector<int32_t> buffer_of_cluster(const std::vector<uint32_t>& mapped, const MapInputs& in) {
  std::vector<int32_t> slot(in.clustering.means.size(), -1);
  for (size_t k = 0; k < mapped.size(); ++k) slot[mapped[k]] = int32_t(k);
  return slot;
}

// The training buffers' layout and capacity: `fill.buffer` instances each when they fit next to
// the training's working set, else as many as fit with --fit-buffer (a resume keeps the capacity
// it trained on, not what happens to be free now).
TrainingBufferOptions plan_buffers(gpu::Context& ctx, const FillOptions& fill, const TrainingOptions& training,
                                   uint32_t clusters, uint32_t channels, const std::optional<MapCheckpoint>& resumed) {
  TrainingBufferOptions b;
  b.channels = channels;
  b.feature_type = ctx.info().storage_16bit ? nn::DType::F16 : nn::DType::F32;
  BufferBudgetRequest r{fill.buffer, fill.fit_buffer, clusters, channels, b.feature_type, training};
  const uint64_t saved = resumed && fill.fit_buffer ? checkpoint_buffer_capacity(*resumed) : 0;
  if (saved > 0 && saved <= fill.buffer) {
    r.instances = saved;
    r.allow_fewer = false;
  }
  b.capacity = plan_training_buffers(ctx, r).instances;
  return b;
}

// This run's checkpoint settings; with a checkpoint to go on from, checked against its own (so
// wrong settings fail in seconds, before the fill).
std::map<std::string, std::string> resume_settings(gpu::Context& ctx, const MapOptions& o, const MapInputs& in,
                                                   const backbone::Backbone& net, const TrainingBufferOptions& b,
                                                   uint32_t buffers, const std::optional<MapCheckpoint>& resumed) {
  if (o.checkpoint.file.empty()) return {};
  const std::string part = in.plan_id.empty() ? "" : in.plan_id + " cluster " + std::to_string(o.part.cluster);
  const RunFacts facts{net.weights_hash(), net.feature_dtype(), ctx.info().name, ctx.info().driver_info, b.capacity,
                       b.feature_type, uint32_t(in.frames.frames.size()), in.clustering.means, part};
  std::map<std::string, std::string> settings = checkpoint_settings(o, facts);
  if (resumed) {
    check_resume(o.checkpoint.file, *resumed, settings, buffers);
    uint64_t done = 0;
    for (const TrainingProgress& h : resumed->heads) done += h.history.iterations();
    if (o.on_resume) o.on_resume(done);
  }
  return settings;
}

TrainingBuffers make_buffers(gpu::Context& ctx, const TrainingBufferOptions& b, uint32_t clusters) {
  TrainingBuffers buffers;
  for (uint32_t c = 0; c < clusters; ++c) buffers.push_back(std::make_unique<TrainingBuffer>(ctx, b));
  return buffers;
}

void refuse_empty_buffers(const TrainingBuffers& buffers, const std::vector<uint32_t>& mapped, const FillStats& fill,
                          const MapOptions& o) {
  for (uint32_t k = 0; k < buffers.size(); ++k)
    if (buffers[k]->size() == 0)
      fail(ErrorCode::InvalidArgument,
           "map: no feature cell of " + o.input.scene +
               (o.clusters > 1 ? " (cluster " + std::to_string(mapped[k]) + ")" : "") +
               " was allowed after " + std::to_string(fill.visits) + " visits (" + setting_text(o, "sampling") +
               " sampling, radius " + setting_text(o, "radius") + " px): nothing to train on");
}

void add_fill_stats(MapStats& st, const FillStats& fill, const TrainingBuffers& buffers) {
  st.visits = fill.visits;
  st.passes = fill.passes;
  st.cells = fill.cells;
  st.allowed_cells = fill.allowed_cells;
  st.allowed_cell_fraction = fill.cells ? double(fill.allowed_cells) / double(fill.cells) : 0;
  for (const auto& b : buffers) st.instances += b->size();
  st.median_visit_seconds = fill.median_visit_seconds;
}

void add_training_stats(MapStats& st, const TrainedHeads& trained, const std::vector<uint32_t>& mapped,
                        const MapInputs& in, const TrainingBuffers& buffers) {
  const uint32_t clusters = uint32_t(trained.heads.size());
  std::vector<double> step_seconds;
  for (uint32_t c = 0; c < clusters; ++c) {
    const TrainedHead& h = trained.heads[c];
    step_seconds.insert(step_seconds.end(), h.step_seconds.begin(), h.step_seconds.end());
    st.final_loss += h.final_loss / clusters;
    st.valid_fraction += h.valid_fraction / clusters;
    const bool diverged = training_diverged(h.first_loss, h.final_loss);
    st.diverged = st.diverged || diverged;
    st.clusters.push_back({in.clustering.sizes[mapped[c]], buffers[c]->size(), h.iterations, h.final_loss, h.valid_fraction,
                           diverged});
  }
  st.first_loss = trained.heads.at(0).first_loss;
  st.iterations = trained.iterations;
  st.resumed_iterations = trained.resumed_iterations;
  st.median_step_seconds = median(std::move(step_seconds));
}

// Per mapped cluster, its frames' first-visit descriptors in frame order: what a query is compared
// with to choose the heads to run. None at all when a cluster has none (a tiny buffer filled
// before its frames' turn): then every query runs every head.
std::vector<map::ClusterViews> cluster_views(const FillStats& fill, const std::vector<uint32_t>& mapped,
                                             const MapInputs& in) {
  std::vector<map::ClusterViews> views(mapped.size());
  for (size_t k = 0; k < mapped.size(); ++k) {
    for (size_t f = 0; f < fill.views.size(); ++f) {
      if (in.clustering.cluster_of[f] != mapped[k] || fill.views[f].empty()) continue;
      views[k].dims = uint32_t(fill.views[f].size());
      views[k].descriptors.insert(views[k].descriptors.end(), fill.views[f].begin(), fill.views[f].end());
    }
    if (views[k].dims == 0) return {};
  }
  return views;
}

}  // namespace

bool training_diverged(double first_loss, double final_loss) {
  return !std::isfinite(final_loss) || final_loss > 10 * first_loss;
}

MappedScene map_scene(gpu::Context& ctx, const MapInputs& in, const MapOptions& o, MapObserver* observer) {
  check_map_options(o);
  if (!o.backbone.in_memory)
    fail(ErrorCode::InvalidArgument, "map: no backbone weights in memory (" + o.backbone.name + ")");
  if (o.sampling.mode == SamplingMode::Focus && !in.model)
    fail(ErrorCode::InvalidArgument, "map: --sampling focus needs an SfM model");
  const MapMonitor monitor(o);
  const std::vector<uint32_t> mapped = mapped_clusters(o, in);
  const uint32_t heads = uint32_t(mapped.size());
  MapStats st;
  const auto t_fill = SteadyClock::now();
  for (uint32_t c : mapped) st.images += in.clustering.sizes[c];
  // Tuning the tail: the buffer holds what the tail reads, and each head starts its tail from the
  // backbone's own layers.
  backbone::BackboneOptions bo = o.backbone;
  std::optional<backbone::TailWeights> tail;
  if (o.training.tune_backbone) {
    bo.output = backbone::BackboneOutput::TailPatches;
    tail = backbone::tail_weights(o.backbone.name, *o.backbone.in_memory);
  }
  const std::unique_ptr<backbone::Backbone> net = backbone::create_backbone(ctx, bo);
  std::optional<FocusSeeds> seeds;
  if (in.model) seeds.emplace(ctx, *in.model);
  const std::optional<MapCheckpoint> resumed = read_resume_checkpoint(o.checkpoint);
  const TrainingBufferOptions layout = plan_buffers(ctx, o.fill, o.training, heads, net->channels(), resumed);
  st.buffer_capacity = layout.capacity;
  std::map<std::string, std::string> settings = resume_settings(ctx, o, in, *net, layout, heads, resumed);

  TrainingBuffers buffers = make_buffers(ctx, layout, heads);
  const FillSources sources{in, *net, seeds ? &*seeds : nullptr, buffer_of_cluster(mapped, in)};
  const FillStats fill = fill_buffers(ctx, sources, o.fill, o.sampling, o.seed, observer, monitor, buffers);
  add_fill_stats(st, fill, buffers);
  refuse_empty_buffers(buffers, mapped, fill, o);
  st.fill_seconds = seconds_since(t_fill);
  if (observer) observer->on_buffers_filled(buffers);

  std::vector<uint64_t> hashes;
  if (!o.checkpoint.file.empty()) hashes = buffer_hashes(buffers, resumed, o.checkpoint.file);
  const auto t_train = SteadyClock::now();
  TrainingCheckpoints checkpoints(o.checkpoint, resumed ? &*resumed : nullptr, std::move(settings), std::move(hashes));
  std::vector<records::TrainingRow> curve;
  const bool rows = observer && observer->wants_training_rows();
  const TrainedHeads trained =
      train_heads(ctx, buffers, mapped, in.clustering, o.training, o.seed, checkpoints, monitor, rows ? &curve : nullptr,
                  tail ? &*tail : nullptr);
  add_training_stats(st, trained, mapped, in, buffers);
  MappedScene out;
  const PartRecord part{in.plan_id, o.part.cluster, ctx.info().name + " (" + ctx.info().driver_info + ")"};
  out.map = make_scene_map(o, *net, *o.backbone.in_memory, trained, st, in.plan_id.empty() ? nullptr : &part);
  out.map.views = cluster_views(fill, mapped, in);
  const std::string bytes = map::encode_map(out.map);
  if (!o.out.empty()) storage::write_file_atomically(o.out, bytes);
  st.map_bytes = bytes.size();
  st.train_seconds = checkpoints.seconds_before() + seconds_since(t_train);
  checkpoints.remove();
  if (rows) observer->on_training_rows(curve);
  out.stats = st;
  return out;
}

}  // namespace focustune::mapping
