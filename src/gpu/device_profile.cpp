#include "gpu/device_profile.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "common/error.h"
#include "gpu/embedded_profiles.h"

namespace focustune::gpu {

namespace {

using Json = nlohmann::json;

// A limit a profile may set: how to read and write it in a DeviceInfo, and which way is stricter
// (alignments and atom sizes are stricter when larger, everything else when smaller).
struct LimitSlot {
  const char* name;
  bool larger_is_stricter;
  uint64_t (*get)(const DeviceInfo&);
  void (*set)(DeviceInfo&, uint64_t);
};

#define FT_LIMIT(vk_name, member, larger)                                         \
  LimitSlot {                                                                     \
    vk_name, larger, [](const DeviceInfo& d) -> uint64_t { return d.member; },    \
        [](DeviceInfo& d, uint64_t v) { d.member = std::remove_reference_t<decltype(d.member)>(v); } \
  }

const std::vector<LimitSlot>& limit_slots() {
  static const std::vector<LimitSlot> slots = {
      FT_LIMIT("maxComputeSharedMemorySize", max_shared_memory, false),
      FT_LIMIT("maxComputeWorkGroupInvocations", max_workgroup_invocations, false),
      FT_LIMIT("maxComputeWorkGroupSize[0]", max_workgroup_size[0], false),
      FT_LIMIT("maxComputeWorkGroupSize[1]", max_workgroup_size[1], false),
      FT_LIMIT("maxComputeWorkGroupSize[2]", max_workgroup_size[2], false),
      FT_LIMIT("maxComputeWorkGroupCount[0]", max_workgroup_count[0], false),
      FT_LIMIT("maxComputeWorkGroupCount[1]", max_workgroup_count[1], false),
      FT_LIMIT("maxComputeWorkGroupCount[2]", max_workgroup_count[2], false),
      FT_LIMIT("maxPerStageDescriptorStorageBuffers", max_per_stage_storage_buffers, false),
      FT_LIMIT("maxPerStageDescriptorUniformBuffers", max_per_stage_uniform_buffers, false),
      FT_LIMIT("maxPerStageDescriptorSampledImages", max_per_stage_sampled_images, false),
      FT_LIMIT("maxPerStageResources", max_per_stage_resources, false),
      FT_LIMIT("maxDescriptorSetStorageBuffers", max_descriptor_set_storage_buffers, false),
      FT_LIMIT("maxDescriptorSetSampledImages", max_descriptor_set_sampled_images, false),
      FT_LIMIT("maxBoundDescriptorSets", max_bound_descriptor_sets, false),
      FT_LIMIT("maxStorageBufferRange", max_storage_buffer_range, false),
      FT_LIMIT("maxUniformBufferRange", max_uniform_buffer_range, false),
      FT_LIMIT("maxTexelBufferElements", max_texel_buffer_elements, false),
      FT_LIMIT("maxPushConstantsSize", max_push_constants_size, false),
      FT_LIMIT("maxMemoryAllocationCount", max_memory_allocation_count, false),
      FT_LIMIT("maxMemoryAllocationSize", max_memory_allocation_size, false),
      FT_LIMIT("minStorageBufferOffsetAlignment", min_storage_buffer_offset_alignment, true),
      FT_LIMIT("minUniformBufferOffsetAlignment", min_uniform_buffer_offset_alignment, true),
      FT_LIMIT("minTexelBufferOffsetAlignment", min_texel_buffer_offset_alignment, true),
      FT_LIMIT("nonCoherentAtomSize", non_coherent_atom_size, true),
  };
  return slots;
}

#undef FT_LIMIT

// Limits the format accepts but focustune never reads (no kernel uses images or more than one
// set's worth of uniform buffers), so a profile converted from a Khronos file may keep them.
const std::vector<std::string>& unread_limits() {
  static const std::vector<std::string> names = {"maxPerStageDescriptorStorageImages",
                                                 "maxDescriptorSetUniformBuffers"};
  return names;
}

const LimitSlot* find_slot(const std::string& name) {
  for (const LimitSlot& s : limit_slots())
    if (name == s.name) return &s;
  return nullptr;
}

struct Flag {
  const char* name;
  uint32_t bit;
};

const std::vector<Flag>& stage_flags() {
  static const std::vector<Flag> f = {
      {"VK_SHADER_STAGE_VERTEX_BIT", VK_SHADER_STAGE_VERTEX_BIT},
      {"VK_SHADER_STAGE_TESSELLATION_CONTROL_BIT", VK_SHADER_STAGE_TESSELLATION_CONTROL_BIT},
      {"VK_SHADER_STAGE_TESSELLATION_EVALUATION_BIT", VK_SHADER_STAGE_TESSELLATION_EVALUATION_BIT},
      {"VK_SHADER_STAGE_GEOMETRY_BIT", VK_SHADER_STAGE_GEOMETRY_BIT},
      {"VK_SHADER_STAGE_FRAGMENT_BIT", VK_SHADER_STAGE_FRAGMENT_BIT},
      {"VK_SHADER_STAGE_COMPUTE_BIT", VK_SHADER_STAGE_COMPUTE_BIT},
      {"VK_SHADER_STAGE_ALL_GRAPHICS", VK_SHADER_STAGE_ALL_GRAPHICS},
      {"VK_SHADER_STAGE_ALL", VK_SHADER_STAGE_ALL},
      {"VK_SHADER_STAGE_TASK_BIT_EXT", VK_SHADER_STAGE_TASK_BIT_EXT},
      {"VK_SHADER_STAGE_MESH_BIT_EXT", VK_SHADER_STAGE_MESH_BIT_EXT},
      {"VK_SHADER_STAGE_RAYGEN_BIT_KHR", VK_SHADER_STAGE_RAYGEN_BIT_KHR},
      {"VK_SHADER_STAGE_ANY_HIT_BIT_KHR", VK_SHADER_STAGE_ANY_HIT_BIT_KHR},
      {"VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR", VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR},
      {"VK_SHADER_STAGE_MISS_BIT_KHR", VK_SHADER_STAGE_MISS_BIT_KHR},
      {"VK_SHADER_STAGE_INTERSECTION_BIT_KHR", VK_SHADER_STAGE_INTERSECTION_BIT_KHR},
      {"VK_SHADER_STAGE_CALLABLE_BIT_KHR", VK_SHADER_STAGE_CALLABLE_BIT_KHR},
  };
  return f;
}

const std::vector<Flag>& subgroup_flags() {
  static const std::vector<Flag> f = {
      {"VK_SUBGROUP_FEATURE_BASIC_BIT", VK_SUBGROUP_FEATURE_BASIC_BIT},
      {"VK_SUBGROUP_FEATURE_VOTE_BIT", VK_SUBGROUP_FEATURE_VOTE_BIT},
      {"VK_SUBGROUP_FEATURE_ARITHMETIC_BIT", VK_SUBGROUP_FEATURE_ARITHMETIC_BIT},
      {"VK_SUBGROUP_FEATURE_BALLOT_BIT", VK_SUBGROUP_FEATURE_BALLOT_BIT},
      {"VK_SUBGROUP_FEATURE_SHUFFLE_BIT", VK_SUBGROUP_FEATURE_SHUFFLE_BIT},
      {"VK_SUBGROUP_FEATURE_SHUFFLE_RELATIVE_BIT", VK_SUBGROUP_FEATURE_SHUFFLE_RELATIVE_BIT},
      {"VK_SUBGROUP_FEATURE_CLUSTERED_BIT", VK_SUBGROUP_FEATURE_CLUSTERED_BIT},
      {"VK_SUBGROUP_FEATURE_QUAD_BIT", VK_SUBGROUP_FEATURE_QUAD_BIT},
      {"VK_SUBGROUP_FEATURE_PARTITIONED_BIT_NV", VK_SUBGROUP_FEATURE_PARTITIONED_BIT_NV},
      {"VK_SUBGROUP_FEATURE_ROTATE_BIT_KHR", 0x00000200u},
      {"VK_SUBGROUP_FEATURE_ROTATE_CLUSTERED_BIT_KHR", 0x00000400u},
  };
  return f;
}

const std::vector<std::string>& feature_names() {
  static const std::vector<std::string> n = {"shaderFloat16", "storageBuffer16BitAccess", "storageBuffer8BitAccess",
                                             "subgroupSizeControl"};
  return n;
}

[[noreturn]] void bad(const std::string& origin, const std::string& what) {
  fail(ErrorCode::Format, "device profile " + origin + ": " + what);
}

uint64_t count_of(const Json& v, const std::string& origin, const std::string& key) {
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<int64_t>() >= 0))
    bad(origin, "'" + key + "' must be a whole number >= 0");
  return v.get<uint64_t>();
}

