// The map file: round trip, fp16 weights, size, damage detection, version checks, `focustune info`.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "expect_error.h"
#include "cli_runner.h"
#include "fuzz/checksum_fixup.h"
#include "common/error.h"
#include "common/numeric.h"
#include "map/map_file.h"
#include "test_files.h"

namespace focustune::test {
namespace {

map::Map sample_map(uint32_t in_channels, size_t clusters) {
  map::Map m;
  m.backbone = "xfeat";
  m.backbone_hash = 0x0123456789abcdefull;
  m.image_height = 480;
  m.gray_mode = "luma";
  head::HeadSpec spec;
  spec.in_channels = in_channels;
  for (size_t c = 0; c < clusters; ++c) {
    m.clusters.push_back(head::init_head(spec, 10 + c));
    m.clusters.back().mean = Eigen::Vector3d(0.25 * double(c), -1.5, 2.0);
  }
  m.metadata["sampling"] = "focus";
  m.metadata["radius"] = "5";
  return m;
}

TEST(MapFile, RoundTripStoresWeightsInFp16) {
  const map::Map m = sample_map(64, 3);
  const std::string path = temp_path("round.map");
  map::write_map(path, m);
  const map::Map r = map::read_map(path);
  EXPECT_EQ(r.backbone, "xfeat");
  EXPECT_EQ(r.backbone_hash, m.backbone_hash);
  EXPECT_EQ(r.image_height, 480u);
  EXPECT_EQ(r.gray_mode, "luma");
  EXPECT_EQ(r.metadata, m.metadata);
  ASSERT_EQ(r.clusters.size(), 3u);
  for (size_t c = 0; c < 3; ++c) {
    EXPECT_EQ(r.clusters[c].mean, m.clusters[c].mean);
    EXPECT_EQ(r.clusters[c].spec.in_channels, 64u);
    EXPECT_NEAR(r.clusters[c].spec.beta(), m.clusters[c].spec.beta(), 1e-15);
    ASSERT_EQ(r.clusters[c].layers.size(), m.clusters[c].layers.size());
    for (size_t l = 0; l < r.clusters[c].layers.size(); ++l) {
      EXPECT_EQ(r.clusters[c].layers[l].name, m.clusters[c].layers[l].name);
      EXPECT_EQ(r.clusters[c].layers[l].weight, round_to_half(m.clusters[c].layers[l].weight));
      EXPECT_EQ(r.clusters[c].layers[l].bias, round_to_half(m.clusters[c].layers[l].bias));
    }
  }
  // Writing what was read gives the same bytes: fp16 rounding is idempotent.
  EXPECT_EQ(map::encode_map(r), read_bytes(path));
  std::remove(path.c_str());
}

TEST(MapFile, TunedBackboneTailRoundTripsAsVersionTwo) {
  map::Map m = sample_map(16, 2);
  for (auto& c : m.clusters) {
    c.spec.tail_inputs = 144;
    const Eigen::Vector3d mean = c.mean;
    c = head::init_head(c.spec, 3);
    c.mean = mean;
  }
  const std::string bytes = map::encode_map(m);
  uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, 2u);
  const map::Map r = map::decode_map(bytes, "t.map");
  ASSERT_EQ(r.clusters.size(), 2u);
  EXPECT_EQ(r.clusters[1].spec.tail_inputs, 144u);
  EXPECT_EQ(r.clusters[1].layers[0].name, "tail.0");
  EXPECT_EQ(r.clusters[1].layers[0].weight, round_to_half(m.clusters[1].layers[0].weight));
  EXPECT_EQ(map::encode_map(r), bytes);
  // A map without a tail stays version 1, readable by the focustune that wrote version 1.
  const std::string plain = map::encode_map(sample_map(16, 1));
  std::memcpy(&version, plain.data() + 8, 4);
  EXPECT_EQ(version, 1u);
  // A tail in a map that says version 1 is damage, not a head to guess at.
  std::string old = bytes;
  old[8] = 1;
  old = fuzz::with_checksum(reinterpret_cast<const uint8_t*>(old.data()), old.size());
  EXPECT_NE(error_of([&] { map::decode_map(old, "t.map"); }).find("backbone tail"), std::string::npos);
}

TEST(MapFile, SizeIsAboutFourMegabytesFor512dFeatures) {
  const std::string bytes = map::encode_map(sample_map(512, 1));
  // 8 layers of 512 x 512 (no skip projection at 512-d) plus fc3, in fp16: 4.2 MB.
  EXPECT_NEAR(double(bytes.size()), 2.0 * (8 * (512.0 * 512 + 512) + 4 * 512 + 4), 2000.0);
  EXPECT_LT(bytes.size(), 5u << 20);
}

TEST(MapFile, DamageTruncationAndForeignFilesAreNamedErrors) {
  const std::string good = map::encode_map(sample_map(16, 1));
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;
  EXPECT_NE(error_of([&] { map::decode_map(flipped, "x.map"); }).find("checksum"), std::string::npos);
  EXPECT_NE(error_of([&] { map::decode_map(good.substr(0, good.size() - 100), "x.map"); }).find("x.map"),
            std::string::npos);
  EXPECT_NE(error_of([&] { map::decode_map("PNG\r\n not a map at all, really not", "x.map"); }).find("not a focustune map"),
            std::string::npos);
  std::string future = good;
  future[8] = 9;  // version 9
  EXPECT_NE(error_of([&] { map::decode_map(future, "x.map"); }).find("newer"), std::string::npos);
  try {
    map::read_map("/nonexistent/scene.map");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.map"), std::string::npos);
  }
  map::Map bad = sample_map(16, 1);
  bad.clusters[0].layers[2].weight[5] = std::nanf("");
  EXPECT_THROW(map::encode_map(bad), Error);
  bad = sample_map(16, 2);
  bad.clusters[1].spec.blocks = 2;
  EXPECT_THROW(map::encode_map(bad), Error);
}

// The metadata numbers are parsed strictly: "-1" must not wrap to 4294967295 rows.
TEST(MapFile, MalformedMetadataNumbersAreNamed) {
  const std::string good = map::encode_map(sample_map(16, 1));
  const std::string field = std::string("\x03\0\0\0", 4) + "480";
  const size_t at = good.find(field);
  ASSERT_NE(at, std::string::npos);
  for (const std::string v : {"-1 ", "4x0", "0x1"}) {
    std::string bad = good;
    bad.replace(at + 4, 3, v);
    bad = fuzz::with_checksum(reinterpret_cast<const uint8_t*>(bad.data()), bad.size());
    const std::string e = error_of([&] { map::decode_map(bad, "x.map"); });
    EXPECT_NE(e.find("x.map: map metadata 'image_height' is '" + v + "'"), std::string::npos) << e;
  }
  map::Map tall = sample_map(16, 1);
  tall.image_height = 10000;
  EXPECT_NE(error_of([&] { map::decode_map(map::encode_map(tall), "x.map"); }).find("'10000', expected an integer in 0..8192"),
            std::string::npos);
  map::Map tiny = sample_map(16, 1);
  tiny.image_height = 4;
  EXPECT_NE(error_of([&] { map::decode_map(map::encode_map(tiny), "x.map"); }).find("below 8 rows"),
            std::string::npos);
}

TEST(MapFile, InfoCommandPrintsTheContents) {
  const std::string path = temp_path("info.map");
  map::write_map(path, sample_map(64, 2));
  const CliRun r = run_cli("info " + path);
  EXPECT_EQ(r.code, 0) << r.output;
  for (const char* want : {"xfeat", "0123456789abcdef", "64 -> 512", "clusters       2", "sampling", "luma"})
    EXPECT_NE(r.output.find(want), std::string::npos) << want << "\n" << r.output;
  const std::string junk = temp_path("junk.map");
  write_bytes(junk, "junk");
  const CliRun bad = run_cli("info " + junk);
  EXPECT_EQ(bad.code, 3) << bad.output;
  EXPECT_NE(bad.output.find(junk), std::string::npos) << bad.output;
  std::remove(path.c_str());
  std::remove(junk.c_str());
}

}  // namespace
}  // namespace focustune::test
