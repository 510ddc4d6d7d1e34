#include "gpu/stream.h"

#include <algorithm>

#include "common/error.h"
#include "gpu/context.h"
#include "gpu/vk_check.h"

namespace focustune::gpu {

namespace {
constexpr uint32_t kSetsPerPool = 256;
constexpr uint32_t kDescriptorsPerPool = kSetsPerPool * 8;

// One memory barrier covering every kind of access a Stream records: dispatches (shader
// read/write) and copies/fills (transfer read/write).
constexpr VkPipelineStageFlags kStages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
constexpr VkAccessFlags kWrites = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
constexpr VkAccessFlags kAll = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                               VK_ACCESS_TRANSFER_WRITE_BIT;
}  // namespace

GroupCount fold_groups(uint64_t groups, const Context& ctx) {
  const uint64_t max_x = ctx.info().max_workgroup_count[0];
  const uint64_t max_y = ctx.info().max_workgroup_count[1];
  if (groups == 0) groups = 1;
  if (groups <= max_x) return {static_cast<uint32_t>(groups), 1, 1};
  const uint64_t y = (groups + max_x - 1) / max_x;
  if (y > max_y) fail(ErrorCode::InvalidArgument, "dispatch of " + std::to_string(groups) + " work groups is too large");
  return {static_cast<uint32_t>(max_x), static_cast<uint32_t>(y), 1};
}

Stream::Stream(Context& ctx) : ctx_(ctx) {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = ctx_.command_pool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  FT_VK(vkAllocateCommandBuffers(ctx_.device(), &ai, &cb_));
  if (ctx_.options().profile && ctx_.info().timestamps) {
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = 2 * ctx_.options().max_dispatches_per_submit;
    FT_VK(vkCreateQueryPool(ctx_.device(), &qi, nullptr, &queries_));
  }
}

Stream::~Stream() {
  if (recording_) {
    // Abandoned recording (an exception unwound past us): nothing was submitted, just end it.
    vkEndCommandBuffer(cb_);
  }
  for (VkDescriptorPool p : pools_) vkDestroyDescriptorPool(ctx_.device(), p, nullptr);
  for (VkBufferView v : views_) vkDestroyBufferView(ctx_.device(), v, nullptr);
  if (queries_) vkDestroyQueryPool(ctx_.device(), queries_, nullptr);
  if (marks_) vkDestroyQueryPool(ctx_.device(), marks_, nullptr);
  vkFreeCommandBuffers(ctx_.device(), ctx_.command_pool(), 1, &cb_);
}

void Stream::begin_if_needed() {
  if (recording_) return;
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  FT_VK(vkBeginCommandBuffer(cb_, &bi));
  if (queries_) vkCmdResetQueryPool(cb_, queries_, 0, 2 * ctx_.options().max_dispatches_per_submit);
  recording_ = true;
  dispatches_ = 0;
}

VkDeviceSize texel_bytes(VkFormat format) {
  switch (format) {
    case VK_FORMAT_R16_SFLOAT: return 2;
    case VK_FORMAT_R32_SFLOAT: return 4;
    case VK_FORMAT_R16G16B16A16_SFLOAT: return 8;
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
    default: return 0;
  }
}

Stream::Resolved Stream::resolve(const Arg& a, bool descriptor) const {
  const Buffer* b = a.range.buffer;
  if (!b || !b->valid()) fail(ErrorCode::InvalidArgument, "a kernel argument is an empty buffer");
  const VkDeviceSize offset = a.range.offset;
  if (offset >= b->size())
    fail(ErrorCode::InvalidArgument, "offset " + std::to_string(offset) + " is past the end of buffer '" + b->name() + "'");
  const VkDeviceSize size = a.range.size == VK_WHOLE_SIZE ? b->size() - offset : a.range.size;
  if (size == 0 || size > b->size() - offset)
    fail(ErrorCode::InvalidArgument, "range of " + std::to_string(size) + " bytes at " + std::to_string(offset) +
                                         " overruns buffer '" + b->name() + "' (" + std::to_string(b->size()) + " bytes)");
  const DeviceInfo& info = ctx_.info();
  if (descriptor && a.texel_format != VK_FORMAT_UNDEFINED) {
    const VkDeviceSize texel = texel_bytes(a.texel_format);
    if (texel == 0) fail(ErrorCode::Internal, "texel buffers are read as R32F, R16F, RGBA32F or RGBA16F only");
    if (!info.uniform_texel_floats)
      fail(ErrorCode::Unsupported, info.name + " cannot read R32F, R16F, RGBA32F and RGBA16F uniform texel buffers");
    if (offset % info.min_texel_buffer_offset_alignment != 0 || size % texel != 0)
      fail(ErrorCode::InvalidArgument, "texel view of " + std::to_string(size) + " bytes at " + std::to_string(offset) +
                                           " of buffer '" + b->name() + "' is not aligned to minTexelBufferOffsetAlignment (" +
                                           std::to_string(info.min_texel_buffer_offset_alignment) +
                                           ") or whole texels of " + std::to_string(texel) + " bytes");
    if (size / texel > info.max_texel_buffer_elements)
      fail(ErrorCode::InvalidArgument, "texel view of " + std::to_string(size / texel) + " texels of buffer '" +
                                           b->name() + "' exceeds the device's maxTexelBufferElements (" +
                                           std::to_string(info.max_texel_buffer_elements) + ")");
  } else if (descriptor) {
    if (size > info.max_storage_buffer_range)
      fail(ErrorCode::InvalidArgument, "binding " + std::to_string(size) + " bytes of buffer '" + b->name() +
                                           "' exceeds the device's maxStorageBufferRange (" +
                                           std::to_string(info.max_storage_buffer_range) +
                                           "); bind it in chunks");
    if (offset % info.min_storage_buffer_offset_alignment != 0)
      fail(ErrorCode::InvalidArgument, "binding offset " + std::to_string(offset) + " of buffer '" + b->name() +
                                           "' is not a multiple of minStorageBufferOffsetAlignment");
  }
  return {b->handle(), b->id(), offset, size, a.access};
}

VkBufferView Stream::texel_view(const Resolved& r, VkFormat format) {
  VkBufferViewCreateInfo vi{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  vi.buffer = r.buffer;
  vi.format = format;
  vi.offset = r.offset;
  vi.range = r.size;
  VkBufferView view = VK_NULL_HANDLE;
  FT_VK(vkCreateBufferView(ctx_.device(), &vi, nullptr, &view));
  views_.push_back(view);  // destroyed once the submit that reads it has finished
  return view;
}

void Stream::order(const std::vector<Resolved>& accesses) {
  HazardTracker& h = ctx_.hazards();
  bool hazard = false;
  for (const Resolved& r : accesses) hazard = hazard || h.conflicts(r.id, r.offset, r.size, r.access);
  if (hazard) {
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = kWrites;
    mb.dstAccessMask = kAll;
    vkCmdPipelineBarrier(cb_, kStages, kStages, 0, 1, &mb, 0, nullptr, 0, nullptr);
    h.clear();
    barriers_++;
  }
  for (const Resolved& r : accesses) h.record(r.id, r.offset, r.size, r.access);
}

void Stream::dispatch(const Pipeline& pipeline, std::initializer_list<Arg> args, const void* push,
                      uint32_t push_bytes, GroupCount groups, Work work) {
  if (args.size() != pipeline.bindings)
    fail(ErrorCode::Internal, "kernel '" + pipeline.name + "' takes " + std::to_string(pipeline.bindings) +
                                  " buffers, " + std::to_string(args.size()) + " given");
  if (push_bytes != pipeline.push_constant_bytes)
    fail(ErrorCode::Internal, "kernel '" + pipeline.name + "' takes " + std::to_string(pipeline.push_constant_bytes) +
                                  " bytes of push constants, " + std::to_string(push_bytes) + " given");
  const DeviceInfo& info = ctx_.info();
  if (groups.x > info.max_workgroup_count[0] || groups.y > info.max_workgroup_count[1] ||
      groups.z > info.max_workgroup_count[2])
    fail(ErrorCode::Internal, "kernel '" + pipeline.name + "': work-group count exceeds the device limit; use fold_groups");

  std::vector<Resolved> accesses;
  accesses.reserve(args.size());
  for (const Arg& a : args) {
    const size_t i = accesses.size();
    const bool texel_binding = pipeline.binding_types[i] == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    if (texel_binding != (a.texel_format != VK_FORMAT_UNDEFINED))
      fail(ErrorCode::Internal, "kernel '" + pipeline.name + "' binding " + std::to_string(i) + " is a " +
                                    (texel_binding ? "texel buffer: pass gpu::in_texels" : "storage buffer") +
                                    (texel_binding ? "" : ", the argument names a texel format"));
    accesses.push_back(resolve(a, true));
  }

  if (recording_ && dispatches_ >= ctx_.options().max_dispatches_per_submit) submit();
  begin_if_needed();

  if (sets_in_pool_ == 0 || sets_in_pool_ >= kSetsPerPool || pools_.empty()) {
    const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kDescriptorsPerPool},
                                           {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kDescriptorsPerPool}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = kSetsPerPool;
    pi.poolSizeCount = 2;
    pi.pPoolSizes = sizes;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    FT_VK(vkCreateDescriptorPool(ctx_.device(), &pi, nullptr, &pool));
    pools_.push_back(pool);
    sets_in_pool_ = 0;
  }
  if (args.size() > 8) fail(ErrorCode::Internal, "kernels take at most 8 buffers");
  VkDescriptorSetAllocateInfo si{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  si.descriptorPool = pools_.back();
  si.descriptorSetCount = 1;
  si.pSetLayouts = &pipeline.set_layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  FT_VK(vkAllocateDescriptorSets(ctx_.device(), &si, &set));
  sets_in_pool_++;

  std::vector<VkDescriptorBufferInfo> infos(accesses.size());
  std::vector<VkBufferView> views(accesses.size(), VK_NULL_HANDLE);
  std::vector<VkWriteDescriptorSet> writes(accesses.size());
  size_t i = 0;
  for (const Arg& a : args) {
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = set;
    writes[i].dstBinding = static_cast<uint32_t>(i);
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = pipeline.binding_types[i];
    if (a.texel_format != VK_FORMAT_UNDEFINED) {
      views[i] = texel_view(accesses[i], a.texel_format);
      writes[i].pTexelBufferView = &views[i];
    } else {
      infos[i] = {accesses[i].buffer, accesses[i].offset, accesses[i].size};
      writes[i].pBufferInfo = &infos[i];
    }
    ++i;
  }
  vkUpdateDescriptorSets(ctx_.device(), static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);

  order(accesses);
  vkCmdBindPipeline(cb_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.handle);
  vkCmdBindDescriptorSets(cb_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.layout, 0, 1, &set, 0, nullptr);
  if (push_bytes) vkCmdPushConstants(cb_, pipeline.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes, push);
  if (queries_) {
    vkCmdWriteTimestamp(cb_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_, 2 * dispatches_);
  }
  vkCmdDispatch(cb_, groups.x, groups.y, groups.z);
  if (queries_) {
    vkCmdWriteTimestamp(cb_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 2 * dispatches_ + 1);
    if (work.bytes < 0) {
      work.bytes = 0;
      for (const Resolved& r : accesses) work.bytes += double(r.size) * (r.access == Access::ReadWrite ? 2 : 1);
    }
    timed_.push_back({pipeline.name, &pipeline.key, work});
  }
  dispatches_++;
}

void Stream::copy(BufferRange src, BufferRange dst) {
  Resolved s = resolve({src, Access::Read}, false);
  Resolved d = resolve({dst, Access::Write}, false);
  if (s.size != d.size && src.size != VK_WHOLE_SIZE && dst.size != VK_WHOLE_SIZE)
    fail(ErrorCode::InvalidArgument, "copy between ranges of different sizes");
  const VkDeviceSize bytes = std::min(s.size, d.size);
  s.size = d.size = bytes;
  if (s.id == d.id && s.offset < d.offset + bytes && d.offset < s.offset + bytes)
    fail(ErrorCode::InvalidArgument, "copy between overlapping ranges of one buffer");
  begin_if_needed();
  order({s, d});
  VkBufferCopy region{s.offset, d.offset, bytes};
  vkCmdCopyBuffer(cb_, s.buffer, d.buffer, 1, &region);
}

void Stream::fill(BufferRange dst, uint32_t value) {
  Resolved d = resolve({dst, Access::Write}, false);
  if (d.offset % 4 || d.size % 4) fail(ErrorCode::InvalidArgument, "fill needs a 4-byte aligned range");
  begin_if_needed();
  order({d});
  vkCmdFillBuffer(cb_, d.buffer, d.offset, d.size, value);
}

void Stream::submit() {
  if (!recording_) return;
  // Make every write of this submit visible to the host: downloads read mapped memory directly.
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = kWrites;
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cb_, kStages, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
  FT_VK(vkEndCommandBuffer(cb_));
  recording_ = false;
  ctx_.submit_and_wait(cb_);
  submits_++;
  flush_timestamps();
  if (marks_written_ > mark_ticks_.size()) {
    const size_t first = mark_ticks_.size();
    mark_ticks_.resize(marks_written_);
    FT_VK(vkGetQueryPoolResults(ctx_.device(), marks_, static_cast<uint32_t>(first),
                                static_cast<uint32_t>(marks_written_ - first), (marks_written_ - first) * sizeof(uint64_t),
                                mark_ticks_.data() + first, sizeof(uint64_t),
                                VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  }
  FT_VK(vkResetCommandBuffer(cb_, 0));
  for (VkDescriptorPool p : pools_) vkDestroyDescriptorPool(ctx_.device(), p, nullptr);
  pools_.clear();
  for (VkBufferView v : views_) vkDestroyBufferView(ctx_.device(), v, nullptr);
  views_.clear();
  sets_in_pool_ = 0;
  dispatches_ = 0;
}

namespace {
constexpr uint32_t kMaxMarks = 64;
}

void Stream::mark() {
  if (!ctx_.info().timestamps) return;
  if (!marks_) {
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = kMaxMarks;
    FT_VK(vkCreateQueryPool(ctx_.device(), &qi, nullptr, &marks_));
  }
  if (marks_written_ >= kMaxMarks)
    fail(ErrorCode::Internal, "more than " + std::to_string(kMaxMarks) + " timing marks without take_mark_intervals_ms()");
  begin_if_needed();
  // The first mark resets the pool; later ones may land in later command buffers of the same
  // queue, whose timestamps share one time base.
  if (marks_written_ == 0) vkCmdResetQueryPool(cb_, marks_, 0, kMaxMarks);
  vkCmdWriteTimestamp(cb_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, marks_, marks_written_++);
}

std::vector<double> Stream::take_mark_intervals_ms() {
  if (recording_ && marks_written_ > mark_ticks_.size())
    fail(ErrorCode::Internal, "take_mark_intervals_ms() before the marks were submitted");
  std::vector<double> ms;
  const uint32_t bits = ctx_.info().timestamp_valid_bits;
  const uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
  for (size_t i = 1; i < mark_ticks_.size(); ++i)
    ms.push_back(double((mark_ticks_[i] - mark_ticks_[i - 1]) & mask) * ctx_.info().timestamp_period_ns * 1e-6);
  mark_ticks_.clear();
  marks_written_ = 0;
  return ms;
}

void Stream::flush_timestamps() {
  if (!queries_ || timed_.empty()) return;
  std::vector<uint64_t> stamps(2 * timed_.size());
  FT_VK(vkGetQueryPoolResults(ctx_.device(), queries_, 0, static_cast<uint32_t>(stamps.size()),
                              stamps.size() * sizeof(uint64_t), stamps.data(), sizeof(uint64_t),
                              VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  const uint32_t bits = ctx_.info().timestamp_valid_bits;
  const uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
  for (size_t i = 0; i < timed_.size(); ++i) {
    const uint64_t ticks = (stamps[2 * i + 1] - stamps[2 * i]) & mask;
    const Work& w = timed_[i].work;
    ctx_.profiler().add(timed_[i].label, double(ticks) * ctx_.info().timestamp_period_ns * 1e-6, w.flops, w.bytes,
                        *timed_[i].pipeline_key);
  }
  timed_.clear();
}

}  // namespace focustune::gpu
