// The persistent pipeline cache (gpu/pipeline_cache_file.h): the file's own checks on hand-made
// files (no driver involved), a cache written by one context and loaded by the next with the
// same results and no validation message, and the CLI's default folder under $XDG_CACHE_HOME.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "common/numeric.h"
#include "cpu_reference/elementwise.h"
#include "gpu/context.h"
#include "gpu/pipeline_cache_file.h"
#include "gpu/stream.h"
#include "nn/ops/elementwise.h"
#include "nn/tensor_io.h"
#include "test_files.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& tag) {
  const fs::path d = temp_path("pipeline_cache_" + tag);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

gpu::DeviceInfo fake_device() {
  gpu::DeviceInfo info;
  info.vendor_id = 0x10de;
  info.device_id = 0x2330;
  info.driver_version = 7;
  for (uint32_t i = 0; i < VK_UUID_SIZE; ++i) info.pipeline_cache_uuid[i] = uint8_t(i * 17 + 3);
  return info;
}

// Driver data as Vulkan lays it out: VkPipelineCacheHeaderVersionOne, then the driver's bytes.
std::vector<uint8_t> driver_data(const gpu::DeviceInfo& info, size_t payload) {
  std::vector<uint8_t> d(16 + VK_UUID_SIZE);
  const uint32_t header[4] = {uint32_t(d.size()), VK_PIPELINE_CACHE_HEADER_VERSION_ONE, info.vendor_id, info.device_id};
  std::memcpy(d.data(), header, sizeof header);
  std::memcpy(d.data() + 16, info.pipeline_cache_uuid, VK_UUID_SIZE);
  for (size_t i = 0; i < payload; ++i) d.push_back(uint8_t(i * 31 + 7));
  return d;
}

