// The C API (include/focustune/focustune.h) as an embedder uses it: bad arguments give a status
// and a message, never a crash; the example program localizes a real photo; the installed package
// is found by an outside CMake project and by pkg-config.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "cli_runner.h"
#include "example_output.h"
#include "eval/metrics.h"
#include "focustune/focustune.h"
#include "io/ace_dataset.h"
#include "shared_data.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

class CApi : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("focustune_c_api_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CApi, BadArgumentsGiveStatusAndMessage) {
  EXPECT_EQ(ft_context_create(nullptr, 0, nullptr), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(ft_last_error()).find("out is NULL"), std::string::npos) << ft_last_error();
  ft_map* map = reinterpret_cast<ft_map*>(0x1);
  EXPECT_EQ(ft_map_load(nullptr, "x.map", &map), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(map, nullptr);  // outputs are cleared on failure

  ft_context* ctx = nullptr;
  ASSERT_EQ(ft_context_create(nullptr, 1, &ctx), FT_OK) << ft_last_error();
  EXPECT_STREQ(ft_last_error(), "");
  EXPECT_GT(std::string(ft_context_device_name(ctx)).size(), 0u);
  EXPECT_EQ(ft_map_load(ctx, nullptr, &map), FT_ERROR_INVALID_ARGUMENT);
  const std::string missing = (dir_ / "missing.map").string();
  EXPECT_EQ(ft_map_load(ctx, missing.c_str(), &map), FT_ERROR_IO);
  EXPECT_NE(std::string(ft_last_error()).find(missing), std::string::npos) << ft_last_error();
  // Not a map: a format error naming the file.
  const std::string junk = (dir_ / "junk.map").string();
  {
    FILE* f = std::fopen(junk.c_str(), "wb");
    std::fputs("definitely not a focustune map", f);
    std::fclose(f);
  }
  EXPECT_EQ(ft_map_load(ctx, junk.c_str(), &map), FT_ERROR_FORMAT);
  EXPECT_NE(std::string(ft_last_error()).find(junk), std::string::npos) << ft_last_error();
  ft_localizer* loc = nullptr;
  EXPECT_EQ(ft_localizer_create(ctx, nullptr, nullptr, &loc), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(ft_localizer_create(nullptr, nullptr, nullptr, &loc), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(ft_map_heads(nullptr), 0u);

  ft_pose pose;
  std::vector<uint8_t> px(64 * 48 * 3, 128);
  ft_image image{px.data(), 64, 48, 64 * 3, FT_PIXELS_RGB8};
  ft_intrinsics k{50, 50, 32, 24};
  EXPECT_EQ(ft_localize(nullptr, &image, &k, &pose), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(pose.success, 0);
  EXPECT_TRUE(std::isnan(pose.camera_to_world[0]));
  EXPECT_EQ(ft_localize(nullptr, &image, &k, nullptr), FT_ERROR_INVALID_ARGUMENT);
  ft_context_destroy(ctx);
  ft_context_destroy(nullptr);  // like free(NULL)
  ft_map_destroy(nullptr);
  ft_localizer_destroy(nullptr);
}

// A map of ACE's reference head (imported), then the example program on a redkitchen test photo
// handed over as raw pixels: the pose must match the ground truth.
TEST_F(CApi, ExampleLocalizesARedkitchenPhoto) {
  const std::string head = shared_path("reference/ace-xfeat-uniform/head.pt");
  const std::string weights = shared_path("weights/xfeat/xfeat.onnx");
  const std::string image = shared_path("data/7scenes_redkitchen/test/rgb/frame-000100.color.jpg");
  if (head.empty() || weights.empty() || image.empty())
    GTEST_SKIP() << "SHARED DATA MISSING: ACE reference head, XFeat weights or redkitchen test under " << shared_root();
  const std::string map = (dir_ / "ace.map").string();
  const CliRun imp = run_cli("import-ace " + head + " " + map + " --weights " + weights);
  ASSERT_EQ(imp.code, 0) << imp.output;

  // The bad-argument paths that need a real localizer.
  ft_context* ctx = nullptr;
  ft_map* m = nullptr;
  ft_localizer* loc = nullptr;
  ASSERT_EQ(ft_context_create(nullptr, 1, &ctx), FT_OK) << ft_last_error();
  ASSERT_EQ(ft_map_load(ctx, map.c_str(), &m), FT_OK) << ft_last_error();
  EXPECT_EQ(ft_map_heads(m), 1u);
  EXPECT_EQ(ft_map_image_height(m), 480u);
  // The runtime reads no weights file: the map's embedded copy is the only source.
  EXPECT_EQ(ft_localizer_create(ctx, m, weights.c_str(), &loc), FT_ERROR_UNSUPPORTED);
  EXPECT_NE(std::string(ft_last_error()).find("focustune embed " + map), std::string::npos) << ft_last_error();
  ASSERT_EQ(ft_localizer_create(ctx, m, nullptr, &loc), FT_OK) << ft_last_error();
  ft_map_destroy(m);
  // A map without the weights inside is refused with the command that embeds them.
  const std::string bare = (dir_ / "bare.map").string();
  ASSERT_EQ(run_cli("import-ace " + head + " " + bare + " --weights " + weights + " --embed-backbone off").code, 0);
  ft_map* bare_map = nullptr;
  ft_localizer* bare_loc = nullptr;
  ASSERT_EQ(ft_map_load(ctx, bare.c_str(), &bare_map), FT_OK) << ft_last_error();
  EXPECT_EQ(ft_localizer_create(ctx, bare_map, nullptr, &bare_loc), FT_ERROR_UNSUPPORTED);
  EXPECT_NE(std::string(ft_last_error()).find("has no embedded backbone weights; store them with `focustune embed " + bare),
            std::string::npos) << ft_last_error();
  EXPECT_EQ(bare_loc, nullptr);
  ft_map_destroy(bare_map);
  std::vector<uint8_t> px(64 * 48 * 4, 100);
  ft_pose pose;
  ft_intrinsics k{50, 50, 32, 24};
  ft_image bad{px.data(), 64, 48, 64 * 3, FT_PIXELS_RGBA8};  // stride shorter than a row
  EXPECT_EQ(ft_localize(loc, &bad, &k, &pose), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(ft_last_error()).find("stride"), std::string::npos) << ft_last_error();
  ft_image odd{px.data(), 64, 48, 64 * 4, static_cast<ft_pixel_format>(2)};
  EXPECT_EQ(ft_localize(loc, &odd, &k, &pose), FT_ERROR_INVALID_ARGUMENT);
  ft_image empty{px.data(), 0, 48, 64 * 4, FT_PIXELS_RGBA8};
  EXPECT_EQ(ft_localize(loc, &empty, &k, &pose), FT_ERROR_INVALID_ARGUMENT);
  ft_image ok{px.data(), 64, 48, 64 * 4, FT_PIXELS_RGBA8};
  ft_intrinsics nan_k{std::nan(""), 50, 32, 24};
  EXPECT_EQ(ft_localize(loc, &ok, &nan_k, &pose), FT_ERROR_INVALID_ARGUMENT);
  ft_image no_pixels{nullptr, 64, 48, 64 * 4, FT_PIXELS_RGBA8};
  EXPECT_EQ(ft_localize(loc, &no_pixels, &k, &pose), FT_ERROR_INVALID_ARGUMENT);
  // A flat grey image is valid input without structure: FT_OK and at most a handful of chance
  // inliers (the localized photo below gets thousands).
  EXPECT_EQ(ft_localize(loc, &ok, &k, &pose), FT_OK) << ft_last_error();
  EXPECT_LT(pose.inliers, 100u);
  ft_localizer_destroy(loc);
  ft_context_destroy(ctx);

  const std::string ppm = (dir_ / "query.ppm").string();
  ASSERT_TRUE(cv::imwrite(ppm, cv::imread(image, cv::IMREAD_COLOR)));
  const CliRun run = run_shell(std::string(FOCUSTUNE_EXAMPLE_PATH) + " " + map + " " + ppm + " 525 525 320 240");
  ASSERT_EQ(run.code, 0) << run.output;
  std::printf("%s", run.output.c_str());
  const std::optional<geometry::Pose> est = example_camera_to_world(run.output);
  ASSERT_TRUE(est) << run.output;
  const scene::Dataset test = io::read_ace_split(shared_root() + "/data/7scenes_redkitchen/test");
  const eval::PoseError err = eval::pose_error(*est, test.frames.at(0).camera_to_world);
  EXPECT_LT(err.translation_m, 0.10);
  EXPECT_LT(err.rotation_deg, 5.0);
}

// The library an app ships (README "Embedding"): it needs Vulkan and the C/C++ runtime and nothing
// else (no OpenCV, protobuf or libzip: those stay with the command), and it exports the C API
// alone, every function of the header among it.
TEST(CApiLibrary, NeedsOnlyVulkanAndTheStandardLibrariesAndExportsOnlyTheCApi) {
  const std::string lib = std::string(FOCUSTUNE_BINARY_DIR) + "/libfocustune.so";
  const std::vector<std::string> allowed = {"libvulkan.so.1", "libstdc++.so.6", "libm.so.6", "libgcc_s.so.1",
                                            "libc.so.6",      "ld-linux",       "linux-vdso.so.1"};
  const auto is_allowed = [&](const std::string& name) {
    for (const std::string& a : allowed)
      if (name.rfind(a, 0) == 0) return true;
    return false;
  };
  CliRun r = run_shell("ldd " + lib);
  ASSERT_EQ(r.code, 0) << r.output;
  size_t libraries = 0;
  bool vulkan = false;
  std::istringstream ldd(r.output);
  for (std::string line; std::getline(ldd, line);) {
    std::istringstream words(line);
    std::string name;
    if (!(words >> name)) continue;
    name = fs::path(name).filename().string();  // "/lib64/ld-linux-x86-64.so.2"
    ++libraries;
    vulkan = vulkan || name == "libvulkan.so.1";
    EXPECT_TRUE(is_allowed(name)) << "libfocustune.so needs " << name << ":\n" << r.output;
  }
  EXPECT_TRUE(vulkan) << r.output;
  EXPECT_LE(libraries, allowed.size()) << r.output;

  r = run_shell("nm -D --defined-only " + lib);
  ASSERT_EQ(r.code, 0) << r.output;
  std::vector<std::string> exported;
  std::istringstream nm(r.output);
  for (std::string line; std::getline(nm, line);) {
    const std::string symbol = line.substr(line.find_last_of(' ') + 1);
    if (symbol.empty() || symbol.find('@') != std::string::npos || line.find(" A ") != std::string::npos) continue;
    EXPECT_EQ(symbol.rfind("ft_", 0), 0u) << "libfocustune.so exports " << symbol;
    exported.push_back(symbol);
  }
  std::ifstream header(std::string(FOCUSTUNE_SOURCE_DIR) + "/include/focustune/focustune.h");
  const std::string text((std::istreambuf_iterator<char>(header)), std::istreambuf_iterator<char>());
  const std::regex declared(R"(FT_API [^;(]*?\b(ft_\w+)\()");
  size_t functions = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), declared); it != std::sregex_iterator(); ++it) {
    ++functions;
    EXPECT_NE(std::find(exported.begin(), exported.end(), (*it)[1].str()), exported.end()) << (*it)[1].str();
  }
  EXPECT_GE(functions, 12u);
  EXPECT_EQ(exported.size(), functions);
}

// An app's cache folder through ft_context_options: the first context compiles and writes the
// file, the next one loads it; a struct_size from before the field leaves the cache off, and one
// too small for the first fields is refused.
TEST_F(CApi, PipelineCacheFolderFromTheOptions) {
  const std::string head = shared_path("reference/ace-xfeat-uniform/head.pt");
  const std::string weights = shared_path("weights/xfeat/xfeat.onnx");
  if (head.empty() || weights.empty())
    GTEST_SKIP() << "SHARED DATA MISSING: ACE reference head or XFeat weights under " << shared_root();
  const std::string map = (dir_ / "ace.map").string();
  ASSERT_EQ(run_cli("import-ace " + head + " " + map + " --weights " + weights).code, 0);
  const std::string folder = (dir_ / "cache").string();
  std::vector<uint8_t> px(64 * 48 * 3, 128);
  const ft_image image{px.data(), 64, 48, 64 * 3, FT_PIXELS_RGB8};
  const ft_intrinsics k{50, 50, 32, 24};
  for (int run = 0; run < 2; ++run) {
    ft_context_options o{};
    o.struct_size = sizeof o;
    o.validation = 1;
    o.pipeline_cache_dir = folder.c_str();
    ft_context* ctx = nullptr;
    ASSERT_EQ(ft_context_create_with_options(&o, &ctx), FT_OK) << ft_last_error();
    const std::string status = ft_context_pipeline_cache_status(ctx);
    EXPECT_NE(status.find(run == 0 ? "none yet" : "loaded "), std::string::npos) << status;
    ft_map* m = nullptr;
    ft_localizer* loc = nullptr;
    ASSERT_EQ(ft_map_load(ctx, map.c_str(), &m), FT_OK) << ft_last_error();
    ASSERT_EQ(ft_localizer_create(ctx, m, nullptr, &loc), FT_OK) << ft_last_error();
    ft_pose pose;
    EXPECT_EQ(ft_localize(loc, &image, &k, &pose), FT_OK) << ft_last_error();
    EXPECT_EQ(ft_context_save_pipeline_cache(ctx), FT_OK) << ft_last_error();
    ft_localizer_destroy(loc);
    ft_map_destroy(m);
    ft_context_destroy(ctx);
  }
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(folder)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);

  ft_context_options old{};
  old.struct_size = offsetof(ft_context_options, pipeline_cache_dir);  // a header before the field
  old.pipeline_cache_dir = folder.c_str();                             // not read
  ft_context* ctx = nullptr;
  ASSERT_EQ(ft_context_create_with_options(&old, &ctx), FT_OK) << ft_last_error();
  // Without the field the context does what ft_context_create does ($FOCUSTUNE_PIPELINE_CACHE).
  EXPECT_EQ(std::string(ft_context_pipeline_cache_status(ctx)).find(folder), std::string::npos);
  EXPECT_EQ(ft_context_save_pipeline_cache(ctx), FT_OK);
  ft_context_destroy(ctx);
  ft_context_options tiny{};
  tiny.struct_size = 4;
  EXPECT_EQ(ft_context_create_with_options(&tiny, &ctx), FT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(ft_last_error()).find("struct_size"), std::string::npos) << ft_last_error();
  EXPECT_EQ(ctx, nullptr);
  EXPECT_EQ(ft_context_create_with_options(nullptr, &ctx), FT_ERROR_INVALID_ARGUMENT);
}

