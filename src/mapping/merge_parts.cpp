#include "mapping/merge_parts.h"

#include <algorithm>
#include <set>
#include <string>

#include "common/error.h"
#include "common/number_text.h"
#include "common/parse_number.h"
#include "mapping/scene_map.h"

namespace focustune::mapping {

namespace {

[[noreturn]] void refuse(const NamedPart& p, const std::string& why) {
  fail(ErrorCode::InvalidArgument, "merge: " + p.name + " " + why + "; nothing was written");
}

bool is_part_key(const std::string& k) { return k.rfind("part_", 0) == 0; }

bool is_stat_key(const std::string& k) {
  for (const char* s : {stat_key::kImages, stat_key::kVisits, stat_key::kInstances, stat_key::kIterations,
                        stat_key::kAllowedCells, stat_key::kFinalLoss})
    if (k == s) return true;
  return false;
}

const std::string& meta(const NamedPart& p, const char* key) {
  const auto it = p.map.metadata.find(key);
  if (it == p.map.metadata.end())
    refuse(p, std::string("is not a part map (its metadata has no ") + key + "; `map --plan PLAN --cluster I` makes parts)");
  return it->second;
}

uint64_t meta_count(const NamedPart& p, const char* key) {
  const std::string& s = meta(p, key);
  const Parsed<uint64_t> v = parse_unsigned(s);
  if (!v) refuse(p, std::string("holds '") + s + "' as its " + key);
  return v.value;
}

double meta_number(const NamedPart& p, const char* key) {
  const std::string& s = meta(p, key);
  const Parsed<double> v = parse_real(s);
  if (!v) refuse(p, std::string("holds '") + s + "' as its " + key);
  return v.value;
}

// The part's settings as the map records them: everything but its stats and part keys.
std::map<std::string, std::string> settings_of(const NamedPart& p) {
  std::map<std::string, std::string> s;
  for (const auto& [k, v] : p.map.metadata)
    if (!is_part_key(k) && !is_stat_key(k)) s[k] = v;
  return s;
}

void check_against_plan(const MapPlan& plan, const std::string& plan_path, const NamedPart& p) {
  const std::string& id = meta(p, part_key::kPlan);
  if (id != plan.id)
    refuse(p, "is a part of plan " + id + ", not of " + plan_path + " (plan " + plan.id +
                  "): a plan made again (another scene, other settings) needs all its clusters mapped again");
  const uint64_t c = meta_count(p, part_key::kCluster);
  if (c >= plan.clustering.means.size())
    refuse(p, "is cluster " + std::to_string(c) + ", but " + plan_path + " has " +
                  std::to_string(plan.clustering.means.size()) + " clusters");
  if (p.map.clusters.size() != 1) refuse(p, "holds " + std::to_string(p.map.clusters.size()) + " heads, a part one");
  const auto backbone = plan.settings.find("backbone");
  if (backbone != plan.settings.end() && p.map.backbone != backbone->second)
    refuse(p, "was mapped with backbone " + p.map.backbone + ", " + plan_path + " says " + backbone->second);
  if (p.map.backbone_hash != plan.backbone_hash)
    refuse(p, "was mapped with other " + p.map.backbone + " weights (hash " + std::to_string(p.map.backbone_hash) +
                  ") than " + plan_path + " was made with (" + std::to_string(plan.backbone_hash) + ")");
}

// What must be the same in every part for one map to hold them all.
void check_same_as(const NamedPart& p, const NamedPart& first) {
  const map::Map &a = p.map, &b = first.map;
  const auto differs = [&](const std::string& what, const std::string& x, const std::string& y) {
    refuse(p, "differs from " + first.name + " in its " + what + " (" + x + " vs " + y + ")");
  };
  if (a.image_height != b.image_height)
    differs("image height", std::to_string(a.image_height), std::to_string(b.image_height));
  if (a.gray_mode != b.gray_mode) differs("gray conversion", a.gray_mode, b.gray_mode);
  const auto embedded = [](const map::Map& m) {
    return !m.embedded_backbone ? std::string("none") : m.embedded_backbone->fp16 ? "fp16" : "fp32";
  };
  if (embedded(a) != embedded(b)) differs("embedded backbone", embedded(a), embedded(b));
  const head::HeadSpec &s = a.clusters[0].spec, &t = b.clusters[0].spec;
  if (s.in_channels != t.in_channels || s.tail_inputs != t.tail_inputs || s.width != t.width || s.blocks != t.blocks ||
      s.homogeneous != t.homogeneous)
    differs("head", std::to_string(s.input_channels()) + "->" + std::to_string(s.width),
            std::to_string(t.input_channels()) + "->" + std::to_string(t.width));
  // The batch is each head's own (at most its buffer); the map records the last head's.
  std::map<std::string, std::string> x = settings_of(p), y = settings_of(first);
  x.erase("batch");
  y.erase("batch");
  for (const auto& [k, v] : y)
    if (!x.count(k)) differs("settings", "no " + k, k + " " + v);
  for (const auto& [k, v] : x) {
    const auto it = y.find(k);
    if (it == y.end()) differs("settings", k + " " + v, "no " + k);
    if (it->second != v) differs("setting " + k, v, it->second);
  }
}

// The whole map's stats, as map_scene.cpp's add_*_stats compute them over all heads.
void write_merged_stats(const std::vector<NamedPart>& parts, map::Map& m) {
  uint64_t images = 0, visits = 0, instances = 0, iterations = 0, cells = 0, allowed = 0;
  double final_loss = 0;
  for (const NamedPart& p : parts) {
    images += meta_count(p, stat_key::kImages);
    visits += meta_count(p, stat_key::kVisits);
    instances += meta_count(p, stat_key::kInstances);
    iterations += meta_count(p, stat_key::kIterations);
    cells += meta_count(p, part_key::kCells);
    allowed += meta_count(p, part_key::kAllowedCells);
    final_loss += meta_number(p, part_key::kFinalLoss) / double(parts.size());
  }
  m.metadata[stat_key::kImages] = std::to_string(images);
  m.metadata[stat_key::kVisits] = std::to_string(visits);
  m.metadata[stat_key::kInstances] = std::to_string(instances);
  m.metadata[stat_key::kIterations] = std::to_string(iterations);
  m.metadata[stat_key::kAllowedCells] = number_text(cells ? double(allowed) / double(cells) : 0);
  m.metadata[stat_key::kFinalLoss] = number_text(final_loss);
}

}  // namespace

map::Map merge_parts(const MapPlan& plan, const std::string& plan_path, std::vector<NamedPart> parts,
                     MergeStats* stats) {
  const size_t n = plan.clustering.means.size();
  std::vector<int64_t> given(n, -1);
  for (size_t i = 0; i < parts.size(); ++i) {
    check_against_plan(plan, plan_path, parts[i]);
    const uint64_t c = meta_count(parts[i], part_key::kCluster);
    if (given[c] >= 0) refuse(parts[i], "is cluster " + std::to_string(c) + ", as " + parts[size_t(given[c])].name + " is");
    given[c] = int64_t(i);
    if (i > 0) check_same_as(parts[i], parts[0]);
  }
  std::string missing;
  for (size_t c = 0; c < n; ++c)
    if (given[c] < 0) missing += (missing.empty() ? "" : ", ") + std::to_string(c);
  if (!missing.empty())
    fail(ErrorCode::InvalidArgument, "merge: " + plan_path + " has " + std::to_string(n) + " clusters; no part of " +
                                         (missing.find(',') == std::string::npos ? "cluster " : "clusters ") + missing +
                                         " was given; nothing was written");
  std::vector<NamedPart> ordered;  // cluster order: the stats sum as the one-process run's do
  for (size_t c = 0; c < n; ++c) ordered.push_back(std::move(parts[size_t(given[c])]));
  parts = std::move(ordered);
  // The last head's part gives the settings: the one-process map records its batch.
  map::Map m = parts.back().map;
  m.clusters.clear();
  m.views.clear();
  for (const NamedPart& p : parts) {
    m.clusters.push_back(p.map.clusters[0]);
    if (p.map.views.size() == 1) m.views.push_back(p.map.views[0]);
  }
  if (m.views.size() != m.clusters.size()) m.views.clear();  // as a run where one cluster had none
  for (auto it = m.metadata.begin(); it != m.metadata.end();) it = is_part_key(it->first) ? m.metadata.erase(it) : ++it;
  write_merged_stats(parts, m);
  if (stats) {
    std::set<std::string> devices;
    for (const NamedPart& p : parts) devices.insert(meta(p, part_key::kDevice));
    stats->devices.assign(devices.begin(), devices.end());
  }
  return m;
}

}  // namespace focustune::mapping
