#include "mapping/training_buffer.h"

#include <algorithm>
#include <cstring>
#include <string>
#include <utility>

#include "common/error.h"
#include "common/half.h"
#include "storage/binary_writer.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"

namespace focustune::mapping {

namespace {
constexpr VkDeviceSize kSectionAlign = 256;  // >= any minStorageBufferOffsetAlignment
VkDeviceSize align_up(VkDeviceSize x) { return (x + kSectionAlign - 1) / kSectionAlign * kSectionAlign; }
}  // namespace

VisitRecord visit_record(const CameraView& view) {
  VisitRecord r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) r.camera_from_world[4 * i + j] = float(view.camera_from_world(i, j));
  r.K[0] = float(view.K.fx);
  r.K[1] = float(view.K.fy);
  r.K[2] = float(view.K.cx);
  r.K[3] = float(view.K.cy);
  return r;
}

TrainingBuffer::TrainingBuffer(gpu::Context& ctx, const TrainingBufferOptions& options)
    : ctx_(ctx), options_(options), capacity_(options.capacity) {
  const std::string op = "training buffer";
  if (options.channels == 0 || options.capacity == 0)
    fail(ErrorCode::InvalidArgument, op + ": needs channels and a capacity");
  nn::require_dtype(ctx, options.feature_type, op.c_str());
  const uint64_t feature_bytes = uint64_t(options.channels) * nn::dtype_bytes(options.feature_type);
  // Each section is bound whole, so the largest per-instance section sets the bound from
  // maxStorageBufferRange; the whole chunk is one allocation, bounded by maxMemoryAllocationSize.
  const uint64_t range = ctx.info().max_storage_buffer_range;
  const uint64_t alloc = ctx.info().max_memory_allocation_size ? ctx.info().max_memory_allocation_size : range;
  const uint64_t target_bytes = kTargetWords * 4;
  uint64_t cap = std::min(range / std::max<uint64_t>(feature_bytes, target_bytes),
                          (alloc - 2 * kSectionAlign) / (feature_bytes + target_bytes));
  cap = std::min<uint64_t>(cap, 0xffffffffull / options.channels);  // 32-bit element indices
  if (options.max_chunk_instances) cap = std::min(cap, options.max_chunk_instances);
  if (cap > 64) cap = cap / 64 * 64;
  if (cap == 0) fail(ErrorCode::Unsupported, op + ": the device cannot bind one instance");
  chunk_capacity_ = cap;
  for (uint64_t first = 0; first < capacity_; first += cap) {
    BufferChunk c;
    c.first = first;
    c.capacity = uint32_t(std::min(cap, capacity_ - first));
    c.features_offset = 0;
    c.features_bytes = uint64_t(c.capacity) * feature_bytes;
    c.targets_offset = align_up(c.features_bytes);
    const VkDeviceSize bytes = c.targets_offset + uint64_t(c.capacity) * target_bytes;
    c.buffer = ctx.create_buffer(bytes, "training buffer chunk " + std::to_string(chunks_.size()));
    chunks_.push_back(std::move(c));
  }
}

void TrainingBuffer::ensure_scratch(uint32_t cells, uint32_t samples) {
  if (cells > list_cells_) {
    list_ = ctx_.create_buffer(uint64_t(cells) * 4, "sampling cell list");
    list_cells_ = cells;
  }
  if (samples > draws_samples_ || !draws_.valid()) {
    draws_ = ctx_.create_buffer(draws_words(samples) * 4, "sampled cells");
    draws_samples_ = samples;
  }
}

void TrainingBuffer::record_visit(gpu::Stream& s, const VisitInput& v) {
  const std::string op = "training buffer";
  if (pending_) fail(ErrorCode::InvalidArgument, op + ": commit_visit() the previous visit first");
  if (v.samples == 0) fail(ErrorCode::InvalidArgument, op + ": 0 samples per image");
  const uint32_t cells = nn::checked_count(uint64_t(v.view.cells_x()) * v.view.cells_y(), op, "cells");
  if (cells == 0) fail(ErrorCode::InvalidArgument, op + ": empty image");
  const uint32_t reserved = uint32_t(std::min<uint64_t>(v.samples, capacity_ - size_));
  pending_ = true;
  pending_reserved_ = reserved;
  pending_record_ = visit_record(v.view);
  if (reserved == 0) return;
  ensure_scratch(cells, reserved);
  sample_cells(s, {cells, reserved, v.key, v.mask, {&list_}, {&draws_}});
  const uint32_t visit = nn::checked_count(visits_.size(), op, "visits");
  // The reserved slots may straddle chunks: one gather per piece.
  uint32_t done = 0;
  while (done < reserved) {
    const uint64_t at = size_ + done;
    const BufferChunk& c = chunks_.at(at / chunk_capacity_);
    const uint32_t local = uint32_t(at - c.first);
    const uint32_t n = std::min(reserved - done, c.capacity - local);
    const VkDeviceSize fb = VkDeviceSize(options_.channels) * nn::dtype_bytes(options_.feature_type);
    GatherArgs g;
    g.channels = options_.channels;
    g.cells_x = v.view.cells_x();
    g.cells = cells;
    g.feature_type = v.feature_type;
    g.out_type = options_.feature_type;
    g.features = v.features;
    g.draws = {&draws_};
    g.first_sample = done;
    g.count = n;
    g.visit = visit;
    g.out_features = {&c.buffer, c.features_offset + local * fb, n * fb};
    const VkDeviceSize tb = kTargetWords * 4;
    g.out_targets = {&c.buffer, c.targets_offset + local * tb, n * tb};
    gather_samples(s, g);
    done += n;
  }
}