std::vector<uint8_t> read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void write_all(const fs::path& p, const std::vector<uint8_t>& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(PipelineCacheFile, RoundTripAndEveryRejection) {
  const fs::path dir = fresh_dir("file") / "sub";  // the folder is created by the write
  const gpu::DeviceInfo info = fake_device();
  const std::string path = gpu::pipeline_cache_path(dir.string(), info);
  EXPECT_EQ(fs::path(path).parent_path(), dir);
  EXPECT_TRUE(contains(fs::path(path).filename().string(), "pipelines-"));
  EXPECT_TRUE(contains(gpu::read_pipeline_cache_file(path, info).status, "none yet"));

  const std::vector<uint8_t> data = driver_data(info, 1000);
  gpu::write_pipeline_cache_file(path, data);
  const gpu::LoadedPipelineCache back = gpu::read_pipeline_cache_file(path, info);
  EXPECT_EQ(back.data, data);
  EXPECT_EQ(back.status, "loaded " + std::to_string(data.size()) + " bytes from " + path);

  // The key: another driver version, UUID or feature set is another file; the same info the same.
  gpu::DeviceInfo other = info;
  EXPECT_EQ(gpu::pipeline_cache_path(dir.string(), other), path);
  other.driver_version = 8;
  EXPECT_NE(gpu::pipeline_cache_path(dir.string(), other), path);
  other = info;
  other.pipeline_cache_uuid[5] ^= 1;
  EXPECT_NE(gpu::pipeline_cache_path(dir.string(), other), path);
  other = info;
  other.storage_16bit = !other.storage_16bit;
  EXPECT_NE(gpu::pipeline_cache_path(dir.string(), other), path);

  // The same file read for another device or driver build (a copied cache folder) is refused.
  other = info;
  other.device_id = 1;
  EXPECT_TRUE(contains(gpu::read_pipeline_cache_file(path, other).status, "made for another device"));
  EXPECT_TRUE(gpu::read_pipeline_cache_file(path, other).data.empty());
  other = info;
  other.pipeline_cache_uuid[0] ^= 0xff;
  EXPECT_TRUE(contains(gpu::read_pipeline_cache_file(path, other).status, "made by another driver build"));

  // Damage: one flipped byte, a truncation, another file altogether.
  const std::vector<uint8_t> good = read_all(path);
  std::vector<uint8_t> bad = good;
  bad[bad.size() - 10] ^= 0x40;
  write_all(path, bad);
  EXPECT_TRUE(contains(gpu::read_pipeline_cache_file(path, info).status, "checksum mismatch"));
  bad.assign(good.begin(), good.end() - 100);
  write_all(path, bad);
  const gpu::LoadedPipelineCache truncated = gpu::read_pipeline_cache_file(path, info);
  EXPECT_TRUE(contains(truncated.status, "truncated (" + std::to_string(data.size() - 100) + " of " +
                                             std::to_string(data.size()) + " bytes)")) << truncated.status;
  EXPECT_TRUE(truncated.data.empty());
  write_all(path, {'P', 'K', 3, 4, 0, 0, 0, 0});
  EXPECT_TRUE(contains(gpu::read_pipeline_cache_file(path, info).status, "not a focustune pipeline cache"));
  // Data whose Vulkan header is not one: refused before it reaches a driver.
  std::vector<uint8_t> headerless(40, 0);
  gpu::write_pipeline_cache_file(path, headerless);
  EXPECT_TRUE(contains(gpu::read_pipeline_cache_file(path, info).status, "Vulkan header"));
  fs::remove_all(dir.parent_path());
}

// Two contexts one after the other on the real device, as two runs of the command are.
TEST(PipelineCache, WrittenByOneContextAndLoadedByTheNext) {
  const fs::path dir = fresh_dir("contexts");
  gpu::ContextOptions o;
  o.validation = true;
  o.sync_validation = true;
  o.pipeline_cache_dir = dir.string();
  const uint32_t n = 1000;
  const std::vector<float> a = random_vector(n, 1), b = random_vector(n, 2);
  const std::vector<float> expected = cpu_reference::add(a, b, true);
  std::string path;
  for (int run = 0; run < 2; ++run) {
    gpu::Context ctx(o);
    path = gpu::pipeline_cache_path(dir.string(), ctx.info());
    const std::string& status = ctx.pipelines().persist_status();
    EXPECT_TRUE(contains(status, run == 0 ? "none yet" : "loaded ")) << status;
    gpu::Buffer ga = nn::upload_floats(ctx, a, nn::DType::F32, "a"), gb = nn::upload_floats(ctx, b, nn::DType::F32, "b");
    gpu::Buffer gc = ctx.create_buffer(n * 4, "c");
    gpu::Stream s(ctx);
    nn::add(s, {&ga}, {&gb}, {&gc}, n, nn::DType::F32, true);
    s.submit();
    EXPECT_EQ(max_abs_error(nn::download_floats(ctx, gc, n, nn::DType::F32), expected), 0.0) << "run " << run;
    EXPECT_GE(ctx.pipelines().size(), 1u);
    const auto messages = ctx.validation_messages();
    EXPECT_TRUE(messages.empty()) << messages.front();
    ctx.pipelines().save();
    ASSERT_TRUE(fs::exists(path)) << path;
    // The driver's data, behind our 24-byte header, starts with Vulkan's 32-byte one at least.
    EXPECT_GE(fs::file_size(path), 24u + 32u);
  }
  // A damaged file is ignored (the run compiles afresh) and replaced by a good one.
  std::vector<uint8_t> bytes = read_all(path);
  bytes[bytes.size() / 2] ^= 0x5a;
  write_all(path, bytes);
  {
    gpu::Context ctx(o);
    EXPECT_TRUE(contains(ctx.pipelines().persist_status(), "checksum mismatch")) << ctx.pipelines().persist_status();
    gpu::Buffer ga = nn::upload_floats(ctx, a, nn::DType::F32, "a"), gb = nn::upload_floats(ctx, b, nn::DType::F32, "b");
    gpu::Buffer gc = ctx.create_buffer(n * 4, "c");
    gpu::Stream s(ctx);
    nn::add(s, {&ga}, {&gb}, {&gc}, n, nn::DType::F32, true);
    s.submit();
    EXPECT_EQ(max_abs_error(nn::download_floats(ctx, gc, n, nn::DType::F32), expected), 0.0);
  }  // saved at destruction
  gpu::ContextOptions again = o;
  gpu::Context ctx(again);
  EXPECT_TRUE(contains(ctx.pipelines().persist_status(), "loaded ")) << ctx.pipelines().persist_status();
  fs::remove_all(dir);
}

// The command keeps its cache under $XDG_CACHE_HOME/focustune unless told otherwise, and says so
// in --profile.
TEST(PipelineCache, TheCommandUsesTheXdgCacheFolder) {
  const fs::path dir = fresh_dir("xdg");
  const std::string env = "env -u FOCUSTUNE_PIPELINE_CACHE XDG_CACHE_HOME='" + dir.string() + "'";
  const CliRun first = run_cli("--profile selfcheck", env);
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_TRUE(contains(first.output, "pipeline cache: none yet at " + (dir / "focustune").string())) << first.output;
  size_t files = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(dir / "focustune"))
    files += contains(e.path().filename().string(), "pipelines-");
  EXPECT_EQ(files, 1u);
  const CliRun second = run_cli("--profile selfcheck", env);
  ASSERT_EQ(second.code, 0) << second.output;
  EXPECT_TRUE(contains(second.output, "pipeline cache: loaded ")) << second.output;
  const CliRun off = run_cli("--profile selfcheck", "FOCUSTUNE_PIPELINE_CACHE=off XDG_CACHE_HOME='" + dir.string() + "'");
  ASSERT_EQ(off.code, 0) << off.output;
  EXPECT_FALSE(contains(off.output, "pipeline cache:")) << off.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace focustune::test