uint32_t flags_of(const Json& v, const std::vector<Flag>& known, const std::string& origin, const std::string& key) {
  if (!v.is_array()) bad(origin, "'" + key + "' must be an array of flag names");
  uint32_t bits = 0;
  for (const Json& f : v) {
    const auto it = std::find_if(known.begin(), known.end(),
                                 [&](const Flag& k) { return f.is_string() && f.get<std::string>() == k.name; });
    if (it == known.end()) bad(origin, "'" + key + "' holds an unknown flag " + f.dump());
    bits |= it->bit;
  }
  return bits;
}

VkPhysicalDeviceType type_of(const Json& v, const std::string& origin) {
  const std::string t = v.is_string() ? v.get<std::string>() : "";
  if (t == "VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU") return VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU;
  if (t == "VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU") return VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU;
  if (t == "VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU") return VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU;
  if (t == "VK_PHYSICAL_DEVICE_TYPE_CPU") return VK_PHYSICAL_DEVICE_TYPE_CPU;
  bad(origin, "'deviceType' must be a VK_PHYSICAL_DEVICE_TYPE_* name, not " + v.dump());
}

void read_limits(const Json& limits, DeviceProfile& p, const std::string& origin) {
  if (!limits.is_object()) bad(origin, "'limits' must be an object");
  for (const auto& [key, v] : limits.items()) {
    if (v.is_array()) {
      if (v.size() != 3) bad(origin, "'" + key + "' must hold 3 values");
      for (size_t i = 0; i < 3; ++i) {
        const std::string name = key + "[" + std::to_string(i) + "]";
        if (!find_slot(name)) bad(origin, "unknown limit '" + key + "'");
        p.limits[name] = count_of(v[i], origin, name);
      }
    } else if (key == "timestampComputeAndGraphics") {
      if (!v.is_boolean()) bad(origin, "'" + key + "' must be true or false");
      p.features[key] = v.get<bool>();
    } else if (find_slot(key)) {
      p.limits[key] = count_of(v, origin, key);
    } else if (std::find(unread_limits().begin(), unread_limits().end(), key) == unread_limits().end()) {
      bad(origin, "unknown limit '" + key + "'");
    }
  }
}

