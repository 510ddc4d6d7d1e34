#include "gpu/pipeline_cache_file.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "common/error.h"
#include "gpu/shader_registry.h"
#include "storage/atomic_file.h"

namespace focustune::gpu {

namespace {

constexpr char kMagic[4] = {'F', 'T', 'P', 'C'};
constexpr uint32_t kFormatVersion = 1;
constexpr size_t kHeaderBytes = 4 + 4 + 8 + 8;  // magic, version, payload bytes, payload checksum
// Vulkan's VkPipelineCacheHeaderVersionOne: length, version, vendorID, deviceID, pipelineCacheUUID.
constexpr size_t kVulkanHeaderBytes = 16 + VK_UUID_SIZE;

struct Fnv1a {
  uint64_t h = 0xcbf29ce484222325ull;
  void bytes(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  }
  template <class T>
  void value(const T& v) { bytes(&v, sizeof v); }
};

uint64_t checksum(const uint8_t* p, size_t n) {
  Fnv1a f;
  f.bytes(p, n);
  return f.h;
}

uint64_t read_u64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

uint32_t read_u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Why the driver's own header is not this device's, or "" when it is.
std::string vulkan_header_mismatch(const std::vector<uint8_t>& data, const DeviceInfo& info) {
  if (data.size() < kVulkanHeaderBytes) return "shorter than Vulkan's pipeline cache header";
  if (read_u32(data.data()) < kVulkanHeaderBytes) return "its Vulkan header length is too small";
  if (read_u32(data.data() + 4) != VK_PIPELINE_CACHE_HEADER_VERSION_ONE) return "an unknown Vulkan header version";
  if (read_u32(data.data() + 8) != info.vendor_id || read_u32(data.data() + 12) != info.device_id)
    return "made for another device";
  if (std::memcmp(data.data() + 16, info.pipeline_cache_uuid, VK_UUID_SIZE) != 0) return "made by another driver build";
  return "";
}

}  // namespace

std::string default_pipeline_cache_dir() {
  namespace fs = std::filesystem;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return (fs::path(xdg) / "focustune").string();
  if (const char* home = std::getenv("HOME"); home && *home) return (fs::path(home) / ".cache" / "focustune").string();
  return "";
}

std::string pipeline_cache_path(const std::string& dir, const DeviceInfo& info) {
  Fnv1a f;
  f.value(info.vendor_id);
  f.value(info.device_id);
  f.value(info.driver_version);
  f.bytes(info.pipeline_cache_uuid, VK_UUID_SIZE);
  f.bytes(info.driver_info.data(), info.driver_info.size());
  f.value(info.storage_16bit);
  f.value(info.float16_arithmetic);
  f.value(info.subgroup_operations);
  f.value(info.subgroup_size_control);
  for (const EmbeddedShader& s : embedded_shaders()) {
    f.bytes(s.name, std::strlen(s.name) + 1);
    f.bytes(s.code, s.words * sizeof(uint32_t));
  }
  char name[40];
  std::snprintf(name, sizeof name, "pipelines-%016llx.bin", static_cast<unsigned long long>(f.h));
  return (std::filesystem::path(dir) / name).string();
}

LoadedPipelineCache read_pipeline_cache_file(const std::string& path, const DeviceInfo& info) {
  LoadedPipelineCache out;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    out.status = "none yet at " + path;
    return out;
  }
  const std::vector<uint8_t> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto ignore = [&](const std::string& why) {
    out.status = "ignored " + path + ": " + why;
    return out;
  };
  if (in.bad()) return ignore("unreadable");
  if (file.size() < kHeaderBytes || std::memcmp(file.data(), kMagic, 4) != 0) return ignore("not a focustune pipeline cache");
  if (read_u32(file.data() + 4) != kFormatVersion) return ignore("another format version");
  const uint64_t bytes = read_u64(file.data() + 8);
  if (bytes != file.size() - kHeaderBytes) return ignore("truncated (" + std::to_string(file.size() - kHeaderBytes) +
                                                         " of " + std::to_string(bytes) + " bytes)");
  if (checksum(file.data() + kHeaderBytes, bytes) != read_u64(file.data() + 16)) return ignore("checksum mismatch");
  std::vector<uint8_t> data(file.begin() + kHeaderBytes, file.end());
  if (const std::string why = vulkan_header_mismatch(data, info); !why.empty()) return ignore(why);
  out.status = "loaded " + std::to_string(data.size()) + " bytes from " + path;
  out.data = std::move(data);
  return out;
}

void write_pipeline_cache_file(const std::string& path, const std::vector<uint8_t>& data) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = fs::path(path).parent_path();
  if (!dir.empty()) fs::create_directories(dir, ec);
  if (ec) fail(ErrorCode::Io, "cannot create the pipeline cache folder '" + dir.string() + "': " + ec.message());
  std::vector<uint8_t> file(kHeaderBytes);
  std::memcpy(file.data(), kMagic, 4);
  const uint32_t version = kFormatVersion;
  const uint64_t bytes = data.size(), sum = checksum(data.data(), data.size());
  std::memcpy(file.data() + 4, &version, 4);
  std::memcpy(file.data() + 8, &bytes, 8);
  std::memcpy(file.data() + 16, &sum, 8);
  file.insert(file.end(), data.begin(), data.end());
  storage::write_file_atomically(path, file.data(), file.size());
}

}  // namespace focustune::gpu
