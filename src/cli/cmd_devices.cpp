// `focustune devices`: every Vulkan device with the limits focustune sizes its work from, and
// which one a run would use.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cli/common.h"
#include "gpu/device_profile.h"

namespace focustune::cli {

namespace {

std::string bytes_text(uint64_t b) {
  char buf[32];
  if (b >= (1ull << 30))
    std::snprintf(buf, sizeof(buf), "%.1f GiB", double(b) / (1ull << 30));
  else if (b >= (1ull << 20))
    std::snprintf(buf, sizeof(buf), "%.0f MiB", double(b) / (1ull << 20));
  else
    std::snprintf(buf, sizeof(buf), "%.0f KiB", double(b) / 1024);
  return buf;
}

std::string env_or(const std::string& value, const char* name) {
  if (!value.empty()) return value;
  const char* e = std::getenv(name);
  return e ? e : "";
}

// Every limit and feature a profile may set, as the device presents it; what a profile set is
// marked, with what the real device has.
void print_limits(const gpu::DeviceInfo& effective, const gpu::DeviceInfo& real) {
  std::printf("\nlimits of [%u] %s", effective.index, effective.name.c_str());
  if (!effective.profile.empty())
    std::printf(" as profile '%s'\n  (source: %s)", effective.profile.c_str(), effective.profile_source.c_str());
  std::printf(":\n");
  const auto now = gpu::device_limits(effective), was = gpu::device_limits(real);
  for (size_t i = 0; i < now.size(); ++i) {
    std::string mark;
    if (now[i].second != was[i].second) mark = "   set by the profile (device: " + std::to_string(was[i].second) + ")";
    std::printf("  %-38s %12llu%s\n", now[i].first.c_str(), (unsigned long long)now[i].second, mark.c_str());
  }
  const auto by_profile = [&](const char* what) {
    for (const std::string& w : effective.limited_by_profile)
      if (w == what) return "   set by the profile";
    return "";
  };
  const auto yes = [](bool b) { return b ? "yes" : "no"; };
  std::printf("  %-38s %12s%s\n", "deviceType", effective.type_name(), by_profile("deviceType"));
  std::printf("  %-38s %12s%s\n", "storageBuffer16BitAccess", yes(effective.storage_16bit),
              by_profile("storageBuffer16BitAccess"));
  std::printf("  %-38s %12s%s\n", "shaderFloat16", yes(effective.float16_arithmetic), by_profile("shaderFloat16"));
  std::printf("  %-38s %12s%s\n", "storageBuffer8BitAccess", yes(effective.storage_8bit),
              by_profile("storageBuffer8BitAccess"));
  std::printf("  %-38s %12s%s\n", "subgroupSizeControl", yes(effective.subgroup_size_control),
              by_profile("subgroupSizeControl"));
  std::printf("  %-38s %#12x%s\n", "subgroupSupportedOperations (compute)", effective.subgroup_operations,
              by_profile("subgroupSupportedOperations"));
  std::printf("  %-38s %12s%s\n", "timestamps", yes(effective.timestamps), by_profile("timestampComputeAndGraphics"));
  if (!effective.profile.empty())
    std::printf("  not emulated: the subgroup size stays %u, and the speed is this device's\n", real.subgroup_size);
}

}  // namespace

int cmd_devices(const GlobalOptions& g, bool list_profiles) {
  if (list_profiles) {
    for (const std::string& name : gpu::shipped_profile_names()) {
      const gpu::DeviceProfile p = gpu::load_device_profile(name);
      std::printf("%-24s %s\n%-24s source: %s\n", name.c_str(), p.description.c_str(), "", p.source.c_str());
    }
    return kExitOk;
  }
  const std::string selector = env_or(g.device, "FOCUSTUNE_DEVICE");
  const std::string profile_name = env_or(g.device_profile, "FOCUSTUNE_DEVICE_PROFILE");
  std::vector<gpu::DeviceInfo> devices = gpu::list_devices();
  const std::vector<gpu::DeviceInfo> real = devices;
  if (!profile_name.empty()) {
    const gpu::DeviceProfile profile = gpu::load_device_profile(profile_name);
    for (gpu::DeviceInfo& d : devices) d = gpu::apply_device_profile(d, profile);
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
    for (const std::string& q : d.driver_quirks) std::printf("      driver quirk       %s\n", q.c_str());
  }
  if (!profile_name.empty() || g.verbose) print_limits(chosen, real[chosen.index]);
  std::printf("\nfocustune uses [%u] %s%s%s\n", chosen.index, chosen.name.c_str(),
              chosen.profile.empty() ? "" : (" as profile '" + chosen.profile + "'").c_str(),
              selector.empty() ? " (best by type; --device or FOCUSTUNE_DEVICE picks another)" : "");
  return kExitOk;
}

}  // namespace focustune::cli
