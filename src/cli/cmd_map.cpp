// `focustune map SCENE/train MAP --sfm MODEL`: the buffer fill, the head training and the map
// file (mapping/map_scene.h), with progress on stderr and the stats as JSON for scripts.
#include <unistd.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <string>

#include "cli/common.h"
#include "common/shared_data.h"
#include "io/atomic_file.h"
#include "mapping/map_scene.h"

namespace focustune::cli {

int cmd_map(const GlobalOptions& g, const mapping::MapOptions& options, const std::string& precision,
            const std::string& json_path);

namespace {

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

std::string stats_json(const mapping::MapOptions& o, const mapping::MapStats& st) {
  std::string j = "{\n";
  auto field = [&](const char* k, const std::string& v, bool last = false) {
    j += std::string("  \"") + k + "\": " + v + (last ? "\n" : ",\n");
  };
  auto text = [](const std::string& s) {
    std::string q = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') q += '\\';
      if (static_cast<unsigned char>(c) < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof(buf), "\\u%04x", c);
        q += buf;
        continue;
      }
      q += c;
    }
    return q + "\"";
  };
  field("scene", text(o.scene));
  field("map", text(o.out));
  field("sampling", text(mapping::sampling_name(o.sampling)));
  field("seeds", text(mapping::seeds_name(o.seeds)));
  field("radius", json_number(o.radius));
  field("buffer", std::to_string(o.buffer));
  field("samples_per_image", std::to_string(o.samples_per_image));
  field("epochs", std::to_string(o.epochs));
  field("batch", std::to_string(o.batch));
  field("seed", std::to_string(o.seed));
  field("backbone", text(o.backbone));
  field("height", std::to_string(o.height));
  field("images", std::to_string(st.images));
  field("visits", std::to_string(st.visits));
  field("passes", std::to_string(st.passes));
  field("instances", std::to_string(st.instances));
  field("allowed_cell_fraction", json_number(st.allowed_cell_fraction));
  field("iterations", std::to_string(st.iterations));
  field("first_loss", json_number(st.first_loss));
  field("final_loss", json_number(st.final_loss));
  field("valid_fraction", json_number(st.valid_fraction));
  field("fill_seconds", json_number(st.fill_seconds));
  field("train_seconds", json_number(st.train_seconds));
  field("map_bytes", std::to_string(st.map_bytes), true);
  return j + "}\n";
}

}  // namespace

int cmd_map(const GlobalOptions& g, const mapping::MapOptions& options, const std::string& precision,
            const std::string& json_path) {
  mapping::MapOptions o = options;
  if (o.weights.empty()) {
    if (o.backbone != "xfeat")
      fail(ErrorCode::InvalidArgument, "--backbone " + o.backbone + " needs --weights (ACE's ace_encoder_pretrained.pt)");
    o.weights = find_shared_file("weights/xfeat/xfeat.onnx", g.shared);
  }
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
