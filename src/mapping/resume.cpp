#include "mapping/resume.h"

#include <filesystem>

#include "common/error.h"
#include "common/number_text.h"
#include "common/parse_number.h"
#include "common/version.h"
#include "mapping/map_settings.h"

namespace focustune::mapping {

std::map<std::string, std::string> checkpoint_settings(const MapOptions& o, const RunFacts& f) {
  std::map<std::string, std::string> k = recorded_settings(o, settings::kCheckpoint);
  k["focustune"] = version_string();
  k["backbone_hash"] = std::to_string(f.backbone_hash);
  k["device"] = f.device;
  k["driver"] = f.driver;
  k["activations"] = nn::dtype_suffix(f.activations);
  k["buffer_features"] = nn::dtype_suffix(f.buffer_type);
  k["buffer_capacity"] = std::to_string(f.buffer_capacity);
  k["images"] = std::to_string(f.frames);
  std::string means;
  for (const Eigen::Vector3d& m : f.cluster_means)
    for (int i = 0; i < 3; ++i) means += (means.empty() ? "" : " ") + number_text(m[i], 17);
  k["cluster_means"] = means;
  if (!f.part.empty()) k["part"] = f.part;
  return k;
}

std::optional<MapCheckpoint> read_resume_checkpoint(const CheckpointOptions& o) {
  if (o.file.empty() || !std::filesystem::exists(o.file)) return std::nullopt;
  return read_checkpoint(o.file);
}

uint64_t checkpoint_buffer_capacity(const MapCheckpoint& c) {
  const auto it = c.settings.find("buffer_capacity");
  if (it == c.settings.end()) return 0;
  const Parsed<uint64_t> v = parse_unsigned(it->second);
  return v ? v.value : 0;
}

void check_resume(const std::string& path, const MapCheckpoint& c, const std::map<std::string, std::string>& settings,
                  uint32_t clusters) {
  check_same_settings(path, c.settings, settings);
  if (c.buffer_hashes.size() != clusters)
    fail(ErrorCode::Format, path + ": holds " + std::to_string(c.buffer_hashes.size()) + " buffer hashes for " +
                                std::to_string(clusters) + " clusters");
}

std::vector<uint64_t> buffer_hashes(const TrainingBuffers& buffers, const std::optional<MapCheckpoint>& resumed,
                                    const std::string& path) {
  std::vector<uint64_t> hashes;
  for (size_t c = 0; c < buffers.size(); ++c) {
    hashes.push_back(buffers[c]->content_hash());
    if (resumed && resumed->buffer_hashes[c] != hashes[c])
      fail(ErrorCode::InvalidArgument,
           "map: the training buffer" + (buffers.size() > 1 ? " of cluster " + std::to_string(c) : std::string()) +
               " filled differently from the run that wrote " + path +
               " (another device, driver or input files?), so its training cannot go on here; delete the "
               "checkpoint to start over");
  }
  return hashes;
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
