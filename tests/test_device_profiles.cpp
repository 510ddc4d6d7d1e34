// Device profiles (gpu/device_profile.h): the shipped profiles parse and name their source, the
// effective value of each limit is the stricter of profile and device, the host refuses kernels
// beyond what a profile allows (the validation layer checks only the real device), every shader
// fits the Android Baseline 2022 descriptor limits, and a tiny scene maps and localizes under
// every shipped profile.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <Eigen/Dense>

#include "cli_runner.h"
#include "common/error.h"
#include "gpu/device_profile.h"
#include "gpu/shader_registry.h"
#include "gpu/spirv_reflect.h"
#include "gpu_test.h"
#include "common/statistics.h"
#include "io/ace_dataset.h"
#include "io/image_file.h"
#include "localize/localizer.h"
#include "map/map_file.h"
#include "nn/ops/gemm.h"
#include "tiny_map.h"
#include "jobs/map_job.h"
#include "jobs/head_sources.h"

namespace focustune::test {

namespace fs = std::filesystem;

namespace {

std::string write_profile(const std::string& name, const std::string& json) {
  const std::string path = temp_path(name) + ".json";
  std::ofstream(path) << json;
  return path;
}

gpu::ContextOptions profiled(const std::string& profile) {
  gpu::ContextOptions o;
  o.validation = true;
  o.device_profile = profile;
  return o;
}

bool limited(const gpu::DeviceInfo& d, const std::string& name) {
  return std::find(d.limited_by_profile.begin(), d.limited_by_profile.end(), name) != d.limited_by_profile.end();
}

}  // namespace

TEST(DeviceProfiles, ShippedOnesParseAndNameTheirSource) {
  const std::vector<std::string> names = gpu::shipped_profile_names();
  for (const char* required : {"android-baseline-2022", "nvidia-desktop", "intel-integrated", "apple-moltenvk",
                               "mali-valhall", "adreno-7xx"})
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required << " is not shipped";
  for (const std::string& n : names) {
    const gpu::DeviceProfile p = gpu::load_device_profile(n);
    EXPECT_EQ(p.name, n);
    EXPECT_GT(p.source.size(), 20u) << n << " names no public source";
    EXPECT_TRUE(p.type.has_value()) << n;
    EXPECT_TRUE(p.limits.count("maxPerStageDescriptorStorageBuffers")) << n;
    EXPECT_TRUE(p.limits.count("maxComputeSharedMemorySize")) << n;
  }
  // The Android baseline as Khronos' VP_ANDROID_baseline_2022 states it.
  const gpu::DeviceProfile a = gpu::load_device_profile("android-baseline-2022");
  EXPECT_EQ(a.limits.at("maxPerStageDescriptorStorageBuffers"), 4u);
  EXPECT_EQ(a.limits.at("maxComputeSharedMemorySize"), 16384u);
  EXPECT_EQ(a.limits.at("maxComputeWorkGroupInvocations"), 128u);
  EXPECT_EQ(a.limits.at("maxTexelBufferElements"), 65536u);
  EXPECT_EQ(a.features.at("storageBuffer16BitAccess"), false);
}

TEST(DeviceProfiles, EachLimitIsTheStricterOfProfileAndDevice) {
  const gpu::DeviceInfo device = shared_context().info();
  ASSERT_TRUE(device.profile.empty()) << "run this test without FOCUSTUNE_DEVICE_PROFILE";
  const std::string json = R"({"name": "half-shared", "description": "test", "source": "this test",
    "deviceType": "VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU",
    "limits": {"maxComputeSharedMemorySize": )" + std::to_string(device.max_shared_memory / 2) +
                           R"(, "maxStorageBufferRange": )" + std::to_string(device.max_storage_buffer_range * 2) +
                           R"(, "minStorageBufferOffsetAlignment": )" +
                           std::to_string(device.min_storage_buffer_offset_alignment * 4) + R"(},
    "features": {"storageBuffer16BitAccess": true, "storageBuffer8BitAccess": false}})";
  const gpu::DeviceInfo d = gpu::apply_device_profile(device, gpu::parse_device_profile(json, "test.json"));
  EXPECT_EQ(d.profile, "half-shared");
  EXPECT_EQ(d.type, VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU);
  EXPECT_EQ(d.max_shared_memory, device.max_shared_memory / 2);
  EXPECT_TRUE(limited(d, "maxComputeSharedMemorySize"));
  EXPECT_EQ(d.max_storage_buffer_range, device.max_storage_buffer_range) << "a profile cannot raise a limit";
  EXPECT_FALSE(limited(d, "maxStorageBufferRange"));
  EXPECT_EQ(d.min_storage_buffer_offset_alignment, device.min_storage_buffer_offset_alignment * 4)
      << "an alignment's stricter value is the larger";
  EXPECT_EQ(d.storage_16bit, device.storage_16bit) << "a profile cannot add a feature";
  EXPECT_FALSE(d.storage_8bit);
  EXPECT_EQ(d.max_workgroup_invocations, device.max_workgroup_invocations) << "limits it leaves out stay the device's";
}

