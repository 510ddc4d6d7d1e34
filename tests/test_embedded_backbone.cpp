// The backbone inside the map (map/embedded_backbone.h): the section's round trip in fp16 and
// fp32, its damage checks, a backbone built from embedded weights against one built from the
// same weights directly, and `focustune embed` with `info`.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "backbone/backbone.h"
#include "backbone/xfeat.h"
#include "cli_runner.h"
#include "common/numeric.h"
#include "expect_error.h"
#include "fuzz/checksum_fixup.h"
#include "gpu_test.h"
#include "map/map_file.h"
#include "reference_backbones.h"
#include "shared_data.h"
#include "test_files.h"

namespace focustune::test {
namespace {

map::Map map_with(const std::shared_ptr<const weights::BackboneWeights>& w, bool fp16) {
  map::Map m;
  m.backbone = "xfeat";
  m.backbone_hash = backbone::weights_hash(*w);
  head::HeadSpec spec;
  spec.in_channels = 64;
  spec.width = 32;
  m.clusters.push_back(head::init_head(spec, 5));
  m.embedded_backbone = map::EmbeddedBackbone{w, fp16};
  return m;
}

std::shared_ptr<const weights::BackboneWeights> random_weights(uint32_t seed) {
  return std::make_shared<weights::XFeatWeights>(random_xfeat_weights(seed));
}

TEST(EmbeddedBackbone, RoundTripsExactInFp32AndRoundedInFp16) {
  const auto w = random_weights(7);
  for (bool fp16 : {false, true}) {
    const map::Map r = map::decode_map(map::encode_map(map_with(w, fp16)), "x.map");
    ASSERT_TRUE(r.embedded_backbone);
    EXPECT_EQ(r.embedded_backbone->fp16, fp16);
    const weights::BackboneWeights& got = *r.embedded_backbone->weights;
    EXPECT_EQ(got.instance_norm_epsilon, w->instance_norm_epsilon);
    ASSERT_EQ(got.layers.size(), w->layers.size());
    for (size_t i = 0; i < got.layers.size(); ++i) {
      const weights::ConvLayer &a = got.layers[i], &b = w->layers[i];
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.weight.shape, b.weight.shape);
      EXPECT_EQ(a.bias.shape, b.bias.shape);
      EXPECT_EQ(a.stride, b.stride);
      EXPECT_EQ(a.pad, b.pad);
      EXPECT_EQ(a.relu, b.relu);
      EXPECT_EQ(a.weight.data, fp16 ? round_to_half(b.weight.data) : b.weight.data) << a.name;
      EXPECT_EQ(a.bias.data, fp16 ? round_to_half(b.bias.data) : b.bias.data) << a.name;
    }
    // Exact weights keep their hash; rounded ones do not, which is why the map keeps the original.
    EXPECT_EQ(backbone::weights_hash(got) == backbone::weights_hash(*w), !fp16);
    EXPECT_EQ(r.backbone_hash, backbone::weights_hash(*w));
  }
}

TEST(EmbeddedBackbone, CostsTwoOrFourBytesPerWeightAndMapsWithoutItStillRead) {
  const auto w = random_weights(8);
  size_t values = 0;
  for (const weights::ConvLayer& l : w->layers) values += l.weight.data.size() + l.bias.data.size();
  map::Map plain = map_with(w, true);
  plain.embedded_backbone.reset();
  const size_t base = map::encode_map(plain).size();
  const size_t f16 = map::encode_map(map_with(w, true)).size(), f32 = map::encode_map(map_with(w, false)).size();
  // Per layer: its name, stride, pad, relu and four dimensions; per section: 12 bytes of tag and
  // length and 16 of header.
  EXPECT_NEAR(double(f16 - base), 2.0 * values, 40.0 * w->layers.size() + 28);
  EXPECT_NEAR(double(f32 - base), 4.0 * values, 40.0 * w->layers.size() + 28);
  EXPECT_FALSE(map::decode_map(map::encode_map(plain), "x.map").embedded_backbone);
}

// Damage inside a section with a valid checksum (as a buggy writer or a crafted file would
// make): each is an Error(Format) naming the file and what is wrong, before anything is used.
TEST(EmbeddedBackbone, DamagedSectionsAreNamedErrors) {
  const std::string good = map::encode_map(map_with(random_weights(9), false));
  auto damaged = [&](size_t at, const void* bytes, size_t n) {
    std::string b = good;
    std::memcpy(&b[at], bytes, n);
    return fuzz::with_checksum(reinterpret_cast<const uint8_t*>(b.data()), b.size());
  };
  const size_t name = good.find("block1.0");
  ASSERT_NE(name, std::string::npos);
  const size_t dims = name + 8 + 3 * 4;  // after the name: stride, pad, relu, then out, in, kh, kw
  const uint32_t zero = 0, huge = 1u << 30;
  EXPECT_NE(error_of([&] { map::decode_map(damaged(dims, &zero, 4), "x.map"); })
                .find("x.map: byte"), std::string::npos);
  EXPECT_NE(error_of([&] { map::decode_map(damaged(dims, &zero, 4), "x.map"); })
                .find("implausible shape of embedded backbone layer block1.0"), std::string::npos);
  EXPECT_NE(error_of([&] { map::decode_map(damaged(dims + 4, &huge, 4), "x.map"); }).find("implausible shape"),
            std::string::npos);
  const float nan = std::nanf("");
  EXPECT_NE(error_of([&] { map::decode_map(damaged(dims + 16, &nan, 4), "x.map"); })
                .find("block1.0.weight holds a non-finite value"), std::string::npos);
  // The layer count sits 4 + 8 bytes into the section, just before the first name's length.
  EXPECT_NE(error_of([&] { map::decode_map(damaged(name - 8, &huge, 4), "x.map"); }).find("implausible layer count"),
            std::string::npos);
  map::Map bad = map_with(random_weights(9), true);
  auto broken = std::make_shared<weights::XFeatWeights>(random_xfeat_weights(9));
  broken->layers[3].weight.data[0] = std::nanf("");
  bad.embedded_backbone->weights = broken;
  EXPECT_THROW(map::encode_map(bad), Error);
}

using EmbeddedBackboneGpu = GpuTest;

// Built from a map's copy or from the weights themselves, the backbone computes the same features.
TEST_F(EmbeddedBackboneGpu, BuildsTheSameNetworkAndRefusesOtherArchitectures) {
  const auto w = random_weights(10);
  const map::Map r = map::decode_map(map::encode_map(map_with(w, false)), "x.map");
  backbone::BackboneOptions o;
  o.weights = "x.map (embedded backbone)";
  o.in_memory = r.embedded_backbone->weights;
  auto from_map = backbone::create_backbone(ctx(), o);
  auto direct = backbone::create_xfeat(ctx(), *w, nn::DType::F32);
  EXPECT_EQ(from_map->weights_hash(), direct->weights_hash());
  const uint32_t h = 40, wd = 56;
  gpu::Buffer in = upload(random_vector(size_t(h) * wd, 3, 0.0f, 1.0f));
  const auto fs = direct->feature_size(h, wd);
  const size_t n = size_t(64) * fs.height * fs.width;
  gpu::Buffer a = ctx().create_buffer(n * 4, "a"), b = ctx().create_buffer(n * 4, "b");
  gpu::Stream s(ctx());
  from_map->forward(s, {&in}, h, wd, {&a});
  direct->forward(s, {&in}, h, wd, {&b});
  s.submit();
  EXPECT_EQ(download(a, n), download(b, n));

  auto other = std::make_shared<weights::BackboneWeights>(*w);
  other->layers[4].weight.shape[1] = 8;  // skip1 taking 8 channels instead of 1
  o.in_memory = other;
  const std::string e = error_of([&] { backbone::create_backbone(ctx(), o); });
  EXPECT_NE(e.find("x.map (embedded backbone): layer 4 should be skip1"), std::string::npos) << e;
  other = std::make_shared<weights::BackboneWeights>(*w);
  other->layers.pop_back();
  o.in_memory = other;
  EXPECT_NE(error_of([&] { backbone::create_backbone(ctx(), o); }).find("19 layers, the xfeat backbone has 20"),
            std::string::npos);
}

// `embed` puts XFeat's real weights into a map made without them, refuses weights of another
// hash, and `info` says which a map is.
TEST(EmbedCommand, EmbedsTheMapsOwnWeightsOnly) {
  const std::string weights = shared_path("weights/xfeat/xfeat.onnx");
  if (weights.empty()) GTEST_SKIP() << "SHARED DATA MISSING: weights/xfeat/xfeat.onnx under " << shared_root();
  const auto real = std::make_shared<weights::XFeatWeights>(io::load_xfeat_onnx(weights));
  map::Map m = map_with(real, true);
  m.embedded_backbone.reset();
  const std::string path = temp_path("embed.map"), out = temp_path("embedded.map");
  map::write_map(path, m);
  CliRun r = run_cli("info " + path);
  EXPECT_NE(r.output.find("not embedded"), std::string::npos) << r.output;
  r = run_cli("--shared " + shared_root() + " embed " + path + " -o " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const map::Map e = map::read_map(out);
  ASSERT_TRUE(e.embedded_backbone);
  EXPECT_TRUE(e.embedded_backbone->fp16);
  EXPECT_EQ(e.embedded_backbone->weights->layers[0].weight.data, round_to_half(real->layers[0].weight.data));
  r = run_cli("info " + out);
  EXPECT_NE(r.output.find("embedded: 20 layers, 634192 weights in fp16"), std::string::npos) << r.output;

  m.backbone_hash ^= 1;  // a map made with other weights
  map::write_map(path, m);
  const std::string before = read_bytes(path);
  r = run_cli("--shared " + shared_root() + " embed " + path);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("are not the xfeat weights " + path + " was made with"), std::string::npos) << r.output;
  EXPECT_EQ(read_bytes(path), before) << "a refused embed leaves the map as it was";
  std::remove(path.c_str());
  std::remove(out.c_str());
}

}  // namespace
}  // namespace focustune::test
