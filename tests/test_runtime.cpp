// The Vulkan runtime itself: device selection, memory, pipelines and their checks, hazard
// tracking, bounded submits, transfers, profiling, and that validation messages are caught.
#include <gtest/gtest.h>

#include <sstream>

#include "common/error.h"
#include "cpu_reference/elementwise.h"
#include "gpu/device_info.h"
#include "gpu/hazards.h"
#include "gpu/shader_registry.h"
#include "gpu/spirv_reflect.h"
#include "gpu_test.h"
#include "nn/ops/elementwise.h"
#include "nn/ops/gemm.h"

namespace focustune::test {

using gpu::Access;
using nn::DType;

static gpu::DeviceInfo fake_device(uint32_t index, VkPhysicalDeviceType type, const char* name) {
  gpu::DeviceInfo d;
  d.index = index;
  d.type = type;
  d.name = name;
  return d;
}

TEST(DeviceSelection, PrefersDiscreteThenIntegratedThenVirtualThenCpu) {
  std::vector<gpu::DeviceInfo> devs = {fake_device(0, VK_PHYSICAL_DEVICE_TYPE_CPU, "llvmpipe"),
                                       fake_device(1, VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU, "virtio"),
                                       fake_device(2, VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU, "Mali-G710"),
                                       fake_device(3, VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, "Radeon RX")};
  EXPECT_EQ(gpu::select_device(devs, "").index, 3u);
  devs.pop_back();
  EXPECT_EQ(gpu::select_device(devs, "").index, 2u);
  devs.pop_back();
  EXPECT_EQ(gpu::select_device(devs, "").index, 1u);
  devs.pop_back();
  EXPECT_EQ(gpu::select_device(devs, "").index, 0u);
}

TEST(DeviceSelection, ByIndexOrCaseInsensitiveName) {
  std::vector<gpu::DeviceInfo> devs = {fake_device(0, VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, "NVIDIA RTX"),
                                       fake_device(1, VK_PHYSICAL_DEVICE_TYPE_CPU, "llvmpipe (LLVM 15)")};
  EXPECT_EQ(gpu::select_device(devs, "1").index, 1u);
  EXPECT_EQ(gpu::select_device(devs, "LLVMPIPE").index, 1u);
  EXPECT_EQ(gpu::select_device(devs, "rtx").index, 0u);
  try {
    gpu::select_device(devs, "adreno");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::NoDevice);
    EXPECT_NE(std::string(e.what()).find("llvmpipe"), std::string::npos) << "the message lists the devices";
  }
}

TEST(HazardTracker, DetectsReadAfterWriteWriteAfterReadAndWriteAfterWrite) {
  gpu::HazardTracker h;
  h.record(1, 0, 100, Access::Write);
  EXPECT_TRUE(h.conflicts(1, 50, 10, Access::Read));    // RAW
  EXPECT_TRUE(h.conflicts(1, 99, 10, Access::Write));   // WAW, overlapping by one byte
  EXPECT_FALSE(h.conflicts(1, 100, 10, Access::Read));  // disjoint range of the same buffer
  EXPECT_FALSE(h.conflicts(2, 0, 100, Access::Read));   // another buffer
  h.clear();
  h.record(1, 0, 100, Access::Read);
  EXPECT_FALSE(h.conflicts(1, 0, 100, Access::Read));  // read after read needs no barrier
  EXPECT_TRUE(h.conflicts(1, 0, 100, Access::Write));  // WAR
}

