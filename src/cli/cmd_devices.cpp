// `focustune devices`: every Vulkan device with the limits focustune sizes its work from, and
// which one a run would use.
#include <cstdio>
#include <cstdlib>

#include "cli/common.h"

namespace focustune::cli {

static std::string bytes_text(uint64_t b) {
  char buf[32];
  if (b >= (1ull << 30))
    std::snprintf(buf, sizeof(buf), "%.1f GiB", double(b) / (1ull << 30));
  else if (b >= (1ull << 20))
    std::snprintf(buf, sizeof(buf), "%.0f MiB", double(b) / (1ull << 20));
  else
    std::snprintf(buf, sizeof(buf), "%.0f KiB", double(b) / 1024);
  return buf;
}

int cmd_devices(const GlobalOptions& g) {
  const auto devices = gpu::list_devices();
  std::string selector = g.device;
  if (selector.empty()) {
    const char* env = std::getenv("FOCUSTUNE_DEVICE");
    if (env) selector = env;
  }
  const gpu::DeviceInfo& chosen = gpu::select_device(devices, selector);
  for (const auto& d : devices) {
    const bool used = d.index == chosen.index;
    std::printf("%s[%u] %s (%s, Vulkan %s%s%s)\n", used ? "* " : "  ", d.index, d.name.c_str(), d.type_name(),
                gpu::format_api_version(d.api_version).c_str(), d.driver_name.empty() ? "" : ", ",
                d.driver_name.c_str());
    std::printf("      shared memory      %s per work group\n", bytes_text(d.max_shared_memory).c_str());
    std::printf("      work group         %u invocations (max size %u x %u x %u)\n", d.max_workgroup_invocations,
                d.max_workgroup_size[0], d.max_workgroup_size[1], d.max_workgroup_size[2]);
    std::printf("      work-group count   %u x %u x %u\n", d.max_workgroup_count[0], d.max_workgroup_count[1],
                d.max_workgroup_count[2]);
    std::printf("      storage buffer     %s per binding, %s per allocation, %u allocations\n",
                bytes_text(d.max_storage_buffer_range).c_str(), bytes_text(d.max_memory_allocation_size).c_str(),
                d.max_memory_allocation_count);
    std::printf("      device memory      %s\n", bytes_text(d.device_local_bytes).c_str());
    if (d.subgroup_size_control)
      std::printf("      subgroup size      %u (control: %u..%u)\n", d.subgroup_size, d.min_subgroup_size,
                  d.max_subgroup_size);
    else
      std::printf("      subgroup size      %u\n", d.subgroup_size);
    std::printf("      fp16               storage %s, arithmetic %s\n", d.storage_16bit ? "yes" : "no",
                d.float16_arithmetic ? "yes" : "no");
    std::printf("      timestamps         %s\n", d.timestamps ? "yes" : "no");
  }
  std::printf("\nfocustune uses [%u] %s%s\n", chosen.index, chosen.name.c_str(),
              selector.empty() ? " (best by type; --device or FOCUSTUNE_DEVICE picks another)" : "");
  return kExitOk;
}

}  // namespace focustune::cli
