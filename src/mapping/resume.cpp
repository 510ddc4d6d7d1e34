#include "mapping/resume.h"

#include <charconv>
#include <cstdio>

#include "common/error.h"
#include "common/version.h"

namespace focustune::mapping {

namespace {

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

}  // namespace

std::map<std::string, std::string> checkpoint_settings(const MapOptions& o, const RunFacts& f) {
  std::map<std::string, std::string> k;
  // Another build may train differently from the same state; the revision is the nearest check
  // (two builds of one dirty tree share it).
  k["focustune"] = version_string();
  k["backbone"] = f.backbone;
  k["backbone_hash"] = std::to_string(f.backbone_hash);
  k["device"] = f.device;
  k["driver"] = f.driver;
  k["activations"] = nn::dtype_suffix(o.activations);
  k["buffer_features"] = nn::dtype_suffix(f.buffer_type);
  k["images"] = std::to_string(f.frames);
  k["height"] = std::to_string(o.height);
  k["sampling"] = sampling_name(o.sampling);
  if (o.sampling == SamplingMode::Focus) {  // uniform sampling reads neither
    k["seeds"] = seeds_name(o.seeds);
    k["radius"] = exact(o.radius);
  }
  k["buffer_requested"] = std::to_string(o.buffer);
  k["buffer"] = std::to_string(f.buffer_capacity);
  k["clusters"] = std::to_string(o.clusters);
  std::string means;
  for (const Eigen::Vector3d& m : f.cluster_means)
    means += (means.empty() ? "" : " ") + exact(m.x()) + " " + exact(m.y()) + " " + exact(m.z());
  k["cluster_means"] = means;
  k["samples_per_image"] = std::to_string(o.samples_per_image);
  k["max_passes"] = std::to_string(o.max_passes);
  k["epochs"] = std::to_string(o.epochs);
  k["batch"] = std::to_string(o.batch);
  k["max_lr"] = exact(o.max_lr);
  k["seed"] = std::to_string(o.seed);
  k["head_width"] = std::to_string(o.head_width);
  const image::AugmentationRanges& a = o.augmentation;
  k["augmentation"] = exact(a.scale_min) + " " + exact(a.scale_max) + " " + exact(a.angle_max_deg) + " " +
                      exact(a.brightness) + " " + exact(a.contrast);
  return k;
}

uint64_t checkpoint_buffer_capacity(const MapCheckpoint& c) {
  const auto it = c.settings.find("buffer");
  if (it == c.settings.end()) return 0;
  uint64_t v = 0;
  const std::string& s = it->second;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size() ? v : 0;
}

void check_resumed_heads(const std::string& path, const MapCheckpoint& c, uint64_t parameters,
                         const std::vector<uint64_t>& iterations) {
  const std::string advice = "; delete it to start over";
  if (c.heads.size() > iterations.size())
    fail(ErrorCode::Format, path + ": holds " + std::to_string(c.heads.size()) + " heads for " +
                                std::to_string(iterations.size()) + " clusters" + advice);
  for (size_t i = 0; i < c.heads.size(); ++i) {
    const train::TrainingProgress& h = c.heads[i];
    const std::string head = path + ": head " + std::to_string(i);
    if (h.state.params.size() != parameters)
      fail(ErrorCode::Format, head + " holds " + std::to_string(h.state.params.size()) +
                                  " weights, this run's head has " + std::to_string(parameters) + advice);
    if (h.history.iterations() > iterations[i])
      fail(ErrorCode::Format, head + " has run " + std::to_string(h.history.iterations()) + " iterations, this run's " +
                                  "training has " + std::to_string(iterations[i]) + advice);
    if (i + 1 < c.heads.size() && h.history.iterations() != iterations[i])
      fail(ErrorCode::Format, head + " stopped after " + std::to_string(h.history.iterations()) + " of " +
                                  std::to_string(iterations[i]) + " iterations, yet a later head has started" + advice);
  }
}

}  // namespace focustune::mapping
