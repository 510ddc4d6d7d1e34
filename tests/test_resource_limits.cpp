// Resource limits (issue 8): a memory limit the allocator enforces, the training buffer's budget
// (its error says what fits; --fit-buffer uses exactly that, and what it plans really allocates
// under the limit), device features treated as absent, and an injected device loss.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include "cli_runner.h"
#include "common/byte_size.h"
#include "common/error.h"
#include "common/numeric.h"
#include "cpu_reference/conv2d.h"
#include "gpu/context.h"
#include "gpu/stream.h"
#include "head/head_spec.h"
#include "mapping/buffer_budget.h"
#include "mapping/training_buffer.h"
#include "nn/ops/conv2d.h"
#include "nn/ops/gemm.h"
#include "nn/ops/launch.h"
#include "nn/tensor_io.h"
#include "shared_data.h"
#include "synthetic_scene.h"
#include "test_files.h"
#include "train/head_trainer.h"

namespace focustune::test {
namespace {

gpu::ContextOptions validated(uint64_t memory_limit = 0) {
  gpu::ContextOptions o;
  o.sync_validation = true;
  o.memory_limit = memory_limit;
  return o;
}

template <typename F>
Error error_from(F&& body) {
  try {
    body();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error thrown";
  return Error(ErrorCode::Internal, "");
}

TEST(ByteSize, ParsesWhatPeopleWrite) {
  EXPECT_EQ(parse_byte_size("1048576", "x"), 1048576u);
  EXPECT_EQ(parse_byte_size("512M", "x"), 512ull << 20);
  EXPECT_EQ(parse_byte_size("512MB", "x"), 512ull << 20);
  EXPECT_EQ(parse_byte_size("2g", "x"), 2ull << 30);
  EXPECT_EQ(parse_byte_size("1.5GiB", "x"), 3ull << 29);
  EXPECT_EQ(parse_byte_size("64k", "x"), 65536u);
  for (const char* bad : {"", "0", "-5M", "12Q", "M", "nan", "1e30T"}) {
    const Error e = error_from([&] { parse_byte_size(bad, "--memory-limit"); });
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument) << bad;
    EXPECT_NE(std::string(e.what()).find("--memory-limit: '" + std::string(bad) + "' is not a size"), std::string::npos)
        << e.what();
  }
}

TEST(MemoryLimit, AllocationsBeyondItAreNamedErrorsAndFreedMemoryCounts) {
  gpu::Context ctx(validated(16ull << 20));
  EXPECT_EQ(ctx.usable_memory(), 16ull << 20);
  gpu::Buffer ten = ctx.create_buffer(10ull << 20, "ten");
  const Error e = error_from([&] { ctx.create_buffer(8ull << 20, "eight"); });
  EXPECT_EQ(e.code(), ErrorCode::OutOfMemory);
  EXPECT_NE(std::string(e.what()).find("buffer 'eight': could not allocate 8.0 MiB of GPU memory: 10.0 MiB of the "
                                       "memory limit of 16.0 MiB are in use"),
            std::string::npos)
      << e.what();
  ten.reset();
  gpu::Buffer eight = ctx.create_buffer(8ull << 20, "eight");
  EXPECT_TRUE(eight.valid());
  // Small buffers share blocks sized to the limit, not 128 MiB ones that would not fit at all.
  std::vector<gpu::Buffer> small;
  for (int i = 0; i < 12; ++i) small.push_back(ctx.create_buffer(256 << 10, "small"));
  EXPECT_LE(ctx.memory().stats().reserved_bytes, 16ull << 20);
  EXPECT_EQ(ctx.validation_message_count(), 0u);
}

// The peaks `map --json` reports (peak_device_bytes): the most reserved and handed out at any
// time, which freeing does not lower.
TEST(MemoryLimit, PeaksOutliveTheBuffersThatMadeThem) {
  gpu::Context ctx(validated(64ull << 20));
  const gpu::MemoryStats before = ctx.memory().stats();
  {
    gpu::Buffer a = ctx.create_buffer(20ull << 20, "a");
    gpu::Buffer b = ctx.create_buffer(12ull << 20, "b");
    const gpu::MemoryStats during = ctx.memory().stats();
    EXPECT_GE(during.used_bytes, before.used_bytes + (32ull << 20));
    EXPECT_EQ(during.peak_used_bytes, during.used_bytes);
    EXPECT_EQ(during.peak_reserved_bytes, during.reserved_bytes);
  }
  const gpu::MemoryStats after = ctx.memory().stats();
  EXPECT_EQ(after.used_bytes, before.used_bytes);
  EXPECT_GE(after.peak_used_bytes, before.used_bytes + (32ull << 20));
  EXPECT_GE(after.peak_reserved_bytes, after.peak_used_bytes);
  EXPECT_LE(after.peak_reserved_bytes, 64ull << 20) << "within the limit";
  gpu::Buffer c = ctx.create_buffer(1ull << 20, "c");
  EXPECT_EQ(ctx.memory().stats().peak_used_bytes, after.peak_used_bytes) << "a smaller use leaves the peak";
}

// 64-d fp16 features, batch 1024, a 128-wide head: the CI budget's shapes.
mapping::BufferBudgetRequest ci_shapes(uint64_t instances, bool allow_fewer) {
  mapping::BufferBudgetRequest r;
  r.instances = instances;
  r.channels = 64;
  r.feature_type = nn::DType::F16;
  r.training.batch = 1024;
  r.training.head_width = 128;
  r.allow_fewer = allow_fewer;
  return r;
}

TEST(BufferBudget, TooLargeSaysWhatFitsAndWhatFitsReallyAllocates) {
  const uint64_t limit = 160ull << 20;
  gpu::Context ctx(validated(limit));
  const Error e = error_from([&] { mapping::plan_training_buffers(ctx, ci_shapes(8000000, false)); });
  EXPECT_EQ(e.code(), ErrorCode::OutOfMemory);
  const std::string msg = e.what();
  // 8M instances of 64 fp16 values, an fp32 pixel pair and a visit index: 140 bytes each.
  EXPECT_NE(msg.find("the training buffer of 8000000 instances needs 1.04 GiB of GPU memory (140 bytes per instance)"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("0.16 GiB memory limit"), std::string::npos) << msg;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(msg, m, std::regex("pass --buffer ([0-9]+) or fewer, or --fit-buffer"))) << msg;
  const uint64_t fit = std::stoull(m[1]);
  // Most of the limit goes to the buffer: the working set kept for a 1024 x 128 batch is tens of MiB.
  EXPECT_LT(fit * 140, limit);
  EXPECT_GT(fit * 140, limit - (64ull << 20)) << fit;

  const mapping::BufferBudget asked = mapping::plan_training_buffers(ctx, ci_shapes(fit, false));
  EXPECT_EQ(asked.instances, fit);
  EXPECT_FALSE(asked.reduced);
  const mapping::BufferBudget fitted = mapping::plan_training_buffers(ctx, ci_shapes(8000000, true));
  EXPECT_EQ(fitted.instances, fit);
  EXPECT_TRUE(fitted.reduced);

  // The plan is not optimistic: the buffer and the trainer for that batch allocate under the limit.
  mapping::TrainingBufferOptions bo;
  bo.capacity = fitted.instances;
  bo.channels = 64;
  bo.feature_type = ctx.info().storage_16bit ? nn::DType::F16 : nn::DType::F32;
  if (bo.feature_type != nn::DType::F16) GTEST_SKIP() << "device has no fp16 storage: the plan above assumed it";
  mapping::TrainingBuffer buffer(ctx, bo);
  head::HeadSpec spec;
  spec.in_channels = 64;
  spec.width = 128;
  train::HeadTrainerOptions to;
  to.max_batch = 1024;
  train::HeadTrainer trainer(ctx, head::init_head(spec, 1), to);
  EXPECT_LE(ctx.memory().stats().reserved_bytes, limit);
  EXPECT_EQ(ctx.validation_message_count(), 0u);
}

TEST(BufferBudget, NotEvenOneBatchIsAnErrorEvenWhenFewerAreAllowed) {
  gpu::Context ctx(validated(24ull << 20));
  const Error e = error_from([&] { mapping::plan_training_buffers(ctx, ci_shapes(1000000, true)); });
  EXPECT_EQ(e.code(), ErrorCode::OutOfMemory);
  EXPECT_NE(std::string(e.what()).find("not even one batch of 1024 instances fits"), std::string::npos) << e.what();
}

TEST(DisabledFeatures, AbsentStorage16RefusesFp16Buffers) {
  gpu::ContextOptions o = validated();
  o.disable_features = "storage16,float16";
  gpu::Context ctx(o);
  EXPECT_FALSE(ctx.info().storage_16bit);
  EXPECT_FALSE(ctx.info().float16_arithmetic);
  const Error e = error_from([&] { nn::require_dtype(ctx, nn::DType::F16, "training buffer"); });
  EXPECT_EQ(e.code(), ErrorCode::Unsupported);
  EXPECT_NE(std::string(e.what()).find("training buffer"), std::string::npos) << e.what();
  o.disable_features = "storage16,warp-drive";
  const Error unknown = error_from([&] { gpu::Context bad(o); });
  EXPECT_EQ(unknown.code(), ErrorCode::InvalidArgument);
  EXPECT_NE(std::string(unknown.what()).find("unknown feature 'warp-drive'"), std::string::npos) << unknown.what();
}

// Without texel buffers the kernels that read them step aside: the GEMM takes its shared tiles,
// a narrow convolution the GEMM convolution, and the result still matches the CPU reference.
TEST(DisabledFeatures, WithoutTexelBuffersTheStorageBufferKernelsRun) {
  gpu::ContextOptions o = validated();
  o.disable_features = "texels";
  gpu::Context ctx(o);
  EXPECT_FALSE(ctx.info().uniform_texel_floats);
  nn::GemmArgs g;
  g.m = g.n = g.k = 256;
  EXPECT_FALSE(nn::gemm_subgroup_applies(ctx, g));
  EXPECT_EQ(nn::gemm_default_tiling(ctx, g).kernel, nn::GemmKernel::SharedTiles);

  const cpu_reference::Conv2dShape shape{1, 8, 24, 20, 16, 3, 3, 1, 1, 1, 1};
  const auto x = random_vector(8 * 24 * 20, 3), w = random_vector(16 * 8 * 9, 4, -0.1f, 0.1f), b = random_vector(16, 5);
  const auto want = cpu_reference::conv2d(shape, x, w, b, true);
  gpu::Buffer gx = nn::upload_floats(ctx, x, nn::DType::F32, "x"), gw = nn::upload_floats(ctx, w, nn::DType::F32, "w");
  gpu::Buffer gb = nn::upload_floats(ctx, b, nn::DType::F32, "b");
  gpu::Buffer gy = ctx.create_buffer(want.size() * 4, "y");
  nn::Conv2dArgs a;
  a.in_channels = 8;
  a.height = 24;
  a.width = 20;
  a.out_channels = 16;
  a.relu = true;
  a.input = {&gx};
  a.weights = {&gw};
  a.bias = {&gb};
  a.output = {&gy};
  EXPECT_EQ(nn::conv2d_default_tiling(ctx, a).kernel, nn::Conv2dKernel::Gemm) << "16 channels go direct with texels";
  gpu::Stream s(ctx);
  nn::conv2d(s, a);
  s.submit();
  EXPECT_LE(max_relative_error(nn::download_floats(ctx, gy, want.size(), nn::DType::F32), want), 1e-5);

  nn::Conv2dTiling direct;
  direct.kernel = nn::Conv2dKernel::Direct;
  const Error e = error_from([&] { nn::conv2d(s, a, &direct); });
  EXPECT_EQ(e.code(), ErrorCode::Unsupported);
  EXPECT_NE(std::string(e.what()).find("texel views"), std::string::npos) << e.what();
  EXPECT_EQ(ctx.validation_message_count(), 0u);
}

TEST(DeviceLost, AnInjectedLossIsADeviceLostErrorAndTheContextStillCloses) {
  gpu::ContextOptions o = validated();
  o.inject_device_lost_at_submit = 3;
  gpu::Context ctx(o);
  gpu::Buffer a = ctx.create_buffer(1024, "a"), b = ctx.create_buffer(1024, "b");
  for (int i = 1; i <= 2; ++i) {
    gpu::Stream s(ctx);
    s.fill({&a, 0, 1024}, uint32_t(i));
    s.copy({&a, 0, 1024}, {&b, 0, 1024});
    s.submit();
  }
  gpu::Stream s(ctx);
  s.fill({&a, 0, 1024}, 7u);
  const Error e = error_from([&] { s.submit(); });
  EXPECT_EQ(e.code(), ErrorCode::DeviceLost);
  EXPECT_NE(std::string(e.what()).find("the GPU was lost"), std::string::npos) << e.what();
}

// The same limits through `focustune map` on a small synthetic scene: the command says what fits
// and --fit-buffer uses it, a lost device leaves no map behind, and a device without 16-bit
// storage maps through the fp32 paths with the validation layer silent.
class ResourceLimitsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new SyntheticScene(write_synthetic_scene(temp_path("limits_scene"), tiny_scene_options()));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(scene_->root);
    delete scene_;
  }
  void SetUp() override {
    if (shared_path("weights/xfeat/xfeat.onnx").empty())
      GTEST_SKIP() << "SHARED DATA MISSING: weights/xfeat/xfeat.onnx under " << shared_root();
  }
  static CliRun map(const std::string& out, const std::string& args, const std::string& env = "") {
    return run_cli("-q map " + scene_->train() + " " + out + " --sfm " + scene_->sfm() +
                       " --height 48 --epochs 1 --batch 256 --head-width 16 " + args,
                   "FOCUSTUNE_VALIDATION=sync " + env);
  }
  static SyntheticScene* scene_;
};