TEST(SpirvReflection, ReadsBindingsPushConstantsAndSpecIds) {
  const auto& s = gpu::find_shader("add_f32");
  const auto iface = gpu::reflect_spirv(s.code, s.words, "add_f32");
  EXPECT_EQ(iface.storage_buffer_bindings, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(iface.push_constant_bytes, 8u);
  EXPECT_TRUE(iface.push_constants_are_32bit_scalars);
  EXPECT_EQ(iface.spec_ids, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(SpirvReflection, TellsTexelBuffersFromStorageBuffers) {
  const auto& s = gpu::find_shader("gemm_sg");
  const auto iface = gpu::reflect_spirv(s.code, s.words, "gemm_sg");
  EXPECT_EQ(iface.texel_buffer_bindings, (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(iface.storage_buffer_bindings, (std::vector<uint32_t>{2, 3}));
  EXPECT_TRUE(iface.other_bindings.empty());
  EXPECT_EQ(iface.push_constant_bytes, 68u);
}

// Shared memory is sized by the host (it depends on specialization constants), so a shader that
// declares it must come with a size, or its limit could not be checked.
TEST(SpirvReflection, SeesSharedMemoryAndPipelinesMustSizeIt) {
  for (const char* with : {"reduce_sum_f32", "sample_cells", "gemm_f32_f32", "conv2d_gemm_f32"}) {
    const auto& s = gpu::find_shader(with);
    EXPECT_TRUE(gpu::reflect_spirv(s.code, s.words, with).uses_shared_memory) << with;
  }
  for (const char* without : {"add_f32", "gemm_sg", "gather_rows_u32"}) {
    const auto& s = gpu::find_shader(without);
    EXPECT_FALSE(gpu::reflect_spirv(s.code, s.words, without).uses_shared_memory) << without;
  }
  gpu::Context& ctx = shared_context();
  try {
    ctx.pipeline({"reduce_sum_f32", {64, 1, 1}, {}, 0, 2, 28});
    ADD_FAILURE() << "a shared-memory kernel without a size was created";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Internal);
    EXPECT_NE(std::string(e.what()).find("declares shared memory"), std::string::npos) << e.what();
  }
}

class RuntimeTest : public GpuTest {};

// A kernel's texel-buffer bindings take gpu::in_texels arguments and nothing else, at offsets and
// sizes a texel view allows; what the gemm kernel reads through them is tested in
// test_gemm_variants.cpp.
TEST_F(RuntimeTest, TexelBufferArgumentsAreChecked) {
  const gpu::DeviceInfo& info = ctx().info();
  if (!info.uniform_texel_floats) GTEST_SKIP() << info.name << " has no RGBA32F uniform texel buffers";
  const uint32_t sg = info.subgroup_size ? info.subgroup_size : 8;
  const gpu::PipelineDesc desc{"gemm_sg", {sg, 1, 1}, {sg, 4, 4 * sg, 0, 1, 0}, 0, 4, 68};
  const gpu::Pipeline& p = ctx().pipeline(desc);
  ASSERT_EQ(p.binding_types.size(), 4u);
  EXPECT_EQ(p.binding_types[0], VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER);
  EXPECT_EQ(p.binding_types[2], VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);

  gpu::Buffer a = ctx().create_buffer(4096, "a"), c = ctx().create_buffer(4096, "c");
  const uint32_t push[17] = {};
  const VkFormat f32x4 = VK_FORMAT_R32G32B32A32_SFLOAT;
  gpu::Stream s(ctx());
  const auto error_of = [&](std::initializer_list<gpu::Arg> args, ErrorCode code) {
    try {
      s.dispatch(p, args, push, sizeof(push), {1, 1, 1});
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), code) << e.what();
      return std::string(e.what());
    }
    ADD_FAILURE() << "dispatch accepted";
    return std::string();
  };
  std::string e = error_of({gpu::in(a), gpu::in_texels({&a}, f32x4), gpu::in(a), gpu::out(c)}, ErrorCode::Internal);
  EXPECT_NE(e.find("binding 0 is a texel buffer"), std::string::npos) << e;
  e = error_of({gpu::in_texels({&a}, f32x4), gpu::in_texels({&a}, f32x4), gpu::in_texels({&a}, f32x4), gpu::out(c)},
               ErrorCode::Internal);
  EXPECT_NE(e.find("binding 2 is a storage buffer"), std::string::npos) << e;
  e = error_of({gpu::in_texels({&a, 16, 100}, f32x4), gpu::in_texels({&a}, f32x4), gpu::in(a), gpu::out(c)},
               ErrorCode::InvalidArgument);
  EXPECT_NE(e.find("whole texels of 16 bytes"), std::string::npos) << e;
  if (info.min_texel_buffer_offset_alignment > 4) {
    e = error_of({gpu::in_texels({&a, 4, 64}, f32x4), gpu::in_texels({&a}, f32x4), gpu::in(a), gpu::out(c)},
                 ErrorCode::InvalidArgument);
    EXPECT_NE(e.find("minTexelBufferOffsetAlignment"), std::string::npos) << e;
  }
  e = error_of({gpu::in_texels({&a}, VK_FORMAT_R8G8B8A8_UNORM), gpu::in_texels({&a}, f32x4), gpu::in(a), gpu::out(c)},
               ErrorCode::Internal);
  EXPECT_NE(e.find("R32F, R16F, RGBA32F or RGBA16F"), std::string::npos) << e;
}

TEST_F(RuntimeTest, ValidationMessagesAreCaught) {
  // A zero-sized buffer violates VUID-VkBufferCreateInfo-size-00912: the layer must report it,
  // otherwise "no validation message" in every other test would prove nothing.
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = 0;
  bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer b = VK_NULL_HANDLE;
  vkCreateBuffer(ctx().device(), &bi, nullptr, &b);
  if (b) vkDestroyBuffer(ctx().device(), b, nullptr);
  EXPECT_GE(ctx().validation_message_count(), 1u);
  const auto messages = ctx().validation_messages();
  EXPECT_NE(messages.front().find("size"), std::string::npos) << messages.front();
  ctx().clear_validation_messages();
}

TEST_F(RuntimeTest, SmallBuffersShareOneDeviceAllocation) {
  const auto before = ctx().memory().stats();
  std::vector<gpu::Buffer> buffers;
  for (int i = 0; i < 100; ++i) buffers.push_back(ctx().create_buffer(1000 + i, "small"));
  const auto during = ctx().memory().stats();
  EXPECT_LE(during.device_memory_allocations - before.device_memory_allocations, 1u);
  EXPECT_EQ(during.live_buffers - before.live_buffers, 100u);
  // Distinct, non-overlapping memory: write a pattern to each, read all back.
  for (int i = 0; i < 100; ++i) {
    std::vector<uint8_t> v(buffers[i].size(), uint8_t(i));
    ctx().upload(buffers[i], v.data(), v.size());
  }
  for (int i = 0; i < 100; ++i) {
    std::vector<uint8_t> v(buffers[i].size());
    ctx().download(buffers[i], v.data(), v.size());
    EXPECT_EQ(std::count(v.begin(), v.end(), uint8_t(i)), long(v.size())) << "buffer " << i;
  }
  buffers.clear();
  EXPECT_EQ(ctx().memory().stats().used_bytes, before.used_bytes);
  EXPECT_EQ(ctx().memory().stats().device_memory_allocations, before.device_memory_allocations);
}

TEST_F(RuntimeTest, FreedRangesAreCoalescedAndReused) {
  const auto base = ctx().memory().stats();
  gpu::Buffer keep = ctx().create_buffer(4096, "keep");  // holds the block open
  {
    std::vector<gpu::Buffer> tmp;
    for (int i = 0; i < 8; ++i) tmp.push_back(ctx().create_buffer(1 << 20, "tmp"));
  }
  // Eight freed 1 MiB ranges coalesce into one range that fits an 8 MiB buffer in the same block.
  gpu::Buffer big = ctx().create_buffer(8 << 20, "big");
  EXPECT_EQ(ctx().memory().stats().device_memory_allocations - base.device_memory_allocations, 1u);
}

TEST_F(RuntimeTest, OversizedBufferIsRejectedWithAMessage) {
  try {
    ctx().create_buffer(ctx().info().max_memory_allocation_size + 1, "training buffer");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("training buffer"), std::string::npos);
  }
}

TEST_F(RuntimeTest, BindingBeyondMaxStorageBufferRangeIsRejected) {
  const uint64_t range = ctx().info().max_storage_buffer_range;
  if (range >= ctx().info().max_memory_allocation_size) GTEST_SKIP() << "device binds whole allocations";
  gpu::Buffer big = ctx().create_buffer(range + 256, "big");
  gpu::Stream s(ctx());
  try {
    nn::add(s, {&big}, {&big}, {&big}, uint32_t((range + 256) / 4), DType::F32);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("maxStorageBufferRange"), std::string::npos) << e.what();
  }
}

