#pragma once
// A VkPipelineCache kept on disk between runs. GPU drivers turn SPIR-V into machine code in
// vkCreateComputePipelines, seconds per kernel on a phone's first run, and most mobile drivers keep
// no cache of their own: handing the driver an earlier run's cache data lets it skip that work.
// (Mesa's drivers, lavapipe included, also keep their own disk cache.)
//
// One file per device, driver and build: the name hashes the vendor and device ids, the driver
// version and its pipelineCacheUUID, the device features focustune enabled, and every embedded
// SPIR-V word, so a new driver or a new focustune never reads data that was not made for it. The
// file wraps the driver's data in a header of ours (magic, size, checksum) so that a truncated or
// corrupted file is ignored instead of handed to a driver, and the driver's own header (Vulkan's
// VkPipelineCacheHeaderVersionOne) is checked against the device before use.
#include <cstdint>
#include <string>
#include <vector>

#include "gpu/device_info.h"

namespace focustune::gpu {

// Where the CLI keeps pipeline caches: $XDG_CACHE_HOME/focustune, else $HOME/.cache/focustune;
// "" when neither variable is set.
std::string default_pipeline_cache_dir();

// `dir`/pipelines-<16 hex digits>.bin for this device, driver, feature set and build.
std::string pipeline_cache_path(const std::string& dir, const DeviceInfo& info);

struct LoadedPipelineCache {
  std::vector<uint8_t> data;  // the driver's data; empty when nothing usable was there
  std::string status;         // what happened, for --profile: "loaded N bytes", "none yet", "ignored: ..."
};

// Never throws: a missing, unreadable or corrupt file, or one made for another device, gives empty
// data and says why in `status`.
LoadedPipelineCache read_pipeline_cache_file(const std::string& path, const DeviceInfo& info);

// Writes `data` (vkGetPipelineCacheData's) atomically, creating the folder; Error(Io) naming the
// file on failure.
void write_pipeline_cache_file(const std::string& path, const std::vector<uint8_t>& data);

}  // namespace focustune::gpu
