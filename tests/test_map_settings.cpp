// `map`'s settings are described once (mapping/map_settings.h), and everything shows, checks and
// records them from that description: every member of MapOptions has its setting, the command
// offers every setting with its default printed from the value, every range is checked on the
// command line and in the library, and the checkpoint, the map's metadata and the stats JSON hold
// exactly the settings the table marks for them.
#include <gtest/gtest.h>

#include <cctype>
#include <cstddef>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <utility>

#include "cli_runner.h"
#include "common/error.h"
#include "common/number_text.h"
#include "map/map_file.h"
#include "mapping/map_settings.h"
#include "mapping/resume.h"
#include "test_files.h"
#include "tiny_map.h"

namespace focustune::test {
namespace {

using mapping::MapOptions;
using mapping::MapSetting;
namespace fs = std::filesystem;

// The number of members of an aggregate: the most brace initialisers it takes (each of them
// converts to any type, so a nested struct takes one, as a member).
struct AnyMember {
  template <class T>
  operator T() const;  // never called: only for overload resolution
};
template <class T, class... A>
constexpr auto takes(int) -> decltype(T{std::declval<A>()...}, true) {
  return true;
}
template <class T, class... A>
constexpr bool takes(...) {
  return false;
}
template <class T, class... A>
constexpr size_t member_count() {
  static_assert(sizeof...(A) < 64, "not an aggregate of fewer than 64 members");
  if constexpr (!takes<T, A..., AnyMember>(0))
    return sizeof...(A);
  else
    return member_count<T, A..., AnyMember>();
}

size_t settings_under(const std::string& prefix) {
  size_t n = 0;
  for (const MapSetting& s : mapping::map_settings()) {
    const std::string& f = s.field;
    if (prefix.empty() ? f.find('.') == std::string::npos
                       : f.rfind(prefix + ".", 0) == 0 && f.find('.', prefix.size() + 1) == std::string::npos)
      ++n;
  }
  return n;
}

TEST(MapSettings, EveryMemberOfMapOptionsIsDescribedOnce) {
  std::set<std::string> names, fields;
  for (const MapSetting& s : mapping::map_settings()) {
    EXPECT_TRUE(names.insert(s.name).second) << "two settings named " << s.name;
    EXPECT_TRUE(fields.insert(s.field).second) << "two settings bind " << s.field;
    EXPECT_FALSE(s.help.empty()) << s.name;
    if (s.kind != settings::Kind::Flag) {
      EXPECT_EQ(s.help.find("default"), std::string::npos)
          << s.name << ": a default written into the help goes stale; the command prints it from the value";
    }
  }
  // MapOptions: its top-level settings, nine groups of them and three callbacks (progress,
  // stop_requested, on_resume), which are not settings.
  EXPECT_EQ(member_count<MapOptions>(), settings_under("") + 9 + 3);
  EXPECT_EQ(member_count<mapping::InputOptions>(), settings_under("input"));
  // + in_memory: weights handed over in memory (a map's embedded copy), not a setting; + output:
  // what the mapping asks of the backbone (training.tune_backbone decides it).
  EXPECT_EQ(member_count<backbone::BackboneOptions>(), settings_under("backbone") + 2);
  EXPECT_EQ(member_count<mapping::SamplingOptions>(), settings_under("sampling"));
  EXPECT_EQ(member_count<mapping::FillOptions>(), settings_under("fill") + 1);  // + augmentation
  EXPECT_EQ(member_count<image::AugmentationRanges>(), settings_under("fill.augmentation"));
  EXPECT_EQ(member_count<mapping::TrainingOptions>(), settings_under("training"));
  EXPECT_EQ(member_count<mapping::QueryOptions>(), settings_under("query"));
  EXPECT_EQ(member_count<mapping::CheckpointOptions>(), settings_under("checkpoint"));
  EXPECT_EQ(member_count<mapping::PartOptions>(), settings_under("part"));
  EXPECT_EQ(member_count<mapping::DebugOptions>(), settings_under("debug"));
}

// Runs of white space as one blank: help formatters wrap long descriptions.
std::string fold_space(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool space = std::isspace(static_cast<unsigned char>(c)) != 0;
    if (!space) out += c;
    else if (!out.empty() && out.back() != ' ') out += ' ';
  }
  return out;
}

// The command's options are the table's, each with its default as the value prints it.
TEST(MapSettings, TheCommandOffersEverySettingWithItsDefault) {
  const CliRun r = run_cli("map --help");
  ASSERT_EQ(r.code, 0) << r.output;
  const MapOptions defaults;
  std::set<std::string> flags;
  for (const MapSetting& s : mapping::map_settings()) {
    ASSERT_TRUE(s.on_command_line) << s.name;
    const std::string shown = s.positional ? s.name : s.flag();
    const size_t at = r.output.find("  " + shown + " ");
    ASSERT_NE(at, std::string::npos) << shown << " is not in `map --help`:\n" << r.output;
    const size_t end = r.output.find("\n  -", at + 1);
    const std::string entry = fold_space(r.output.substr(at, end == std::string::npos ? std::string::npos : end - at));
    const std::string value = s.text(defaults);
    if (s.kind != settings::Kind::Flag && !s.positional && !value.empty()) {
      EXPECT_NE(entry.find("(default " + value + ")"), std::string::npos) << entry;
    }
    if (!s.positional) flags.insert(s.flag());
  }
  // ... and nothing else but the command's own --json and --help.
  flags.insert({"--json", "--help"});
  const std::regex flag_re(R"((?:^|\n)\s+(?:-\w,)?(--[a-z][a-z0-9-]*))");
  for (auto it = std::sregex_iterator(r.output.begin(), r.output.end(), flag_re); it != std::sregex_iterator(); ++it)
    EXPECT_TRUE(flags.count((*it)[1].str())) << (*it)[1].str() << " is an option of `map` the table does not describe";
}

// A value outside its range, in the library and on the command line: refused, naming the flag.
TEST(MapSettings, EveryRangeIsCheckedNamingTheFlag) {
  MapOptions base;
  base.input.scene = "scene";
  base.input.sfm = "sfm";
  base.out = "out.map";
  base.backbone.weights = "w.onnx";
  mapping::check_map_options(base);
  size_t checked = 0;
  for (const MapSetting& s : mapping::map_settings()) {
    std::vector<std::string> bad;
    if (s.kind == settings::Kind::Count || s.kind == settings::Kind::Number) {
      bad.push_back("x1");
      if (s.min > 0 || s.above_min) bad.push_back(number_text(s.min - (s.kind == settings::Kind::Count ? 1 : 0), 17));
      if (s.max < 1e18) bad.push_back(number_text(s.max * 2 + 1, 17));
    } else if (s.kind == settings::Kind::Choice) {
      bad.push_back("no-such-" + s.name);
    }
    for (const std::string& word : bad) {
      MapOptions o = base;
      try {
        s.parse(o, word);
        mapping::check_map_options(o);
        ADD_FAILURE() << s.flag() << " " << word << " was accepted";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
        EXPECT_NE(std::string(e.what()).find(s.flag()), std::string::npos) << e.what();
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 40u);
  // The library refuses a value set directly, as the command does a typed one (exit 2).
  MapOptions o = base;
  o.training.batch = 0;
  try {
    mapping::check_map_options(o);
    ADD_FAILURE() << "batch 0 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--batch must be in 1..65536, not 0"), std::string::npos) << e.what();
  }
  const CliRun r = run_cli("map scene out.map --batch 0");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--batch must be in 1..65536, not 0"), std::string::npos) << r.output;
  const CliRun c = run_cli("map scene out.map --sampling fancy");
  EXPECT_EQ(c.code, 2) << c.output;
  EXPECT_NE(c.output.find("--sampling must be focus or uniform, not 'fancy'"), std::string::npos) << c.output;
}

std::set<std::string> table_names(unsigned record, const MapOptions& o) {
  std::set<std::string> n;
  for (const MapSetting& s : mapping::map_settings())
    if ((s.records & record) && s.applies(o)) n.insert(s.name);
  return n;
}

template <class Map>
std::set<std::string> keys(const Map& m) {
  std::set<std::string> k;
  for (const auto& [key, value] : m) k.insert(key);
  return k;
}

// The records, against lists written out here (not derived from the table, which they check).
TEST(MapSettings, CheckpointsKeepTheTablesSettingsExactly) {
  MapOptions o;
  mapping::RunFacts facts;
  const std::set<std::string> fact_keys = {"focustune",       "backbone_hash", "device",        "driver",
                                           "activations",     "buffer_features", "buffer_capacity", "images",
                                           "cluster_means"};
  const std::set<std::string> setting_keys = {
      "sampling",  "seeds",     "radius",     "samples_per_image", "buffer",   "height",
      "scale_min", "scale_max", "angle_max",  "brightness",        "contrast", "max_passes",
      "clusters",  "head_width", "epochs",    "batch",             "max_lr",   "seed",
      "backbone"};
  EXPECT_EQ(table_names(settings::kCheckpoint, o), setting_keys);
  for (const std::string& k : fact_keys) EXPECT_EQ(setting_keys.count(k), 0u) << k << " is both a setting and a fact";
  std::set<std::string> want = setting_keys;
  want.insert(fact_keys.begin(), fact_keys.end());
  const auto focus = mapping::checkpoint_settings(o, facts);
  EXPECT_EQ(keys(focus), want);
  EXPECT_EQ(focus.at("max_lr"), "0.0050000000000000001");  // every bit
  EXPECT_EQ(focus.at("scale_min"), "0.66666666666666663");
  // Uniform sampling reads neither seeds nor radius: a resume does not refuse over them.
  o.sampling.mode = mapping::SamplingMode::Uniform;
  const auto uniform = mapping::checkpoint_settings(o, facts);
  EXPECT_EQ(uniform.count("radius"), 0u);
  EXPECT_EQ(uniform.count("seeds"), 0u);
  EXPECT_EQ(uniform.size(), focus.size() - 2);
  // The warm-up share is recorded only when moved from ACE's 0.3 (older checkpoints read as before).
  o.training.warmup = 0.1;
  const auto warmup = mapping::checkpoint_settings(o, facts);
  EXPECT_EQ(warmup.size(), uniform.size() + 1);
  EXPECT_EQ(warmup.at("warmup"), "0.10000000000000001");
}

// A real map and its stats file: the metadata holds the table's metadata settings as they took
// effect plus the run's results; the JSON every setting the table marks for it.
class MapSettingsRecords : public TinyMapTest {};

TEST_F(MapSettingsRecords, TheMapAndTheStatsHoldWhatTheTableSays) {
  const std::string map = scene_.root + "/records.map", json = scene_.root + "/records.json";
  const CliRun r = run_cli("map " + scene_.train() + " " + map + " --sfm " + scene_.sfm() + " --weights " + weights_ +
                           " --height 48 --buffer 2000 --samples-per-image 64 --epochs 1 --batch 4096 --head-width 16"
                           " --max-lr 0.004 -q --json " + json);
  ASSERT_EQ(r.code, 0) << r.output;
  const map::Map m = map::read_map(map);
  MapOptions o;
  const std::set<std::string> want = {"sampling", "seeds",  "radius", "samples_per_image", "buffer",     "clusters",
                                      "epochs",   "batch",  "max_lr", "seed",              "images",     "visits",
                                      "instances", "iterations", "allowed_cells", "final_loss"};
  EXPECT_EQ(keys(m.metadata), want);
  EXPECT_EQ(table_names(settings::kMapMetadata, o).size() + 6, want.size());
  EXPECT_EQ(m.metadata.at("max_lr"), "0.004");
  EXPECT_EQ(m.metadata.at("buffer"), "2000");
  EXPECT_EQ(m.metadata.at("batch"), m.metadata.at("instances"))
      << "the batch used (capped at the buffer's instances), not the one asked for";

  const std::string stats = read_bytes(json);
  for (const std::string& name : table_names(settings::kStatsJson, o))
    EXPECT_NE(stats.find("\"" + name + "\": "), std::string::npos) << name << " missing from --json:\n" << stats;
  EXPECT_NE(stats.find("\"batch\": 4096"), std::string::npos) << stats;
  EXPECT_NE(stats.find("\"max_lr\": 0.0040000000000000001"), std::string::npos) << stats;
  EXPECT_NE(stats.find("\"precision\": \"auto\""), std::string::npos) << stats;
}

}  // namespace
}  // namespace focustune::test