VisitStats TrainingBuffer::commit_visit() {
  if (!pending_) fail(ErrorCode::InvalidArgument, "training buffer: no visit pending");
  pending_ = false;
  VisitStats st;
  if (pending_reserved_ == 0) return st;
  uint32_t counts[2] = {0, 0};
  ctx_.download(draws_, counts, sizeof(counts));
  st.allowed = counts[0];
  st.written = counts[1];
  if (st.written > pending_reserved_)
    fail(ErrorCode::Internal, "training buffer: the GPU wrote " + std::to_string(st.written) + " samples into " +
                                  std::to_string(pending_reserved_) + " slots");
  if (st.written > 0) {
    st.visit = int64_t(visits_.size());
    visits_.push_back(pending_record_);
    size_ += st.written;
  }
  return st;
}

std::vector<uint32_t> TrainingBuffer::download_sampled_cells(uint32_t written) const {
  if (pending_ || written > draws_samples_)
    fail(ErrorCode::InvalidArgument, "training buffer: " + std::to_string(written) + " sampled cells asked for, " +
                                         std::to_string(draws_samples_) + " held" +
                                         (pending_ ? " and a visit pending" : ""));
  std::vector<uint32_t> cells(written);
  if (written > 0) ctx_.download(draws_, cells.data(), VkDeviceSize(written) * 4, 8);  // after the two counts
  return cells;
}

BufferContents TrainingBuffer::download() const {
  if (pending_) fail(ErrorCode::InvalidArgument, "training buffer: download while a visit is pending");
  const uint32_t C = options_.channels;
  BufferContents out;
  out.features.resize(size_ * C);
  out.pixels.resize(size_ * 2);
  out.visits.resize(size_);
  for (const BufferChunk& ch : chunks_) {
    if (ch.first >= size_) break;
    const uint64_t n = std::min<uint64_t>(ch.capacity, size_ - ch.first);
    if (options_.feature_type == nn::DType::F16) {
      std::vector<uint16_t> half(n * C);
      ctx_.download(ch.buffer, half.data(), half.size() * 2, ch.features_offset);
      for (size_t i = 0; i < half.size(); ++i) out.features[ch.first * C + i] = half_to_float(half[i]);
    } else {
      ctx_.download(ch.buffer, out.features.data() + ch.first * C, n * C * 4, ch.features_offset);
    }
    download_targets(ch, n, out);
  }
  return out;
}

void TrainingBuffer::download_targets(const BufferChunk& ch, uint64_t n, BufferContents& out) const {
  std::vector<uint32_t> words(n * kTargetWords);
  ctx_.download(ch.buffer, words.data(), words.size() * 4, ch.targets_offset);
  for (uint64_t i = 0; i < n; ++i) {
    std::memcpy(&out.pixels[(ch.first + i) * 2], &words[i * kTargetWords], 8);
    out.visits[ch.first + i] = words[i * kTargetWords + 2];
  }
}

uint64_t TrainingBuffer::content_hash() const {
  if (pending_) fail(ErrorCode::InvalidArgument, "training buffer: hash while a visit is pending");
  uint64_t h = storage::fnv1a64(&size_, sizeof size_);
  // In slices: a chunk's features can be ~1 GB at the paper's 8M instances.
  constexpr VkDeviceSize kSlice = VkDeviceSize(16) << 20;
  std::vector<char> bytes;
  for (const BufferChunk& ch : chunks_) {
    if (ch.first >= size_) break;
    const uint64_t n = std::min<uint64_t>(ch.capacity, size_ - ch.first);
    const VkDeviceSize features = n * options_.channels * nn::dtype_bytes(options_.feature_type);
    for (const auto& [offset, length] : {std::pair<VkDeviceSize, VkDeviceSize>{ch.features_offset, features},
                                         {ch.targets_offset, n * kTargetWords * 4}})
      for (VkDeviceSize at = 0; at < length; at += kSlice) {
        const VkDeviceSize part = std::min(kSlice, length - at);
        bytes.resize(part);
        ctx_.download(ch.buffer, bytes.data(), part, offset + at);
        h = storage::fnv1a64(bytes.data(), part, h);
      }
  }
  return storage::fnv1a64(visits_.data(), visits_.size() * sizeof(VisitRecord), h);
}

gpu::Buffer TrainingBuffer::upload_visit_table() const {
  const size_t n = std::max<size_t>(visits_.size(), 1);
  gpu::Buffer b = ctx_.create_buffer(n * sizeof(VisitRecord), "visit table");
  if (!visits_.empty()) ctx_.upload(b, visits_.data(), visits_.size() * sizeof(VisitRecord));
  return b;
}

}  // namespace focustune::mapping
