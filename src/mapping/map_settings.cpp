#include "mapping/map_settings.h"

#include <limits>

#include "backbone/backbone.h"
#include "common/error.h"
#include "map/embedded_backbone.h"
#include "weights/architecture.h"
#include "train/head_trainer.h"

namespace focustune::mapping {

namespace {

using namespace settings;

constexpr uint64_t kNoMax = std::numeric_limits<uint64_t>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();
// Shapes the map: recorded everywhere, and fixed by a plan for all its parts.
constexpr unsigned kShapes = kEverywhere | kPlan;
constexpr unsigned kRun = kCheckpoint | kStatsJson | kPlan;  // shapes the map, but the map records it itself
// Not in the map or checkpoint, yet the parts of a plan must agree on it.
constexpr unsigned kPartsAgree = kStatsJson | kPlan;

bool focus(const MapOptions& o) { return o.sampling.mode == SamplingMode::Focus; }

std::vector<std::pair<std::string, std::string>> backbone_words() {
  std::vector<std::pair<std::string, std::string>> w;
  for (const std::string& n : weights::backbone_names()) w.push_back({n, n});
  return w;
}

// What to map and where it goes.
void describe_inputs(std::vector<MapSetting>& s) {
  s.push_back(text<MapOptions>("scene", FT_SETTING_FIELD(input.scene),
                               "Mapping split in the ACE layout (SCENE/train: rgb/, poses/, calibration/)", kStatsJson)
                  .as_positional());
  s.push_back(text<MapOptions>("map", FT_SETTING_FIELD(out), "Output map file", kStatsJson).as_positional());
  s.push_back(choice<MapOptions>("embed_backbone", FT_SETTING_FIELD(embed_backbone), map::backbone_embedding_words(),
                                 map::backbone_embedding_help(), kPartsAgree));
  s.push_back(text<MapOptions>("sfm", FT_SETTING_FIELD(input.sfm),
                               "COLMAP model folder of the scene (needed for --sampling focus)", kNowhere));
  s.push_back(count<MapOptions>("max_frames", FT_SETTING_FIELD(input.max_frames), 0, kNoMax,
                                "Map only the first N frames by name; 0: all (quick looks)", kPartsAgree));
}

// FocusTune's sampling.
void describe_sampling(std::vector<MapSetting>& s) {
  s.push_back(choice<MapOptions>("sampling", FT_SETTING_FIELD(sampling.mode),
                                 std::vector<std::pair<std::string, SamplingMode>>{{"focus", SamplingMode::Focus},
                                                                                   {"uniform", SamplingMode::Uniform}},
                                 "focus: cells near the SfM points an image observes (FocusTune); uniform: every "
                                 "valid cell (plain ACE)",
                                 kShapes));
  s.push_back(choice<MapOptions>("seeds", FT_SETTING_FIELD(sampling.seeds),
                                 std::vector<std::pair<std::string, SeedMode>>{{"observed", SeedMode::Observed},
                                                                               {"all-visible", SeedMode::AllVisible}},
                                 "Focus seeds: the points each image observes, or every point in front of it",
                                 kShapes)
                  .applying_if(focus));
  s.push_back(number<MapOptions>("radius", FT_SETTING_FIELD(sampling.radius), 0, kInf, true,
                                 "Focus radius in pixels of the mapping images", kShapes)
                  .applying_if(focus));
  s.push_back(count<MapOptions>("samples_per_image", FT_SETTING_FIELD(sampling.samples_per_image), 1, 1u << 24,
                                "Cells sampled per visit", kShapes));
}

// The buffer fill.
void describe_fill(std::vector<MapSetting>& s) {
  s.push_back(count<MapOptions>("buffer", FT_SETTING_FIELD(fill.buffer), 1, kNoMax,
                                "Training buffer instances per head (the map records the number allocated)",
                                kShapes));
  s.push_back(flag<MapOptions>("fit_buffer", FT_SETTING_FIELD(fill.fit_buffer),
                               "When --buffer does not fit in GPU memory, use as many instances as fit (default: "
                               "stop and say how many fit)",
                               kPartsAgree));
  s.push_back(count<MapOptions>("height", FT_SETTING_FIELD(fill.height), image::kMinHeight, image::kMaxHeight,
                                "Rows of the mapping images", kRun));
  s.push_back(number<MapOptions>("scale_min", FT_SETTING_FIELD(fill.augmentation.scale_min), 0, 16, true,
                                 "Augmentation: smallest extra scale of a visit", kRun));
  s.push_back(number<MapOptions>("scale_max", FT_SETTING_FIELD(fill.augmentation.scale_max), 0, 16, true,
                                 "Augmentation: largest extra scale of a visit", kRun));
  s.push_back(number<MapOptions>("angle_max", FT_SETTING_FIELD(fill.augmentation.angle_max_deg), 0, 180, false,
                                 "Augmentation: largest in-plane rotation in degrees, either way", kRun));
  s.push_back(number<MapOptions>("brightness", FT_SETTING_FIELD(fill.augmentation.brightness), 0, 1, false,
                                 "Augmentation: brightness factor drawn from [1 - b, 1 + b]", kRun));
  s.push_back(number<MapOptions>("contrast", FT_SETTING_FIELD(fill.augmentation.contrast), 0, 1, false,
                                 "Augmentation: contrast factor drawn from [1 - c, 1 + c]", kRun));
  s.push_back(count<MapOptions>("max_passes", FT_SETTING_FIELD(fill.max_passes), 1, kNoMax,
                                "Stop the fill after this many passes over the frames (tiny scenes)", kRun));
}

// The heads and their training.
void describe_training(std::vector<MapSetting>& s) {
  s.push_back(count<MapOptions>("clusters", FT_SETTING_FIELD(clusters), 1, 1024,
                                "Heads, one per cluster of mapping cameras (hierarchical k-means)", kShapes));
  s.push_back(count<MapOptions>("head_width", FT_SETTING_FIELD(training.head_width), 8, 4096,
                                "Channels of the head's hidden layers", kRun));
  s.push_back(count<MapOptions>("epochs", FT_SETTING_FIELD(training.epochs), 1, 1u << 20, "Passes over the buffer",
                                kShapes));
  s.push_back(count<MapOptions>("batch", FT_SETTING_FIELD(training.batch), 1, train::kMaxBatch,
                                "Instances per iteration (the map records the batch used, at most the buffer)",
                                kShapes));
  s.push_back(number<MapOptions>("max_lr", FT_SETTING_FIELD(training.max_lr), 0, kInf, true,
                                 "Peak learning rate of the one-cycle schedule", kShapes));
  // Recorded only when moved from ACE's 0.3, so maps and checkpoints of the default read as before.
  s.push_back(number<MapOptions>("warmup", FT_SETTING_FIELD(training.warmup), 0, 1, false,
                                 "Share of the training steps the one-cycle schedule warms up over, from "
                                 "max-lr / 25 to max-lr, before annealing to max-lr / 250000",
                                 kShapes)
                  .applying_if([](const MapOptions& o) { return o.training.warmup != train::OneCycle{}.pct_start; }));
  // Recorded only when set, so maps and checkpoints without it read as before.
  s.push_back(flag<MapOptions>("tune_backbone", FT_SETTING_FIELD(training.tune_backbone),
                               "Train XFeat's last two layers (fusion.1, fusion.2) with the head, per scene: the "
                               "buffer holds 9x the values an instance and training steps cost about a fifth more",
                               kShapes)
                  .applying_if([](const MapOptions& o) { return o.training.tune_backbone; }));
  s.push_back(number<MapOptions>("tune_lr_scale", FT_SETTING_FIELD(training.tune_lr_scale), 0, 1e3, false,
                                 "With --tune-backbone: the tuned layers' learning rate (and so their weight decay) "
                                 "as a share of the head's",
                                 kShapes)
                  .applying_if([](const MapOptions& o) { return o.training.tune_backbone; }));
  s.push_back(count<MapOptions>("seed", FT_SETTING_FIELD(seed), 0, kNoMax, "Seed of every random choice", kShapes));
}

// What the map tells its queries; recorded only when set, so maps without them read as before.
void describe_query(std::vector<MapSetting>& s) {
  s.push_back(count<MapOptions>("query_hypotheses", FT_SETTING_FIELD(query.hypotheses), 0, 1u << 20,
                                "RANSAC hypotheses of this map's queries unless they say otherwise (recorded in "
                                "the map); 0: DSAC*'s 64",
                                kShapes)
                  .applying_if([](const MapOptions& o) { return o.query.hypotheses > 0; }));
  s.push_back(number<MapOptions>("query_threshold", FT_SETTING_FIELD(query.threshold_px), 0, 1e4, false,
                                 "RANSAC inlier threshold in pixels of this map's queries unless they say "
                                 "otherwise (recorded in the map); 0: DSAC*'s 10",
                                 kShapes)
                  .applying_if([](const MapOptions& o) { return o.query.threshold_px > 0; }));
  s.push_back(number<MapOptions>("query_refine_threshold", FT_SETTING_FIELD(query.refine_threshold_px), 0, 1e4, false,
                                 "Second RANSAC refinement of this map's queries on the correspondences within this "
                                 "many pixels unless they say otherwise (recorded in the map); 0: DSAC*'s one",
                                 kShapes)
                  .applying_if([](const MapOptions& o) { return o.query.refine_threshold_px > 0; }));
}

void describe_backbone(std::vector<MapSetting>& s) {
  s.push_back(choice<MapOptions>("backbone", FT_SETTING_FIELD(backbone.name), backbone_words(),
                                 "The frozen feature extractor (docs/backbones.md: xfeat-multiscale is XFeat's three "
                                 "scales concatenated, 192-d; ace is ACE's encoder)",
                                 kRun));
  s.push_back(text<MapOptions>("weights", FT_SETTING_FIELD(backbone.weights), backbone::weights_help(), kNowhere));
  // The checkpoint keeps the storage type it resolved to (resume.h), not the word asked for.
  s.push_back(choice<MapOptions>("precision", FT_SETTING_FIELD(backbone.precision), nn::precision_words(),
                                 nn::precision_help(), kPartsAgree));
}

// Long runs and pictures.
void describe_outputs(std::vector<MapSetting>& s) {
  s.push_back(text<MapOptions>("checkpoint", FT_SETTING_FIELD(checkpoint.file),
                               "Keep the training's progress in this file (every --checkpoint-every seconds and on "
                               "Ctrl-C/SIGTERM); when it exists, go on from it: the same command resumes an "
                               "interrupted run and writes the same map. Removed once the map is written",
                               kNowhere));
  s.push_back(number<MapOptions>("checkpoint_every", FT_SETTING_FIELD(checkpoint.every_seconds), 0, kInf, false,
                                 "With --checkpoint: seconds of training between checkpoints (0: every iteration)",
                                 kNowhere)
                  .needing("checkpoint"));
  s.push_back(text<MapOptions>("plan", FT_SETTING_FIELD(part.plan),
                               "Map one cluster of this plan (`focustune plan`) alone into a part map for "
                               "`focustune merge`; the plan fixes every other setting",
                               kNowhere));
  s.push_back(count<MapOptions>("cluster", FT_SETTING_FIELD(part.cluster), 0, 1023,
                                "With --plan: the cluster to map (0 to the plan's clusters - 1)", kNowhere)
                  .needing("plan"));
  s.push_back(text<MapOptions>("debug_dir", FT_SETTING_FIELD(debug.dir),
                               "Write pictures here: focus masks and sampled cells of the first --debug-visits "
                               "visits (masks/*.png), the training curve (training.svg, training.tsv), the learnt "
                               "point cloud (points.ply)",
                               kNowhere));
  s.push_back(count<MapOptions>("debug_visits", FT_SETTING_FIELD(debug.visits), 0, kNoMax,
                                "With --debug-dir: mask pictures of this many visits", kNowhere)
                  .needing("debug_dir"));
  s.push_back(flag<MapOptions>("debug_buffer", FT_SETTING_FIELD(debug.buffer),
                               "With --debug-dir: also each head's training buffer as NumPy arrays "
                               "(buffer0_features.npy, _pixels, _visits, _visit_table; 4 x (C + 3) bytes per "
                               "instance)",
                               kNowhere)
                  .needing("debug_dir"));
}

std::vector<MapSetting> describe() {
  std::vector<MapSetting> s;
  describe_inputs(s);
  describe_sampling(s);
  describe_fill(s);
  describe_training(s);
  describe_query(s);
  describe_backbone(s);
  describe_outputs(s);
  return s;
}

}  // namespace

const std::vector<MapSetting>& map_settings() {
  static const std::vector<MapSetting> table = describe();
  return table;
}

void check_map_options(const MapOptions& o) {
  for (const MapSetting& s : map_settings()) {
    try {
      s.check(o);
    } catch (const Error& e) {
      fail(ErrorCode::InvalidArgument, std::string("map: ") + e.what());
    }
  }
  if (o.fill.augmentation.scale_max < o.fill.augmentation.scale_min)
    fail(ErrorCode::InvalidArgument, "map: --scale-max must be at least --scale-min");
}

std::map<std::string, std::string> recorded_settings(const MapOptions& o, settings::Record where) {
  std::map<std::string, std::string> out;
  for (const MapSetting& s : map_settings()) {
    if (!(s.records & where) || !s.applies(o)) continue;
    out[s.name] = where == kCheckpoint || where == kPlan ? s.exact(o) : where == kStatsJson ? s.json(o) : s.text(o);
  }
  return out;
}

const MapSetting* find_map_setting(const std::string& name) {
  for (const MapSetting& s : map_settings())
    if (s.name == name) return &s;
  return nullptr;
}

std::string setting_text(const MapOptions& o, const std::string& name) {
  const MapSetting* s = find_map_setting(name);
  if (!s) fail(ErrorCode::Internal, "map: no setting named '" + name + "'");
  return s->text(o);
}

void add_settings_json(const MapOptions& o, JsonObject& j) {
  for (const MapSetting& s : map_settings())
    if ((s.records & kStatsJson) && s.applies(o)) j.json(s.name.c_str(), s.json(o));
}

}  // namespace focustune::mapping