// `cmake --install` into a fresh prefix; the example as an outside project finds it with
// find_package(focustune), and a plain compiler finds it through pkg-config.
TEST_F(CApi, InstalledPackageBuildsAConsumer) {
  const std::string prefix = (dir_ / "prefix").string();
  CliRun r = run_shell("cmake --install " + std::string(FOCUSTUNE_BINARY_DIR) + " --prefix " + prefix);
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"include/focustune/focustune.h", "bin/focustune"})
    EXPECT_TRUE(fs::exists(fs::path(prefix) / f)) << f;
  const std::string libdir = fs::exists(fs::path(prefix) / "lib/pkgconfig/focustune.pc") ? "lib" : "lib64";
  EXPECT_TRUE(fs::exists(fs::path(prefix) / libdir / "cmake/focustune/focustuneConfig.cmake"));

  const std::string build = (dir_ / "consumer").string();
  r = run_shell("cmake -S " + std::string(FOCUSTUNE_SOURCE_DIR) + "/examples/localize -B " + build +
                " -DCMAKE_PREFIX_PATH=" + prefix + " && cmake --build " + build);
  ASSERT_EQ(r.code, 0) << r.output;
  r = run_shell(build + "/localize_ppm --version");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("focustune 0."), std::string::npos) << r.output;

  const std::string exe = (dir_ / "pc_consumer").string();
  r = run_shell("cc " + std::string(FOCUSTUNE_SOURCE_DIR) + "/examples/localize/localize_ppm.c -o " + exe +
                " $(PKG_CONFIG_PATH=" + prefix + "/" + libdir + "/pkgconfig pkg-config --cflags --libs focustune)");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run_shell("LD_LIBRARY_PATH=" + prefix + "/" + libdir + " " + exe + " --version");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("focustune 0."), std::string::npos) << r.output;
  // Bad arguments to the example: usage, exit code 2.
  r = run_shell(build + "/localize_ppm");
  EXPECT_EQ(r.code, 2) << r.output;
}

}  // namespace
}  // namespace focustune::test