TEST(DeviceProfiles, BadProfilesNameTheFileAndTheProblem) {
  EXPECT_THROW(
      try { gpu::load_device_profile("no-such-profile"); } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
        EXPECT_NE(std::string(e.what()).find("android-baseline-2022"), std::string::npos) << e.what();
        throw;
      },
      Error);
  const std::string path = write_profile("bad_profile", R"({"name": "x", "source": "y",
    "limits": {"maxComputeSharedMemorySise": 16384}})");
  EXPECT_THROW(
      try { gpu::load_device_profile(path); } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::Format);
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("maxComputeSharedMemorySise"), std::string::npos) << e.what();
        throw;
      },
      Error);
  const std::string truncated = write_profile("truncated_profile", R"({"name": "x", "limits": {)");
  EXPECT_THROW(gpu::load_device_profile(truncated), Error);
  fs::remove(path);
  fs::remove(truncated);
}

// Every shader variant binds at most the Android Baseline 2022's descriptors per stage (4
// storage buffers, 16 sampled images, 44 resources): the lowest a profile we ship allows.
TEST(DeviceProfiles, EveryShaderFitsTheAndroidBaselineDescriptorLimits) {
  const gpu::DeviceProfile a = gpu::load_device_profile("android-baseline-2022");
  const uint64_t storage = a.limits.at("maxPerStageDescriptorStorageBuffers");
  const uint64_t sampled = a.limits.at("maxPerStageDescriptorSampledImages");
  const uint64_t resources = a.limits.at("maxPerStageResources");
  ASSERT_GT(gpu::embedded_shaders().size(), 30u);
  for (const gpu::EmbeddedShader& s : gpu::embedded_shaders()) {
    const gpu::ShaderInterface i = gpu::reflect_spirv(s.code, s.words, s.name);
    EXPECT_LE(i.storage_buffer_bindings.size(), storage) << s.name;
    EXPECT_LE(i.texel_buffer_bindings.size(), sampled) << s.name;
    EXPECT_LE(i.storage_buffer_bindings.size() + i.texel_buffer_bindings.size(), resources) << s.name;
  }
}

// A kernel beyond a profile's limits fails at pipeline creation with the limit's name, on any
// machine (limits below Vulkan's minimum here only to provoke the check).
TEST(DeviceProfiles, KernelsBeyondTheProfileFailNamingTheLimit) {
  const auto gemm_error = [](const std::string& limits) {
    const std::string path = write_profile("tight_profile", R"({"name": "tight", "source": "this test",
      "limits": {)" + limits + "}}");
    gpu::Context ctx(profiled(path));
    fs::remove(path);
    gpu::Buffer a = ctx.create_buffer(64 * 64 * 4, "a"), b = ctx.create_buffer(64 * 64 * 4, "b"),
                c = ctx.create_buffer(64 * 64 * 4, "c");
    nn::GemmArgs g;
    g.m = g.n = g.k = 64;
    g.a = {&a};
    g.b = {&b};
    g.c = {&c};
    nn::GemmTiling t;  // the shared-memory kernel: 3 storage buffers, 64 x 64 blocks
    t.block_m = t.block_n = 32;
    t.tile_m = t.tile_n = 4;
    try {
      gpu::Stream s(ctx);
      nn::gemm(s, g, &t);
      s.submit();
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::Unsupported) << e.what();
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string bindings = gemm_error(R"("maxPerStageDescriptorStorageBuffers": 2)");
  EXPECT_NE(bindings.find("maxPerStageDescriptorStorageBuffers"), std::string::npos) << bindings;
  EXPECT_NE(bindings.find("as profile 'tight'"), std::string::npos) << bindings;
  const std::string invocations = gemm_error(R"("maxComputeWorkGroupInvocations": 32)");
  EXPECT_NE(invocations.find("64 invocations"), std::string::npos) << invocations;
  const std::string shared = gemm_error(R"("maxComputeSharedMemorySize": 1024)");
  EXPECT_NE(shared.find("shared memory"), std::string::npos) << shared;
}