void read_subgroup(const Json& s, DeviceProfile& p, const std::string& origin) {
  if (!s.is_object()) bad(origin, "'subgroup' must be an object");
  for (const auto& [key, v] : s.items()) {
    if (key == "subgroupSize") p.subgroup_size = uint32_t(count_of(v, origin, key));
    else if (key == "supportedStages") p.subgroup_stages = flags_of(v, stage_flags(), origin, key);
    else if (key == "supportedOperations") p.subgroup_operations = flags_of(v, subgroup_flags(), origin, key);
    else if (key != "minSubgroupSize" && key != "maxSubgroupSize") bad(origin, "unknown subgroup key '" + key + "'");
  }
}

std::string text_of(const Json& j, const char* key, const std::string& origin, bool required) {
  if (!j.contains(key)) {
    if (required) bad(origin, std::string("no '") + key + "'");
    return "";
  }
  if (!j[key].is_string()) bad(origin, std::string("'") + key + "' must be text");
  return j[key].get<std::string>();
}

void note_stricter(DeviceInfo& d, const std::string& what) { d.limited_by_profile.push_back(what); }

}  // namespace

std::vector<std::string> shipped_profile_names() {
  std::vector<std::string> n;
  for (const EmbeddedProfile& p : embedded_profiles()) n.push_back(p.name);
  return n;
}

