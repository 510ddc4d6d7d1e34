#include "gpu/spirv_reflect.h"

#include <algorithm>
#include <map>

#include "common/error.h"

namespace focustune::gpu {

namespace {
// Opcodes and enumerants from the SPIR-V specification (unified 1.x).
enum : uint32_t {
  OpTypeInt = 21, OpTypeFloat = 22, OpTypeVector = 23, OpTypeImage = 25, OpTypeSampledImage = 27,
  OpTypeStruct = 30, OpTypePointer = 32,
  OpVariable = 59, OpDecorate = 71, OpMemberDecorate = 72,
  DecorationSpecId = 1, DecorationBinding = 33, DecorationDescriptorSet = 34, DecorationOffset = 35,
  StorageUniformConstant = 0, StorageUniform = 2, StorageWorkgroup = 4, StoragePushConstant = 9, StorageStorageBuffer = 12,
  DimBuffer = 5,
};

struct Type {
  uint32_t op = 0;
  uint32_t width = 0;         // scalar bit width
  uint32_t component = 0;     // vector component type
  uint32_t count = 0;         // vector size
  std::vector<uint32_t> members;
  uint32_t pointee = 0, storage = 0;
  uint32_t dim = 0;    // OpTypeImage
  uint32_t image = 0;  // OpTypeSampledImage
};
}  // namespace

ShaderInterface reflect_spirv(const uint32_t* code, size_t words, const std::string& name) {
  if (words < 5 || code[0] != 0x07230203u)
    fail(ErrorCode::Internal, "shader '" + name + "' is not SPIR-V");
  std::map<uint32_t, Type> types;
  std::map<uint32_t, uint32_t> binding, set;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> member_offset;
  std::vector<std::pair<uint32_t, uint32_t>> variables;  // (pointer type, id)
  ShaderInterface out;

  for (size_t i = 5; i < words;) {
    const uint32_t op = code[i] & 0xffffu, len = code[i] >> 16;
    if (len == 0 || i + len > words) fail(ErrorCode::Internal, "shader '" + name + "': truncated SPIR-V");
    const uint32_t* w = code + i;
    switch (op) {
      case OpTypeInt:
      case OpTypeFloat:
      case OpTypeVector:
      case OpTypeStruct:
      case OpTypePointer:
      case OpTypeImage:
      case OpTypeSampledImage: {
        Type& t = types[w[1]];
        t.op = op;
        if (op == OpTypeInt || op == OpTypeFloat) t.width = w[2];
        if (op == OpTypeVector) t.component = w[2], t.count = w[3];
        if (op == OpTypeStruct) t.members.assign(w + 2, w + len);
        if (op == OpTypePointer) t.storage = w[2], t.pointee = w[3];
        if (op == OpTypeImage) t.dim = w[3];  // a storage texel buffer is an image not wrapped in a sampler
        if (op == OpTypeSampledImage) t.image = w[2];
        break;
      }
      case OpVariable: variables.emplace_back(w[1], w[2]); break;
      case OpDecorate:
        if (w[2] == DecorationBinding) binding[w[1]] = w[3];
        if (w[2] == DecorationDescriptorSet) set[w[1]] = w[3];
        if (w[2] == DecorationSpecId) out.spec_ids.push_back(w[3]);
        break;
      case OpMemberDecorate:
        if (w[3] == DecorationOffset) member_offset[{w[1], w[2]}] = w[4];
        break;
      default: break;
    }
    i += len;
  }

  auto scalar_bytes = [&](uint32_t id, bool* is_32bit_scalar) -> uint32_t {
    const Type& t = types[id];
    if (t.op == OpTypeInt || t.op == OpTypeFloat) {
      if (t.width != 32) *is_32bit_scalar = false;
      return t.width / 8;
    }
    *is_32bit_scalar = false;
    if (t.op == OpTypeVector) return types[t.component].width / 8 * t.count;
    return 0;
  };

  for (auto [ptr_type, id] : variables) {
    const Type& ptr = types[ptr_type];
    if (ptr.op != OpTypePointer) continue;
    if (ptr.storage == StorageWorkgroup) out.uses_shared_memory = true;
    if (ptr.storage == StorageStorageBuffer || ptr.storage == StorageUniform) {
      if (!binding.count(id)) continue;
      if (set.count(id) && set[id] != 0)
        out.other_descriptor_sets.push_back(set[id]);
      else
        out.storage_buffer_bindings.push_back(binding[id]);
    } else if (ptr.storage == StorageUniformConstant) {
      if (!binding.count(id)) continue;
      const Type& t = types[ptr.pointee];
      const bool texel_buffer = t.op == OpTypeSampledImage && types[t.image].dim == DimBuffer;
      if (set.count(id) && set[id] != 0)
        out.other_descriptor_sets.push_back(set[id]);
      else
        (texel_buffer ? out.texel_buffer_bindings : out.other_bindings).push_back(binding[id]);
    } else if (ptr.storage == StoragePushConstant) {
      const Type& block = types[ptr.pointee];
      for (uint32_t m = 0; m < block.members.size(); ++m) {
        bool scalar32 = true;
        const uint32_t bytes = scalar_bytes(block.members[m], &scalar32);
        if (!scalar32 || bytes == 0) out.push_constants_are_32bit_scalars = false;
        out.push_constant_bytes = std::max(out.push_constant_bytes, member_offset[{ptr.pointee, m}] + bytes);
      }
    }
  }
  std::sort(out.storage_buffer_bindings.begin(), out.storage_buffer_bindings.end());
  std::sort(out.texel_buffer_bindings.begin(), out.texel_buffer_bindings.end());
  std::sort(out.spec_ids.begin(), out.spec_ids.end());
  return out;
}

}  // namespace focustune::gpu
