// `focustune eval`: relocalize a query split with a map (or ACE's own head.pt, --ace-head, which
// checks inference and RANSAC independently of our training) and report ACE's accuracy metrics
// (docs/defaults.md#metrics).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/common.h"
#include "cli/head_source_args.h"
#include "cli/progress.h"
#include "image/augment.h"
#include "io/ace_dataset.h"
#include "storage/atomic_file.h"
#include "io/pose_file.h"
#include "jobs/evaluate.h"
#include "jobs/head_sources.h"

namespace focustune::cli {

namespace {

struct EvalCliOptions {
  std::vector<std::string> inputs;  // [MAP] SPLIT
  HeadSourceArgs heads;
  jobs::EvaluateOptions eval;  // its height 0: the map's mapping height (kAceHeadHeight for ACE heads)
  std::string out, json;
};

int cmd_eval(const GlobalOptions& g, const EvalCliOptions& o) {
  HeadSourceArgs ha = o.heads;
  std::string split;
  if (!ha.ace_head.empty()) {
    if (o.inputs.size() != 1)
      fail(ErrorCode::InvalidArgument, "eval --ace-head takes one positional argument, the query split folder");
    split = o.inputs[0];
  } else {
    if (o.inputs.size() != 2) fail(ErrorCode::InvalidArgument, "eval takes a map file and the query split folder");
    ha.map = o.inputs[0];
    split = o.inputs[1];
  }
  localize::HeadSource source = resolve_head_source(g, ha);
  const scene::Dataset dataset = io::read_ace_split(split);

  gpu::Context ctx(context_options(g));
  jobs::EvaluateOptions eo = o.eval;
  auto progress = std::make_shared<ProgressLine>(!g.quiet && !g.verbose);
  size_t good = 0;
  eo.on_frame = [&g, progress, &good](size_t i, size_t total, const io::PoseRecord& r) {
    good += r.translation_error_m < 0.10 && r.rotation_error_deg < 5;
    if (g.verbose) {
      std::printf("[%zu/%zu] %s: %.2f deg, %.1f cm, %u inliers\n", i + 1, total, r.name.c_str(),
                  r.rotation_error_deg, 100 * r.translation_error_m, r.inliers);
      std::fflush(stdout);
    }
    char buf[96];
    std::snprintf(buf, sizeof buf, "%zu of %zu frames, %.1f%% within 10cm/5deg so far", i + 1, total,
                  100.0 * double(good) / double(i + 1));
    progress->update("eval", i + 1, total, buf);
  };
  const jobs::EvaluationResult res = jobs::evaluate(ctx, source, dataset, eo);
  progress->finish();

  if (!o.out.empty()) {
    std::vector<io::PoseRecord> records;
    for (const auto& f : res.frames) records.push_back(f.record);
    io::write_pose_file(o.out, records);
  }
  if (!o.json.empty()) storage::write_file_atomically(o.json, jobs::metrics_json(res));
  const eval::Accuracy& a = res.accuracy;
  std::printf("%zu frames: %.1f%% within 10cm/5deg, %.1f%% 5cm/5deg, %.1f%% 2cm/2deg, %.1f%% 1cm/1deg; "
              "median %.2f deg / %.2f cm\n",
              a.frames, a.pct_10cm_5deg, a.pct_5cm_5deg, a.pct_2cm_2deg, a.pct_1cm_1deg, a.median_rotation_deg,
              a.median_translation_cm);
  if (!g.quiet && res.segments.size() > 1)
    for (const eval::SegmentAccuracy& sa : res.segments)
      std::printf("  segment %s .. %s (%zu frames): %.1f%% within 10cm/5deg, %.1f%% 5cm/5deg; median %.2f deg / "
                  "%.2f cm\n",
                  sa.first.c_str(), sa.last.c_str(), sa.accuracy.frames, sa.accuracy.pct_10cm_5deg,
                  sa.accuracy.pct_5cm_5deg, sa.accuracy.median_rotation_deg, sa.accuracy.median_translation_cm);
  if (!g.quiet && !eo.debug_dir.empty())
    std::printf("debug pictures in %s: error_curves.svg, queries/\n", eo.debug_dir.c_str());
  if (!g.quiet)
    std::printf("per frame (median): load %.1f ms, backbone %.1f ms, head %.1f ms, ransac %.1f ms; %.2f of %u heads run\n",
                res.median.load_ms, res.median.backbone_ms, res.median.head_ms, res.median.ransac_ms,
                res.mean_heads_run, res.heads);
  print_profile(ctx, g);
  return kExitOk;
}

}  // namespace

void add_eval_command(CLI::App& app, const GlobalOptions& g, int& code) {
  // Held by the callback, so the bound options live as long as the App.
  auto o = std::make_shared<EvalCliOptions>();
  CLI::App* eval = app.add_subcommand("eval", "Relocalize a query split with a head and print ACE's accuracy metrics");
  eval->add_option("inputs", o->inputs, "[MAP] SPLIT: the query split folder (ACE layout: rgb/, poses/, calibration/)")
      ->required();
  add_head_source_options(eval, o->heads);
  jobs::EvaluateOptions& e = o->eval;
  eval->add_option("--height", e.height,
                   "Resize queries to this many rows (default: the map's, " + std::to_string(jobs::kAceHeadHeight) +
                       " for --ace-head)")
      ->check(CLI::Range(image::kMinHeight, image::kMaxHeight));
  eval->add_option("--limit", e.limit, "Only the first N frames (sorted by name); 0: all");
  eval->add_option("--segment-frames", e.segment_frames,
                   "Report accuracy per block of N consecutive frames; 0: per run of consecutive frame numbers "
                   "(each recorded stretch)");
  add_ransac_options(eval, e.ransac);
  add_cluster_selection_option(eval, e.top_clusters);
  eval->add_option("-o,--out", o->out, "Write the poses in ACE's format (name qw qx qy qz tx ty tz r_err t_err inliers)");
  eval->add_option("--json", o->json, "Write the metrics as JSON");
  eval->add_option("--debug-dir", e.debug_dir,
                   "Write pictures here: error_curves.svg, and queries/*.png (inlier dots, errors) for the first "
                   "5 frames and the ones beyond 10cm/5deg");
  eval->add_option("--debug-queries", e.debug_queries,
                   with_default("At most this many query pictures", e.debug_queries));
  eval->callback([&g, &code, o] { code = run_guarded([&] { return cmd_eval(g, *o); }); });
}

}  // namespace focustune::cli