DeviceProfile parse_device_profile(const std::string& text, const std::string& origin) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::parse_error& e) {
    bad(origin, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) bad(origin, "not a JSON object");
  DeviceProfile p;
  p.name = text_of(j, "name", origin, true);
  p.source = text_of(j, "source", origin, true);
  p.description = text_of(j, "description", origin, false);
  p.notes = text_of(j, "notes", origin, false);
  for (const auto& [key, v] : j.items()) {
    if (key == "deviceType") p.type = type_of(v, origin);
    else if (key == "limits") read_limits(v, p, origin);
    else if (key == "deviceLocalHeapBytes") p.device_local_bytes = count_of(v, origin, key);
    else if (key == "subgroup") read_subgroup(v, p, origin);
    else if (key == "features") {
      if (!v.is_object()) bad(origin, "'features' must be an object");
      for (const auto& [f, on] : v.items()) {
        if (std::find(feature_names().begin(), feature_names().end(), f) == feature_names().end())
          bad(origin, "unknown feature '" + f + "'");
        if (!on.is_boolean()) bad(origin, "feature '" + f + "' must be true or false");
        p.features[f] = on.get<bool>();
      }
    } else if (key != "name" && key != "source" && key != "description" && key != "notes") {
      bad(origin, "unknown key '" + key + "'");
    }
  }
  return p;
}

DeviceProfile load_device_profile(const std::string& name_or_path) {
  for (const EmbeddedProfile& p : embedded_profiles())
    if (name_or_path == p.name) return parse_device_profile(p.json, std::string("'") + p.name + "'");
  if (name_or_path.find('/') == std::string::npos && name_or_path.find(".json") == std::string::npos) {
    std::string known;
    for (const std::string& n : shipped_profile_names()) known += (known.empty() ? "" : ", ") + n;
    fail(ErrorCode::InvalidArgument, "no device profile named '" + name_or_path + "' (shipped: " + known +
                                         "; or give the path of a profile JSON file)");
  }
  std::ifstream in(name_or_path, std::ios::binary);
  if (!in) fail(ErrorCode::Io, "cannot read device profile '" + name_or_path + "'");
  std::stringstream s;
  s << in.rdbuf();
  return parse_device_profile(s.str(), name_or_path);
}

DeviceInfo apply_device_profile(const DeviceInfo& device, const DeviceProfile& p) {
  DeviceInfo d = device;
  d.profile = p.name;
  d.profile_source = p.source;
  if (p.type && *p.type != d.type) {
    d.type = *p.type;
    note_stricter(d, "deviceType");
  }
  for (const auto& [name, value] : p.limits) {
    const LimitSlot& s = *find_slot(name);
    const uint64_t real = s.get(d);
    if (s.larger_is_stricter ? value > real : value < real) {
      s.set(d, value);
      note_stricter(d, name);
    }
  }
  if (p.device_local_bytes && *p.device_local_bytes < d.device_local_bytes) {
    d.device_local_bytes = *p.device_local_bytes;
    note_stricter(d, "deviceLocalHeapBytes");
  }
  const auto feature = [&](const char* name, bool& have) {
    const auto it = p.features.find(name);
    if (it != p.features.end() && !it->second && have) {
      have = false;
      note_stricter(d, name);
    }
  };
  feature("shaderFloat16", d.float16_arithmetic);
  feature("storageBuffer16BitAccess", d.storage_16bit);
  feature("storageBuffer8BitAccess", d.storage_8bit);
  feature("subgroupSizeControl", d.subgroup_size_control);
  feature("timestampComputeAndGraphics", d.timestamps);
  VkSubgroupFeatureFlags ops = d.subgroup_operations;
  if (p.subgroup_stages && !(*p.subgroup_stages & VK_SHADER_STAGE_COMPUTE_BIT)) ops = 0;
  if (p.subgroup_operations) ops &= *p.subgroup_operations;
  if (ops != d.subgroup_operations) {
    d.subgroup_operations = ops;
    note_stricter(d, "subgroupSupportedOperations");
  }
  return d;
}

std::vector<std::pair<std::string, uint64_t>> device_limits(const DeviceInfo& d) {
  std::vector<std::pair<std::string, uint64_t>> out;
  for (const LimitSlot& s : limit_slots()) out.emplace_back(s.name, s.get(d));
  out.emplace_back("deviceLocalHeapBytes", d.device_local_bytes);
  return out;
}

}  // namespace focustune::gpu
