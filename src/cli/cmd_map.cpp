// `focustune map SCENE/train MAP --sfm MODEL`: the buffer fill, the head training and the map
// file (mapping/map_scene.h), with progress on stderr and the stats as JSON for scripts.
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <string>

#include "cli/common.h"
#include "common/json_writer.h"
#include "io/atomic_file.h"
#include "mapping/map_scene.h"

namespace focustune::cli {

int cmd_map(const GlobalOptions& g, const mapping::MapOptions& options, const std::string& precision,
            const std::string& json_path);

namespace {

std::string stats_json(const mapping::MapOptions& o, const mapping::MapStats& st) {
  JsonObject j;
  j.text("scene", o.scene);
  j.text("map", o.out);
  j.text("sampling", mapping::sampling_name(o.sampling));
  j.text("seeds", mapping::seeds_name(o.seeds));
  j.number("radius", o.radius);
  j.integer("buffer", o.buffer);
  j.integer("samples_per_image", o.samples_per_image);
  j.integer("epochs", o.epochs);
  j.integer("batch", o.batch);
  j.integer("seed", o.seed);
  j.text("backbone", o.backbone);
  j.integer("height", o.height);
  j.integer("images", st.images);
  j.integer("visits", st.visits);
  j.integer("passes", st.passes);
  j.integer("instances", st.instances);
  j.number("allowed_cell_fraction", st.allowed_cell_fraction);
  j.integer("iterations", st.iterations);
  j.number("first_loss", st.first_loss);
  j.number("final_loss", st.final_loss);
  j.number("valid_fraction", st.valid_fraction);
  j.number("fill_seconds", st.fill_seconds);
  j.number("train_seconds", st.train_seconds);
  j.integer("map_bytes", st.map_bytes);
  return j.str();
}

}  // namespace

int cmd_map(const GlobalOptions& g, const mapping::MapOptions& options, const std::string& precision,
            const std::string& json_path) {
  mapping::MapOptions o = options;
  o.weights = backbone_weights(g, o.backbone, o.weights);
  gpu::Context ctx(context_options(g));
  o.activations = activation_dtype(ctx, precision);
  if (!g.quiet) {
    // On a terminal: one line per phase, rewritten in place. Otherwise (logs, CI): a plain line
    // every 10%.
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    o.progress = [tty, last = uint64_t(-1), open = false, phase = mapping::MapProgress::Phase::Fill](
                     const mapping::MapProgress& p) mutable {
      if (p.phase != phase && open) std::fprintf(stderr, "\n");  // a fill that stopped short of 100%
      if (p.phase != phase) last = uint64_t(-1);
      phase = p.phase;
      uint64_t pct = p.total ? p.done * 100 / p.total : 100;
      if (!tty) pct = pct / 10 * 10;
      if (pct == last && p.done != p.total) return;
      last = pct;
      if (!tty) {
        if (p.phase == mapping::MapProgress::Phase::Fill)
          std::fprintf(stderr, "fill   %3" PRIu64 "%% (%" PRIu64 " of %" PRIu64 " instances)\n", pct, p.done, p.total);
        else
          std::fprintf(stderr, "train  %3" PRIu64 "%% (iteration %" PRIu64 " of %" PRIu64 ", loss %.3f)\n", pct, p.done,
                       p.total, p.loss);
        return;
      }
      if (p.phase == mapping::MapProgress::Phase::Fill)
        std::fprintf(stderr, "\rfill   %3" PRIu64 "%% (%" PRIu64 " of %" PRIu64 " instances)", pct, p.done, p.total);
      else
        std::fprintf(stderr, "\rtrain  %3" PRIu64 "%% (iteration %" PRIu64 " of %" PRIu64 ", loss %.3f)", pct, p.done,
                     p.total, p.loss);
      open = p.done != p.total;
      if (!open) std::fprintf(stderr, "\n");
    };
  }
  const mapping::MapStats st = mapping::map_scene(ctx, o);
  if (!json_path.empty()) io::write_file_atomically(json_path, stats_json(o, st));
  if (!g.quiet) {
    std::printf("mapped %" PRIu64 " images (%" PRIu64 " visits, %" PRIu64 " instances, %.1f%% of cells allowed) in %.1f s,"
                " trained %" PRIu64 " iterations in %.1f s (loss %.3f -> %.3f) -> %s (%" PRIu64 " bytes)\n",
                st.images, st.visits, st.instances, 100.0 * st.allowed_cell_fraction, st.fill_seconds, st.iterations,
                st.train_seconds, st.first_loss, st.final_loss, o.out.c_str(), st.map_bytes);
  }
  print_profile(ctx, g);
  return kExitOk;
}

}  // namespace focustune::cli
