#pragma once
// Going on from a checkpoint (checkpoint.h, map --checkpoint): what this run records so a later
// run can check it agrees, and the checks a run makes before it goes on from a saved one.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mapping/checkpoint.h"
#include "mapping/map_options.h"
#include "mapping/training_buffer.h"
#include "nn/dtype.h"

namespace focustune::mapping {

// Facts of this run that the options alone do not give.
struct RunFacts {
  uint64_t backbone_hash = 0;    // Backbone::weights_hash()
  nn::DType activations = nn::DType::F32;  // Backbone::feature_dtype(): what --precision resolved to
  std::string device, driver;    // gpu::DeviceInfo name and driver_info
  uint64_t buffer_capacity = 0;  // per cluster, after --fit-buffer
  nn::DType buffer_type = nn::DType::F16;
  uint32_t frames = 0;
  std::vector<Eigen::Vector3d> cluster_means;
  std::string part;  // "PLAN_ID cluster I" for a plan's part; empty for a whole map
};

// Every setting the table (map_settings.h) records in checkpoints, exact to the last bit, and the
// facts. Paths are left out (a moved scene is still the scene; the buffer hash checks the data);
// the device and driver are in, because another GPU's arithmetic trains differently even on the
// same buffer; so is the build (two builds of one uncommitted tree share its revision).
std::map<std::string, std::string> checkpoint_settings(const MapOptions& options, const RunFacts& facts);

// The checkpoint to go on from: the file's content when options.file is set and exists.
// Error(Io/Format) as read_checkpoint.
std::optional<MapCheckpoint> read_resume_checkpoint(const CheckpointOptions& options);

// The capacity a --fit-buffer run trained on, from its checkpoint's settings, so that a resume
// does not refit to whatever memory is free now; 0 when the checkpoint does not say.
uint64_t checkpoint_buffer_capacity(const MapCheckpoint& checkpoint);

// Error(InvalidArgument) naming `path` and the first setting that differs (check_same_settings),
// Error(Format) unless it holds one buffer hash per cluster.
void check_resume(const std::string& path, const MapCheckpoint& checkpoint,
                  const std::map<std::string, std::string>& settings, uint32_t clusters);

// Each buffer's content hash (TrainingBuffer::content_hash). Error(InvalidArgument) when one
// differs from the checkpoint's: another device, driver or input files filled it differently.
std::vector<uint64_t> buffer_hashes(const TrainingBuffers& buffers, const std::optional<MapCheckpoint>& resumed,
                                    const std::string& path);

// Error(Format) naming `path` unless every saved head has this run's `parameters` weights, at
// most the iterations its training runs (`iterations`, per cluster), and all but the last are
// finished.
void check_resumed_heads(const std::string& path, const MapCheckpoint& checkpoint, uint64_t parameters,
                         const std::vector<uint64_t>& iterations);

}  // namespace focustune::mapping