TEST_F(RuntimeTest, PipelineDescriptionsAreCheckedAgainstShaderAndDevice) {
  auto expect_error = [&](gpu::PipelineDesc d, ErrorCode code, const char* what) {
    try {
      ctx().pipeline(d);
      ADD_FAILURE() << "expected an error: " << what;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), code) << what << ": " << e.what();
    }
  };
  const gpu::PipelineDesc good{"add_f32", {64, 1, 1}, {}, 0, 3, 8};
  EXPECT_NO_THROW(ctx().pipeline(good));
  auto d = good;
  d.bindings = 2;
  expect_error(d, ErrorCode::Internal, "binding count");
  d = good;
  d.push_constant_bytes = 12;
  expect_error(d, ErrorCode::Internal, "push-constant size");
  d = good;
  d.local_size[0] = ctx().info().max_workgroup_invocations + 1;
  expect_error(d, ErrorCode::Unsupported, "work-group size");
  d = good;
  d.shared_bytes = ctx().info().max_shared_memory + 1;
  expect_error(d, ErrorCode::Unsupported, "shared memory");
  d = good;
  d.shader = "no_such_kernel";
  expect_error(d, ErrorCode::Internal, "unknown shader");
  d = good;
  d.constants = {};
  EXPECT_EQ(&ctx().pipeline(d), &ctx().pipeline(good)) << "pipelines are cached";
}

