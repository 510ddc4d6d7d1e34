#pragma once
// Features a driver reports but cannot use: turned off as the device is read, before anything is
// created on it, so focustune takes its fallback kernels instead of crashing inside the driver.
// Each quirk names where it was seen; `focustune devices` lists the ones that applied.
#include <string>

#include "gpu/device_info.h"

namespace focustune::gpu {

// The CPU architecture this build runs on ("x86_64", "aarch64", ...): a CPU driver (lavapipe)
// compiles kernels for it, in this process.
std::string host_architecture();

// Applies every quirk that matches `info` on `host_arch`, appending a line per quirk to
// info.driver_quirks.
void apply_driver_quirks(DeviceInfo& info, const std::string& host_arch);

}  // namespace focustune::gpu
