// `focustune map SCENE/train MAP --sfm MODEL`: the buffer fill, the head training and the map
// file (mapping/map_scene.h), with progress on stderr and the stats as JSON for scripts.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cinttypes>
#include <cstdio>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cli/common.h"
#include "cli/progress.h"
#include "cli/setting_options.h"
#include "common/json_writer.h"
#include "common/process_memory.h"
#include "common/version.h"
#include "storage/atomic_file.h"
#include "jobs/map_job.h"
#include "mapping/map_plan.h"
#include "mapping/map_settings.h"

namespace focustune::cli {

namespace {

// `focustune map`'s own options beside the map's settings.
struct MapCommandOptions {
  mapping::MapOptions map;
  std::string json;  // --json: the stats file
  std::set<std::string> given;  // the settings the command line set
};

std::string stats_json(const mapping::MapOptions& o, const mapping::MapStats& st, const gpu::MemoryStats& memory,
                       const gpu::PipelineCache& pipelines, const gpu::Profiler* profiler) {
  JsonObject j;
  j.text("focustune", version_string());  // the build that made the map
  mapping::add_settings_json(o, j);
  j.integer("buffer_capacity", st.buffer_capacity);
  j.integer("images", st.images);
  j.integer("visits", st.visits);
  j.integer("passes", st.passes);
  j.integer("instances", st.instances);
  j.number("allowed_cell_fraction", st.allowed_cell_fraction);
  j.integer("iterations", st.iterations);
  j.number("first_loss", st.first_loss);
  j.number("final_loss", st.final_loss);
  j.boolean("diverged", st.diverged);
  j.number("valid_fraction", st.valid_fraction);
  j.number("fill_seconds", st.fill_seconds);
  j.number("median_visit_seconds", st.median_visit_seconds);
  j.number("train_seconds", st.train_seconds);
  j.number("median_step_seconds", st.median_step_seconds);
  j.integer("map_bytes", st.map_bytes);
  j.integer("resumed_iterations", st.resumed_iterations);
  std::vector<uint64_t> images, instances;
  std::vector<double> losses;
  for (const mapping::ClusterStats& c : st.clusters) {
    images.push_back(c.images);
    instances.push_back(c.instances);
    losses.push_back(c.final_loss);
  }
  j.integers("cluster_images", images);
  j.integers("cluster_instances", instances);
  j.numbers("cluster_final_loss", losses, 6);
  // Peaks over the whole run: the device memory reserved from the driver (what --memory-limit
  // caps), the part of it handed to buffers, and the process's resident host memory.
  j.integer("peak_device_bytes", memory.peak_reserved_bytes);
  j.integer("peak_device_used_bytes", memory.peak_used_bytes);
  j.integer("peak_host_bytes", peak_host_bytes());
  // What creating the run's pipelines cost (the driver's compile; part of fill and train seconds).
  j.integer("pipelines", pipelines.size());
  j.number("pipeline_seconds", pipelines.creation_seconds());
  // With --profile (timestamps), the GPU time of each pipeline's first dispatch, summed: where
  // lavapipe compiles, so on a cold cache the compile pipeline_seconds does not see.
  if (profiler) j.number("pipeline_first_dispatch_seconds", profiler->first_dispatch_total_ms() * 1e-3);
  j.text("pipeline_cache", pipelines.persist_status());
  return j.str();
}

int cmd_map(const GlobalOptions& g, const MapCommandOptions& command) {
  mapping::MapOptions o = command.map;
  const std::string& json_path = command.json;
  std::optional<mapping::MapPlan> plan;
  if (!o.part.plan.empty()) {
    if (!command.given.count("cluster"))
      fail(ErrorCode::InvalidArgument, "map: --plan " + o.part.plan + " needs --cluster I: the cluster this job maps");
    plan = mapping::read_map_plan(o.part.plan);
    mapping::apply_plan_settings(*plan, o.part.plan, command.given, o);
  }
  o.backbone.weights = backbone_weights(g, o.backbone.name, o.backbone.weights);
  gpu::Context ctx(context_options(g));
  // Rates and ETA from the wall clock since each phase's first step ended: the first visit and
  // the first iteration carry the compile of their pipelines (lavapipe compiles at the first
  // dispatch: tens of seconds with a cold cache), which is no part of the rate that follows.
  auto progress = std::make_shared<ProgressLine>(!g.quiet);
  auto started = std::chrono::steady_clock::now();
  auto phase = mapping::MapProgress::Phase::Fill;
  uint64_t visits = 0, first_done = 0;
  bool first = true;
  o.progress = [progress, started, phase, visits, first_done, first](const mapping::MapProgress& p) mutable {
    if (p.phase != phase) {
      phase = p.phase;
      first = true;
      visits = 0;
    }
    ++visits;
    if (first) {  // the clock starts once the first step is done
      first = false;
      started = std::chrono::steady_clock::now();
      first_done = p.done;
      visits = 0;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    char buf[160];
    if (p.phase == mapping::MapProgress::Phase::Fill) {
      std::snprintf(buf, sizeof buf, "%" PRIu64 " of %" PRIu64 " instances, %.1f images/s", p.done, p.total,
                    s > 0 ? visits / s : 0.0);
      progress->update("fill", p.done, p.total, buf);
    } else {
      const double rate = s > 0.5 ? (p.done - first_done) / s : 0.0;
      const double eta = rate > 0 ? (p.total - p.done) / rate : 0.0;
      std::snprintf(buf, sizeof buf, "iteration %" PRIu64 " of %" PRIu64 ", loss %.3f, %.1f%% valid, %.2f it/s, ETA %.0f s",
                    p.done, p.total, p.loss, 100 * p.valid, rate, eta);
      progress->update("train", p.done, p.total, buf);
    }
  };
  // SIGINT/SIGTERM: the job stops at the next visit or iteration (seconds at most), the map is
  // never written (the training's progress is, with --checkpoint), and a second Ctrl-C kills as
  // usual. A second SIGTERM only asks again: a scheduler (Slurm's requeue, a Kubernetes eviction)
  // may signal the job's shell and this process alike, and sends SIGKILL after its grace period.
  static volatile std::sig_atomic_t stop = 0;
  stop = 0;
  auto on_signal = [](int sig) {
    stop = 1;
    if (sig == SIGINT) std::signal(sig, SIG_DFL);
  };
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  o.stop_requested = [] { return stop != 0; };
  struct RestoreSignals {
    ~RestoreSignals() {
      std::signal(SIGINT, SIG_DFL);
      std::signal(SIGTERM, SIG_DFL);
    }
  } restore;
  o.on_resume = [&o, quiet = g.quiet](uint64_t done) {
    if (!quiet)
      std::fprintf(stderr, "focustune: going on from %s (%" PRIu64 " iterations done): the buffer is filled again, "
                           "then the training continues\n", o.checkpoint.file.c_str(), done);
  };
  const jobs::MapJobStats job = [&] {
    try {
      return jobs::map_scene(ctx, o, plan ? &*plan : nullptr);
    } catch (...) {
      progress->finish();
      throw;
    }
  }();
  progress->finish();
  const mapping::MapStats& st = job.mapping;
  if (!json_path.empty()) storage::write_file_atomically(json_path, stats_json(o, st, ctx.memory().stats(), ctx.pipelines(),
                                                               g.profile && ctx.info().timestamps ? &ctx.profiler() : nullptr));
  if (st.buffer_capacity < o.fill.buffer)  // a note even with --quiet: the map is not what was asked for
    std::fprintf(stderr, "focustune: note: --fit-buffer: %" PRIu64 " instances per head instead of %" PRIu64
                         " fitted in GPU memory\n", st.buffer_capacity, o.fill.buffer);
  if (!g.quiet) {
    if (st.clusters.size() > 1)
      for (size_t c = 0; c < st.clusters.size(); ++c)
        std::printf("cluster %zu: %" PRIu64 " images, %" PRIu64 " instances, %" PRIu64 " iterations, loss %.3f\n", c,
                    st.clusters[c].images, st.clusters[c].instances, st.clusters[c].iterations, st.clusters[c].final_loss);
    std::printf("mapped %" PRIu64 " images (%" PRIu64 " visits, %" PRIu64 " instances, %.1f%% of cells allowed) in %.1f s,"
                " trained %" PRIu64 " iterations in %.1f s (loss %.3f -> %.3f) -> %s (%" PRIu64 " bytes)\n",
                st.images, st.visits, st.instances, 100.0 * st.allowed_cell_fraction, st.fill_seconds, st.iterations,
                st.train_seconds, st.first_loss, st.final_loss, o.out.c_str(), st.map_bytes);
    if (st.resumed_iterations > 0)
      std::printf("(%" PRIu64 " of the iterations and their seconds were done by earlier runs, kept in %s)\n",
                  st.resumed_iterations, o.checkpoint.file.c_str());
    if (!o.debug.dir.empty())
      std::printf("debug pictures in %s: masks/ (%" PRIu64 " visits), training.svg, points.ply (%" PRIu64 " points)\n",
                  o.debug.dir.c_str(), std::min<uint64_t>(st.visits, o.debug.visits), job.debug_points);
  }
  print_profile(ctx, g);
  if (st.diverged) {
    // Kept, to look at (focustune info, eval), but the job failed: this map localizes nothing.
    std::fprintf(stderr,
                 "focustune map: training diverged (loss %.3g -> %.3g, %.1f%% valid predictions at the end); %s "
                 "will not localize anything: lower --max-lr (now %g) or raise --batch (now %u)\n",
                 st.first_loss, st.final_loss, 100 * st.valid_fraction, o.out.c_str(), o.training.max_lr,
                 o.training.batch);
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace

void add_map_command(CLI::App& app, const GlobalOptions& g, int& code) {
  // Held by the callback, so the bound options live as long as the App.
  auto o = std::make_shared<MapCommandOptions>();
  CLI::App* cmd = app.add_subcommand("map", "Map a scene: buffer fill, head training, map file");
  add_setting_options(cmd, mapping::map_settings(), o->map, &o->given);
  cmd->add_option("--json", o->json, "Also write the mapping stats to this JSON file");
  cmd->callback([&g, &code, o] { code = run_guarded([&] { return cmd_map(g, *o); }); });
}

}  // namespace focustune::cli