TEST_F(RuntimeTest, BarriersOnlyWhereAHazardExists) {
  const uint32_t n = 1000;
  gpu::Buffer a = upload(random_vector(n, 1)), b = upload(random_vector(n, 2));
  gpu::Buffer c = ctx().create_buffer(n * 4, "c"), d = ctx().create_buffer(n * 4, "d");
  gpu::Buffer e = ctx().create_buffer(n * 4, "e");
  gpu::Stream s(ctx());
  nn::add(s, {&a}, {&b}, {&c}, n, DType::F32);  // reads a, b
  nn::add(s, {&a}, {&b}, {&d}, n, DType::F32);  // independent: no barrier
  EXPECT_EQ(s.barriers_recorded(), 0u);
  nn::add(s, {&c}, {&d}, {&e}, n, DType::F32);  // reads c and d: RAW
  EXPECT_EQ(s.barriers_recorded(), 1u);
  nn::add(s, {&a}, {&b}, {&c}, n, DType::F32);  // overwrites c, just read: WAR
  EXPECT_EQ(s.barriers_recorded(), 2u);
  s.submit();
  const auto ha = download(a, n), hb = download(b, n);
  const auto sum = cpu_reference::add(ha, hb, false);
  EXPECT_EQ(max_abs_error(download(e, n), cpu_reference::add(sum, sum, false)), 0.0);
}

TEST(Runtime, LongStreamsAreSplitIntoBoundedSubmits) {
  gpu::ContextOptions o;
  o.validation = true;
  o.sync_validation = true;
  o.max_dispatches_per_submit = 4;
  gpu::Context ctx(o);
  const uint32_t n = 257;
  const auto one = std::vector<float>(n, 1.0f);
  gpu::Buffer ones = nn::upload_floats(ctx, one, DType::F32, "ones");
  gpu::Buffer acc = nn::upload_floats(ctx, std::vector<float>(n, 0.0f), DType::F32, "acc");
  gpu::Buffer tmp = ctx.create_buffer(n * 4, "tmp");
  gpu::Stream s(ctx);
  for (int i = 0; i < 10; ++i) {  // acc += 1 twice per round, through tmp: a chain of 20 dependent dispatches
    nn::add(s, {&acc}, {&ones}, {&tmp}, n, DType::F32);
    nn::add(s, {&tmp}, {&ones}, {&acc}, n, DType::F32);
  }
  s.submit();
  EXPECT_EQ(s.submits(), 5u);  // 20 dispatches, 4 per submit
  EXPECT_EQ(max_abs_error(nn::download_floats(ctx, acc, n, DType::F32), std::vector<float>(n, 20.0f)), 0.0);
  EXPECT_EQ(ctx.validation_message_count(), 0u);
}