TEST(DeviceProfiles, DevicesPrintsEachShippedProfilesLimits) {
  for (const std::string& n : gpu::shipped_profile_names()) {
    const CliRun r = run_cli("--device-profile " + n + " devices");
    ASSERT_EQ(r.code, 0) << n << ": " << r.output;
    EXPECT_NE(r.output.find("as profile '" + n + "'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("(source: "), std::string::npos) << r.output;
    // The effective storage-buffer count: the profile's, or the device's where that is lower.
    const gpu::DeviceProfile p = gpu::load_device_profile(n);
    const uint64_t want = std::min<uint64_t>(p.limits.at("maxPerStageDescriptorStorageBuffers"),
                                             shared_context().info().max_per_stage_storage_buffers);
    const size_t at = r.output.find("maxPerStageDescriptorStorageBuffers");
    ASSERT_NE(at, std::string::npos) << r.output;
    EXPECT_EQ(std::stoull(r.output.substr(at + std::string("maxPerStageDescriptorStorageBuffers").size())), want) << n;
    EXPECT_NE(r.output.find("not emulated"), std::string::npos) << r.output;
  }
  const CliRun bad = run_cli("--device-profile no-such-profile devices");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("android-baseline-2022"), std::string::npos) << bad.output;
}

// Median reprojection error (px) of a map's scene coordinates on the first test view, with its
// true pose: how well the head learnt the scene, comparable between maps of the same scene.
double median_reprojection_px(gpu::Context& ctx, const std::string& map_path, const std::string& weights,
                              const std::string& test_split) {
  localize::HeadSource source = localize::head_source_from_map(map_path);
  jobs::choose_backbone_weights(source, "", [&] { return weights; });
  localize::Localizer localizer(ctx, source);
  const scene::Dataset test = io::read_ace_split(test_split);
  const image::RgbaImage img = io::load_image(test.frames.at(0).image_path);
  const localize::Localization l = localizer.localize(img, test.frames[0].intrinsics(img.width, img.height));
  const Eigen::Matrix4d world_to_camera = test.frames[0].camera_to_world.inverse();
  std::vector<double> errors;
  for (uint32_t c = 0; c < l.cells_x * l.cells_y; ++c) {
    const Eigen::Vector4d X(l.scene_coordinates[3 * c], l.scene_coordinates[3 * c + 1], l.scene_coordinates[3 * c + 2], 1);
    const Eigen::Vector4d x = world_to_camera * X;
    const double u = l.intrinsics.fx * x.x() / x.z() + l.intrinsics.cx, v = l.intrinsics.fy * x.y() / x.z() + l.intrinsics.cy;
    errors.push_back(x.z() > 0 ? std::hypot(u - (8.0 * (c % l.cells_x) + 4), v - (8.0 * (c / l.cells_x) + 4))
                               : std::numeric_limits<double>::infinity());
  }
  return median(errors);
}

// The tiny synthetic scene mapped under each shipped profile (its kernel choices, limits and
// features) with validation on: training must converge as on the plain device and the head must
// place the held-out view's cells about as well (fp32 features where a profile lacks fp16
// storage, other kernels where it is a GPU: the same seed, not the same bits).
TEST_F(TinyMapTest, MapsUnderEveryShippedProfileAsOnThePlainDevice) {
  ASSERT_TRUE(ctx().info().profile.empty()) << "run this test without FOCUSTUNE_DEVICE_PROFILE";
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  o.fill.buffer = 4000;
  o.sampling.samples_per_image = 128;
  o.training.epochs = 24;
  o.training.batch = 512;
  o.training.head_width = 32;
  const mapping::MapStats plain = jobs::map_scene(ctx(), o).mapping;
  const double plain_px = median_reprojection_px(ctx(), o.out, weights_, scene_.test());
  std::printf("[ profile ] %-24s loss %.3f -> %.3f, median reprojection %.1f px\n", "(none)", plain.first_loss,
              plain.final_loss, plain_px);
  ASSERT_LT(plain.final_loss, 0.8 * plain.first_loss);
  for (const std::string& n : gpu::shipped_profile_names()) {
    SCOPED_TRACE(n);
    gpu::Context pctx(profiled(n));
    o.out = scene_.root + "/tiny_" + n + ".map";
    const mapping::MapStats st = jobs::map_scene(pctx, o).mapping;
    const double px = median_reprojection_px(pctx, o.out, weights_, scene_.test());
    std::printf("[ profile ] %-24s loss %.3f -> %.3f, median reprojection %.1f px\n", n.c_str(), st.first_loss,
                st.final_loss, px);
    EXPECT_EQ(st.iterations, plain.iterations);
    EXPECT_NEAR(st.first_loss, plain.first_loss, 0.05 * plain.first_loss) << "the same initial head and samples";
    EXPECT_LT(st.final_loss, 1.25 * plain.final_loss);
    EXPECT_LT(px, 1.25 * plain_px + 2.0);
    const auto messages = pctx.validation_messages();
    EXPECT_TRUE(messages.empty()) << messages.size() << " validation messages; first: " << messages.front();
  }
}

}  // namespace focustune::test
