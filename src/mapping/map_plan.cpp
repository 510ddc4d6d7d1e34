#include "mapping/map_plan.h"

#include <cinttypes>
#include <cstdio>
#include <string>

#include "common/error.h"
#include "common/number_text.h"
#include "mapping/map_settings.h"
#include "storage/atomic_file.h"
#include "storage/binary_writer.h"
#include "storage/text_lines.h"

namespace focustune::mapping {

namespace {

// FNV-1a over a sequence of values, each hashed by its bytes (doubles bit for bit).
struct Hasher {
  uint64_t h = 0xcbf29ce484222325ull;
  void bytes(const void* p, size_t n) { h = storage::fnv1a64(p, n, h); }
  template <class T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
  void text(const std::string& s) {
    value(uint64_t(s.size()));
    bytes(s.data(), s.size());
  }
  void pose(const geometry::Pose& p) { bytes(p.data(), sizeof(double) * 16); }
  void intrinsics(const geometry::Intrinsics& k) {
    value(k.fx);
    value(k.fy);
    value(k.cx);
    value(k.cy);
  }
};

void hash_model(Hasher& h, const scene::SfmModel& m) {
  h.value(uint64_t(m.images.size()));
  for (const scene::SfmImage& im : m.images) {
    h.text(im.name);
    h.pose(im.camera_to_world);
    h.value(im.camera);
    if (im.camera >= 0 && size_t(im.camera) < m.cameras.size()) {
      const scene::SfmCamera& c = m.cameras[size_t(im.camera)];
      h.value(c.width);
      h.value(c.height);
      h.intrinsics(c.K);
    }
    h.value(uint64_t(im.observed_points.size()));
    if (!im.observed_points.empty()) h.bytes(im.observed_points.data(), im.observed_points.size() * sizeof(uint32_t));
    for (const Eigen::Vector2d& xy : im.observed_xy) h.bytes(xy.data(), sizeof(double) * 2);
  }
  h.value(uint64_t(m.points.size()));
  for (const Eigen::Vector3d& p : m.points) h.bytes(p.data(), sizeof(double) * 3);
}

std::string hex16(uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

// Everything below the id line, as the file holds it.
std::string plan_body(const MapPlan& p) {
  std::string b;
  b += "clusters " + std::to_string(p.clustering.means.size()) + "\n";
  b += "frames " + std::to_string(p.frames.size()) + "\n";
  b += "scene_fingerprint " + hex16(p.scene_fingerprint) + "\n";
  b += "backbone_hash " + std::to_string(p.backbone_hash) + "\n";
  for (const auto& [name, value] : p.settings) b += "setting " + name + " " + value + "\n";
  for (size_t c = 0; c < p.clustering.means.size(); ++c) {
    const Eigen::Vector3d& m = p.clustering.means[c];
    b += "cluster " + std::to_string(c) + " " + std::to_string(p.clustering.sizes[c]);
    for (int i = 0; i < 3; ++i) b += " " + number_text(m[i], 17);
    b += "\n";
  }
  for (size_t f = 0; f < p.frames.size(); ++f)
    b += "frame " + std::to_string(p.clustering.cluster_of[f]) + " " + p.frames[f] + "\n";
  return b;
}

// One "key value..." line of the body into the plan; counts checked at the end.
void read_plan_line(storage::TextLines& lines, MapPlan& p, uint64_t& clusters, uint64_t& frames) {
  storage::Fields f(lines);
  const std::string key(f.token("a key"));
  if (key == "clusters") {
    clusters = f.count("the cluster count");
    if (clusters == 0 || clusters > 1024) lines.fail("a plan has 1 to 1024 clusters, not " + std::to_string(clusters));
  } else if (key == "frames") {
    frames = f.count("the frame count");
  } else if (key == "scene_fingerprint") {
    const std::string hex(f.token("the scene fingerprint"));
    char* end = nullptr;
    p.scene_fingerprint = std::strtoull(hex.c_str(), &end, 16);
    if (hex.size() != 16 || *end != '\0') lines.fail("the scene fingerprint is 16 hex digits, not '" + hex + "'");
  } else if (key == "backbone_hash") {
    p.backbone_hash = f.count("the backbone hash");
  } else if (key == "setting") {
    const std::string name(f.token("a setting name"));
    p.settings[name] = std::string(f.rest());
    return;
  } else if (key == "cluster") {
    if (f.count("the cluster index") != p.clustering.means.size()) lines.fail("clusters must be listed 0, 1, 2, ...");
    p.clustering.sizes.push_back(uint32_t(f.count("the cluster's frame count")));
    Eigen::Vector3d m;
    for (int i = 0; i < 3; ++i) m[i] = f.number("the cluster's mean");
    p.clustering.means.push_back(m);
  } else if (key == "frame") {
    const uint64_t c = f.count("the frame's cluster");
    if (c >= clusters) lines.fail("frame in cluster " + std::to_string(c) + " of " + std::to_string(clusters));
    p.clustering.cluster_of.push_back(uint32_t(c));
    p.frames.emplace_back(f.rest());
    if (p.frames.back().empty()) lines.fail("a frame line names no frame");
    return;
  } else {
    lines.fail("unknown line '" + key + "' in a plan");
  }
  f.expect_end(key.c_str());
}

void check_plan_counts(const std::string& path, const MapPlan& p, uint64_t clusters, uint64_t frames) {
  const auto bad = [&path](const std::string& what) { fail(ErrorCode::Format, path + ": " + what); };
  if (p.clustering.means.size() != clusters)
    bad("lists " + std::to_string(p.clustering.means.size()) + " clusters, says " + std::to_string(clusters));
  if (p.frames.size() != frames || frames == 0)
    bad("lists " + std::to_string(p.frames.size()) + " frames, says " + std::to_string(frames));
  std::vector<uint32_t> sizes(clusters, 0);
  for (uint32_t c : p.clustering.cluster_of) ++sizes[c];
  if (sizes != p.clustering.sizes) bad("its clusters' frame counts do not match its frame lines");
}

}  // namespace

uint64_t scene_fingerprint(const scene::Dataset& frames, const scene::SfmModel* model) {
  Hasher h;
  h.value(uint64_t(frames.frames.size()));
  for (const scene::Frame& f : frames.frames) {
    h.text(f.name);
    h.pose(f.camera_to_world);
    h.intrinsics(f.K);
    h.value(uint8_t(f.principal_point_is_centre));
  }
  h.value(uint8_t(model != nullptr));
  if (model) hash_model(h, *model);
  return h.h;
}

MapPlan make_map_plan(const MapOptions& o, const MapInputs& in, uint64_t backbone_hash) {
  MapPlan p;
  p.settings = recorded_settings(o, settings::kPlan);
  p.scene_fingerprint = scene_fingerprint(in.frames, in.model ? &*in.model : nullptr);
  p.backbone_hash = backbone_hash;
  for (const scene::Frame& f : in.frames.frames) p.frames.push_back(f.name);
  p.clustering = in.clustering;
  p.id = plan_id(p);
  return p;
}

std::string plan_id(const MapPlan& p) {
  const std::string body = plan_body(p);
  return hex16(storage::fnv1a64(body.data(), body.size()));
}

void write_map_plan(const std::string& path, const MapPlan& p) {
  std::string text = "focustune-plan " + std::to_string(kPlanVersion) + "\n";
  text += "# Made by `focustune plan`: the mapping frames' clusters and the settings all parts share.\n";
  text += "# `focustune map SCENE PART --plan THIS --cluster I` maps cluster I; `focustune merge THIS PART... MAP`\n";
  text += "# joins the parts. Edit nothing: the id is the hash of the lines after it.\n";
  text += "id " + plan_id(p) + "\n";
  text += plan_body(p);
  storage::write_file_atomically(path, text);
}

MapPlan read_map_plan(const std::string& path) {
  storage::TextLines lines(path);
  if (!lines.next_data()) fail(ErrorCode::Format, path + ": empty, not a focustune plan");
  storage::Fields head(lines);
  if (head.token("the magic") != "focustune-plan") lines.fail("not a focustune plan (made by `focustune plan`)");
  const uint64_t version = head.count("the plan version");
  if (version > kPlanVersion)
    lines.fail("plan version " + std::to_string(version) + " is newer than this focustune reads (" +
               std::to_string(kPlanVersion) + ")");
  if (!lines.next_data()) fail(ErrorCode::Format, path + ": no id line");
  storage::Fields id_line(lines);
  if (id_line.token("the id") != "id") lines.fail("the second line of a plan is its id");
  MapPlan p;
  p.id = std::string(id_line.token("the id"));
  uint64_t clusters = 0, frames = 0;
  while (lines.next_data()) read_plan_line(lines, p, clusters, frames);
  check_plan_counts(path, p, clusters, frames);
  if (plan_id(p) != p.id)
    fail(ErrorCode::Format, path + ": its content does not hash to its id " + p.id +
                                " (edited or damaged); make the plan again with `focustune plan`");
  return p;
}

void apply_plan_settings(const MapPlan& plan, const std::string& path, const std::set<std::string>& given,
                         MapOptions& o) {
  for (const auto& [name, value] : plan.settings) {
    const MapSetting* s = find_map_setting(name);
    if (!s || !(s->records & settings::kPlan))
      fail(ErrorCode::Format, path + ": setting '" + name + "' is not one this focustune's plans hold (a newer version's?)");
    if (given.count(name) && s->exact(o) != value)
      fail(ErrorCode::InvalidArgument, "map: " + s->flag() + " " + s->exact(o) + " differs from " + path + "'s " +
                                           value + ": a plan fixes the settings of all its parts (leave the flag out, "
                                           "or make a new plan and map every cluster with it)");
    try {
      s->parse(o, value);
    } catch (const Error& e) {
      fail(ErrorCode::Format, path + ": " + e.what());
    }
  }
}

void use_plan_clustering(const MapPlan& plan, const std::string& path, MapInputs& in) {
  const std::string advice = ": make a new plan (`focustune plan`) and map all its clusters with it";
  const std::vector<scene::Frame>& frames = in.frames.frames;
  if (frames.size() != plan.frames.size())
    fail(ErrorCode::InvalidArgument, "map: " + in.frames.root + " has " + std::to_string(frames.size()) +
                                         " mapping frames, " + path + " was made of " +
                                         std::to_string(plan.frames.size()) + advice);
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].name != plan.frames[i])
      fail(ErrorCode::InvalidArgument, "map: mapping frame " + std::to_string(i) + " of " + in.frames.root + " is " +
                                           frames[i].name + ", in " + path + " it is " + plan.frames[i] + advice);
  if (scene_fingerprint(in.frames, in.model ? &*in.model : nullptr) != plan.scene_fingerprint)
    fail(ErrorCode::InvalidArgument, "map: the scene changed since " + path + " was made (the poses, calibration " +
                                         "or SfM model of " + in.frames.root + " differ)" + advice);
  in.clustering = plan.clustering;
  in.plan_id = plan.id;
}

}  // namespace focustune::mapping