TEST_F(RuntimeTest, LargeDispatchesAreFoldedInto2D) {
  const uint64_t max_x = ctx().info().max_workgroup_count[0];
  const auto g = gpu::fold_groups(max_x * 3 + 1, ctx());
  EXPECT_EQ(g.x, max_x);
  EXPECT_EQ(g.y, 4u);
  EXPECT_EQ(gpu::fold_groups(17, ctx()).y, 1u);
  // A real dispatch beyond the 1D limit: every element is computed, none twice.
  if (max_x > 70000) GTEST_SKIP() << "device allows " << max_x << " groups in x; the fold is not exercised";
  const uint32_t n = uint32_t(max_x * 128 + 77);
  const auto a = random_vector(n, 5), b = random_vector(n, 6);
  gpu::Buffer ga = upload(a), gb = upload(b), gc = ctx().create_buffer(size_t(n) * 4, "c");
  gpu::Stream s(ctx());
  nn::add(s, {&ga}, {&gb}, {&gc}, n, DType::F32);
  s.submit();
  EXPECT_EQ(max_abs_error(download(gc, n), cpu_reference::add(a, b, false)), 0.0);
}

TEST(Runtime, StagingPathMatchesDirectMapping) {
  gpu::ContextOptions o;
  o.validation = true;
  o.sync_validation = true;
  o.force_staging = true;  // the discrete-GPU path, on any device
  gpu::Context ctx(o);
  const uint32_t n = 4099;
  const auto a = random_vector(n, 7), b = random_vector(n, 8);
  gpu::Buffer ga = nn::upload_floats(ctx, a, DType::F32, "a"), gb = nn::upload_floats(ctx, b, DType::F32, "b");
  gpu::Buffer gc = ctx.create_buffer(n * 4, "c");
  gpu::Stream s(ctx);
  nn::add(s, {&ga}, {&gb}, {&gc}, n, DType::F32);
  s.submit();
  EXPECT_EQ(max_abs_error(nn::download_floats(ctx, gc, n, DType::F32), cpu_reference::add(a, b, false)), 0.0);
  // Partial transfers at an offset.
  std::vector<float> part(10, 42.0f), back(10);
  ctx.upload(gc, part.data(), 40, 400);
  ctx.download(gc, back.data(), 40, 400);
  EXPECT_EQ(back, part);
  EXPECT_EQ(ctx.validation_message_count(), 0u);
}

TEST_F(RuntimeTest, TransfersOutsideTheBufferAreRejected) {
  gpu::Buffer b = ctx().create_buffer(64, "tiny");
  std::vector<uint8_t> v(65);
  EXPECT_THROW(ctx().upload(b, v.data(), 65), Error);
  EXPECT_THROW(ctx().download(b, v.data(), 8, 60), Error);
}

TEST(Runtime, ProfilerRecordsKernelTimes) {
  gpu::ContextOptions o;
  o.profile = true;
  o.validation = true;
  gpu::Context ctx(o);
  if (!ctx.info().timestamps) GTEST_SKIP() << "no timestamps on this device";
  const uint32_t n = 100000;
  gpu::Buffer a = nn::upload_floats(ctx, random_vector(n, 1), DType::F32, "a");
  gpu::Buffer c = ctx.create_buffer(n * 4, "c");
  gpu::Stream s(ctx);
  nn::add(s, {&a}, {&a}, {&c}, n, DType::F32);
  nn::add(s, {&c}, {&a}, {&c}, n, DType::F32);
  s.submit();
  const auto& entries = ctx.profiler().entries();
  // n % 4 == 0: the quad variant.
  ASSERT_EQ(entries.count("add_q4_f32"), 1u);
  EXPECT_EQ(entries.at("add_q4_f32").count, 2u);
  EXPECT_GT(entries.at("add_q4_f32").total_ms, 0.0);
  // The roofline counts: n additions a call; 3 x n floats bound (two reads and a write).
  EXPECT_EQ(entries.at("add_q4_f32").flops, 2.0 * n);
  EXPECT_EQ(entries.at("add_q4_f32").bytes, 2.0 * 3 * 4 * n);
  // The pipeline's first dispatch is kept by its key (--profile's list of pipelines): the first
  // of the two calls above, so at most their total; a pipeline never dispatched has none.
  const std::vector<const gpu::Pipeline*> created = ctx.pipelines().created();
  ASSERT_EQ(created.size(), 1u);
  const double first = ctx.profiler().first_dispatch_ms(created[0]->key);
  EXPECT_EQ(first, entries.at("add_q4_f32").first_ms);
  EXPECT_GT(first, 0.0);
  EXPECT_LE(first, entries.at("add_q4_f32").total_ms);
  EXPECT_EQ(ctx.profiler().first_dispatch_total_ms(), first);  // the only pipeline
  EXPECT_LT(ctx.profiler().first_dispatch_ms("never,1,1,1;"), 0.0);
  EXPECT_EQ(ctx.validation_message_count(), 0u);
}