SyntheticScene* ResourceLimitsCli::scene_ = nullptr;

TEST_F(ResourceLimitsCli, TooLargeABufferSaysWhatFitsAndFitBufferUsesIt) {
  const std::string out = temp_path("limits_fit.map"), json = temp_path("limits_fit.json");
  CliRun r = map(out, "--buffer 1000000", "FOCUSTUNE_MEMORY_LIMIT=48M");
  EXPECT_EQ(r.code, 5) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("pass --buffer ([0-9]+) or fewer"))) << r.output;
  const uint64_t fit = std::stoull(m[1]);
  EXPECT_FALSE(std::filesystem::exists(out));
  r = map(out, "--buffer 1000000 --fit-buffer --json " + json, "FOCUSTUNE_MEMORY_LIMIT=48M");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("--fit-buffer: " + std::to_string(fit) + " instances per head instead of 1000000"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("[vulkan"), std::string::npos) << r.output;
  const std::string stats = read_bytes(json);
  EXPECT_NE(stats.find("\"buffer_capacity\": " + std::to_string(fit)), std::string::npos) << stats;
  // The global flag is the same limit.
  r = run_cli("--memory-limit 48M -q map " + scene_->train() + " " + out + " --sfm " + scene_->sfm() +
              " --height 48 --batch 256 --head-width 16 --buffer 1000000");
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_NE(r.output.find("pass --buffer " + std::to_string(fit) + " "), std::string::npos) << r.output;
  std::filesystem::remove(out);
  std::filesystem::remove(json);
}

TEST_F(ResourceLimitsCli, ALostDeviceIsExitFiveAndLeavesNoMap) {
  const std::string out = temp_path("limits_lost.map");
  const CliRun r = map(out, "--buffer 20000", "FOCUSTUNE_INJECT_DEVICE_LOST=12");
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_NE(r.output.find("the GPU was lost"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  const std::filesystem::path dir = std::filesystem::path(out).parent_path();
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find("limits_lost.map"), std::string::npos) << "left behind: " << e.path();
}

TEST_F(ResourceLimitsCli, WithoutSixteenBitStorageMappingRunsInFp32AndFp16IsRefused) {
  const std::string out = temp_path("limits_fp32.map");
  CliRun r = map(out, "--buffer 5000", "FOCUSTUNE_DISABLE_FEATURES=storage16,float16");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("[vulkan"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(out));
  r = run_cli("features " + scene_->test() + "/rgb/frame-000000.color.png -o " + temp_path("limits.npy") +
                  " --height 48 --precision fp16",
              "FOCUSTUNE_DISABLE_FEATURES=storage16");
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("16-bit storage"), std::string::npos) << r.output;
  std::filesystem::remove(out);
}

}  // namespace
}  // namespace focustune::test
