#pragma once
// What map_scene checks before it goes on from a checkpoint (mapping/checkpoint.h): the settings
// a checkpoint must agree on, and that its heads fit the training this run would do.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mapping/checkpoint.h"
#include "mapping/map_scene.h"

namespace focustune::mapping {

// Facts of this run that the options alone do not give.
struct RunFacts {
  std::string backbone;        // Backbone::name()
  uint64_t backbone_hash = 0;  // Backbone::weights_hash()
  std::string device, driver;  // gpu::DeviceInfo name and driver_info
  uint64_t buffer_capacity = 0;  // per cluster, after --fit-buffer
  nn::DType buffer_type = nn::DType::F16;
  uint32_t frames = 0;
  std::vector<Eigen::Vector3d> cluster_means;
};

// Every setting that changes the map, as text (doubles exact to the last bit). Paths are left
// out (a moved scene is still the scene; the buffer hash checks the data); the device and driver
// are in, because another GPU's arithmetic trains differently even on the same buffer.
std::map<std::string, std::string> checkpoint_settings(const MapOptions& options, const RunFacts& facts);

// The capacity a --fit-buffer run trained on, from its checkpoint's settings, so that a resume
// does not refit to whatever memory is free now; 0 when the checkpoint does not say.
uint64_t checkpoint_buffer_capacity(const MapCheckpoint& checkpoint);

// Error(Format) naming `path` unless every saved head has this run's `parameters` weights, at
// most the iterations its training runs (`iterations`, per cluster), and all but the last are
// finished.
void check_resumed_heads(const std::string& path, const MapCheckpoint& checkpoint, uint64_t parameters,
                         const std::vector<uint64_t>& iterations);

}  // namespace focustune::mapping