// --profile's roofline columns from the shapes: a GEMM's 2mnk FLOPs and its operands' bytes, and a
// gather's bytes counted from the rows it copies, not from the chunk it binds.
TEST(Runtime, ProfilerCountsFlopsAndBytesFromTheShapes) {
  gpu::ContextOptions o;
  o.profile = true;
  o.validation = true;
  gpu::Context ctx(o);
  if (!ctx.info().timestamps) GTEST_SKIP() << "no timestamps on this device";
  const uint32_t m = 37, n = 24, k = 19;
  gpu::Buffer a = nn::upload_floats(ctx, random_vector(m * k, 2), DType::F32, "a");
  gpu::Buffer b = nn::upload_floats(ctx, random_vector(k * n, 3), DType::F32, "b");
  gpu::Buffer c = ctx.create_buffer(m * n * 4, "c");
  nn::GemmArgs g;
  g.m = m;
  g.n = n;
  g.k = k;
  g.a = {&a};
  g.b = {&b};
  g.c = {&c};
  gpu::Stream s(ctx);
  nn::gemm(s, g);
  s.submit();
  ASSERT_EQ(ctx.profiler().entries().size(), 1u);
  const gpu::Profiler::Entry& e = ctx.profiler().entries().begin()->second;
  EXPECT_EQ(e.flops, 2.0 * m * n * k);
  // A and B (rounded up to whole quads where the shader reads quads), the bias binding, C.
  EXPECT_GE(e.bytes, 4.0 * (m * k + k * n + m * n));
  EXPECT_LE(e.bytes, 4.0 * (m * k + k * n + m * n) + 4096);
  std::ostringstream table;
  ctx.profiler().print(table);
  EXPECT_NE(table.str().find("GFLOP/s"), std::string::npos) << table.str();
  EXPECT_NE(table.str().find(ctx.profiler().entries().begin()->first), std::string::npos);
  EXPECT_EQ(ctx.validation_message_count(), 0u);
}

}  // namespace focustune::test

namespace focustune::test {

TEST_F(RuntimeTest, SynchronizationValidationIsActive) {
  // Two fills of one buffer with no barrier between them are a write-after-write hazard that only
  // synchronisation validation reports; Streams never record this, so record it by hand.
  gpu::Buffer b = ctx().create_buffer(256, "hazard");
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = ctx().command_pool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VkCommandBuffer cb = VK_NULL_HANDLE;
  ASSERT_EQ(vkAllocateCommandBuffers(ctx().device(), &ai, &cb), VK_SUCCESS);
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  vkBeginCommandBuffer(cb, &bi);
  vkCmdFillBuffer(cb, b.handle(), 0, 256, 1);
  vkCmdFillBuffer(cb, b.handle(), 0, 256, 2);
  vkEndCommandBuffer(cb);
  ctx().submit_and_wait(cb);
  vkFreeCommandBuffers(ctx().device(), ctx().command_pool(), 1, &cb);
  const auto messages = ctx().validation_messages();
  ASSERT_FALSE(messages.empty()) << "synchronisation validation did not report a WAW hazard";
  EXPECT_NE(messages.front().find("SYNC-HAZARD-WRITE-AFTER-WRITE"), std::string::npos) << messages.front();
  ctx().clear_validation_messages();
}

}  // namespace focustune::test
