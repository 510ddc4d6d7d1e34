// Buffer sampling on the GPU against the CPU reference: the shared 32-bit generator, the draws
// of sample_cells (exactly equal: same generator), its invariants (no duplicates without
// replacement, only allowed cells, with replacement when too few, deterministic per seed,
// different per seed and visit), and the chunked training buffer (features, pixels, visit
// indices and the per-visit table) across chunk boundaries.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>

#include "backbone/backbone.h"
#include "common/error.h"
#include "common/half.h"
#include "common/random32.h"
#include "cpu_reference/focus_mask.h"
#include "cpu_reference/sample_cells.h"
#include "gpu_test.h"
#include "image/image.h"
#include "io/ace_dataset.h"
#include "io/colmap_model.h"
#include "io/image_file.h"
#include "io/sfm_match.h"
#include "mapping/sample_cells.h"
#include "mapping/training_buffer.h"
#include "nn/ops/image_warp.h"
#include "shared_data.h"
#include "io/backbone_weights_file.h"

namespace focustune::test {

using mapping::SamplingKey;

TEST(Random32, PermutationIsABijectionForAnySize) {
  for (uint32_t n : {1u, 2u, 3u, 4u, 5u, 13u, 127u, 128u, 1000u, 4800u, 10800u}) {
    std::vector<uint8_t> seen(n, 0);
    const uint32_t key = rng32_key(7, n);
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t j = rng32_permute(key, i, n);
      ASSERT_LT(j, n);
      ASSERT_EQ(seen[j], 0) << "n " << n << " i " << i;
      seen[j] = 1;
    }
  }
  EXPECT_EQ(rng32_permute_bits(1), 2u);
  EXPECT_EQ(rng32_permute_bits(4), 2u);
  EXPECT_EQ(rng32_permute_bits(5), 4u);
  EXPECT_EQ(rng32_permute_bits(0xffffffffu), 32u);
  // Not the identity, and keys give different permutations.
  const uint32_t a = rng32_key(1, 0), b = rng32_key(2, 0), c = rng32_key(1, 1);
  int same_ab = 0, same_ac = 0, fixed = 0;
  for (uint32_t i = 0; i < 1000; ++i) {
    same_ab += rng32_permute(a, i, 1000) == rng32_permute(b, i, 1000);
    same_ac += rng32_permute(a, i, 1000) == rng32_permute(c, i, 1000);
    fixed += rng32_permute(a, i, 1000) == i;
  }
  EXPECT_LT(same_ab, 20);
  EXPECT_LT(same_ac, 20);
  EXPECT_LT(fixed, 20);
}

TEST(Random32, DrawsAreRoughlyUniform) {
  // 64 buckets, 64k draws: each bucket expects 1024 (sd 32); 6 sd is a generous band.
  std::vector<int> buckets(64, 0);
  const uint32_t key = rng32_key(123, 4);
  for (uint32_t i = 0; i < 65536; ++i) ++buckets[rng32_draw(key, i) >> 26];
  for (int b : buckets) {
    EXPECT_GT(b, 1024 - 192);
    EXPECT_LT(b, 1024 + 192);
  }
  // Pinned values (as computed when the generator was written): a change of the generator must
  // be deliberate, since it changes every run's samples.
  EXPECT_EQ(rng32_mix(0), 0u);
  EXPECT_EQ(rng32_mix(1), 2261973619u);
  EXPECT_EQ(rng32_permute(rng32_key(1, 2), 3, 4800), 478u);
}

class SamplingTest : public GpuTest {
 protected:
  struct Result {
    std::vector<uint32_t> sampled;
    uint32_t allowed = 0, written = 0;
  };
  Result run(const std::vector<uint32_t>& mask, uint32_t samples, SamplingKey key) {
    gpu::Buffer m = ctx().create_buffer(mask.size() * 4, "mask");
    ctx().upload(m, mask.data(), mask.size() * 4);
    gpu::Buffer list = ctx().create_buffer(mask.size() * 4, "list");
    const uint64_t words = mapping::draws_words(samples);
    gpu::Buffer draws = ctx().create_buffer(words * 4, "draws");
    std::vector<uint32_t> poison(words, 0xffffffffu);
    ctx().upload(draws, poison.data(), poison.size() * 4);
    gpu::Stream s(ctx());
    mapping::sample_cells(s, {uint32_t(mask.size()), samples, key, {&m}, {&list}, {&draws}});
    s.submit();
    std::vector<uint32_t> d(words);
    ctx().download(draws, d.data(), d.size() * 4);
    Result r;
    r.allowed = d[0];
    r.written = d[1];
    r.sampled.assign(d.begin() + 2, d.begin() + 2 + r.written);
    return r;
  }
  static std::vector<uint32_t> random_mask(uint32_t cells, double share, uint32_t seed) {
    std::vector<uint32_t> m(cells);
    const uint32_t k = rng32_key(seed, 99);
    for (uint32_t i = 0; i < cells; ++i) m[i] = rng32_draw(k, i) < uint32_t(share * 4294967295.0) ? 1u : 0u;
    return m;
  }
};

TEST_F(SamplingTest, WithoutReplacementMatchesReferenceAndHasNoDuplicates) {
  // 80 x 60 cells at ~19% allowed (as FocusTune on redkitchen) and the largest grid (90 x 120).
  for (uint32_t cells : {4800u, 10800u, 1031u})
    for (uint32_t samples : {1024u, 13u, 1u}) {
      const auto mask = random_mask(cells, cells == 1031u ? 0.995 : 0.23, cells);
      const SamplingKey key{17, cells + samples};
      const Result got = run(mask, samples, key);
      const auto want = cpu_reference::sample_cells(mask, samples, key);
      uint32_t n = 0;
      for (uint32_t m : mask) n += m;
      ASSERT_GE(n, samples);
      EXPECT_EQ(got.allowed, n);
      ASSERT_EQ(got.written, samples);
      EXPECT_EQ(got.sampled, want) << cells << " cells, " << samples << " samples";
      std::set<uint32_t> distinct(got.sampled.begin(), got.sampled.end());
      EXPECT_EQ(distinct.size(), got.sampled.size()) << "duplicates without replacement";
      for (uint32_t c : got.sampled) ASSERT_EQ(mask.at(c), 1u) << "cell " << c << " is not allowed";
    }
}

TEST_F(SamplingTest, ExactlyAllCellsWhenAsManyAllowedAsSamples) {
  const auto mask = random_mask(3001, 0.3, 5);
  uint32_t n = 0;
  for (uint32_t m : mask) n += m;
  const Result got = run(mask, n, {3, 4});
  ASSERT_EQ(got.written, n);
  std::vector<uint32_t> sorted = got.sampled, allowed;
  std::sort(sorted.begin(), sorted.end());
  for (uint32_t c = 0; c < mask.size(); ++c)
    if (mask[c]) allowed.push_back(c);
  EXPECT_EQ(sorted, allowed);
  EXPECT_NE(got.sampled, allowed) << "a permutation, not the cell order";
}

TEST_F(SamplingTest, WithReplacementWhenTooFewAndNothingWhenNone) {
  std::vector<uint32_t> mask(4800, 0);
  for (uint32_t c : {7u, 100u, 2222u, 4799u, 0u}) mask[c] = 1;
  const SamplingKey key{42, 1};
  const Result got = run(mask, 1024, key);
  EXPECT_EQ(got.allowed, 5u);
  ASSERT_EQ(got.written, 1024u);
  EXPECT_EQ(got.sampled, cpu_reference::sample_cells(mask, 1024, key));
  std::map<uint32_t, int> hist;
  for (uint32_t c : got.sampled) ++hist[c];
  EXPECT_EQ(hist.size(), 5u) << "every allowed cell drawn";
  for (auto& [c, k] : hist) {
    EXPECT_EQ(mask[c], 1u);
    EXPECT_GT(k, 150) << "cell " << c;  // expect 205 each
    EXPECT_LT(k, 260) << "cell " << c;
  }
  const Result none = run(std::vector<uint32_t>(777, 0), 1024, key);
  EXPECT_EQ(none.allowed, 0u);
  EXPECT_EQ(none.written, 0u);
  EXPECT_TRUE(cpu_reference::sample_cells(std::vector<uint32_t>(777, 0), 1024, key).empty());
}

TEST_F(SamplingTest, DeterministicPerSeedAndDifferentPerSeedAndVisit) {
  const auto mask = random_mask(4800, 0.25, 11);  // ~1200 allowed: without replacement
  const SamplingKey k = mapping::sampling_key(2024, 10, 0);
  const Result a = run(mask, 1024, k), b = run(mask, 1024, k);
  EXPECT_EQ(a.sampled, b.sampled);
  EXPECT_EQ(a.sampled, cpu_reference::sample_cells(mask, 1024, k));
  for (SamplingKey other :
       {mapping::sampling_key(2025, 10, 0), mapping::sampling_key(2024, 11, 0), mapping::sampling_key(2024, 10, 1)}) {
    EXPECT_FALSE(other.seed == k.seed && other.stream == k.stream);
    const Result c = run(mask, 1024, other);
    ASSERT_EQ(c.sampled.size(), a.sampled.size());
    int same_position = 0;
    for (size_t i = 0; i < c.sampled.size(); ++i) same_position += c.sampled[i] == a.sampled[i];
    EXPECT_LT(same_position, 20);  // ~1 expected by chance
    EXPECT_EQ(c.sampled, cpu_reference::sample_cells(mask, 1024, other));
  }
}

TEST_F(SamplingTest, TrainingBufferAcrossChunksMatchesReference) {
  skip_without_fp16();
  const uint32_t C = 13, fw = 17, fh = 11, cells = fw * fh;
  mapping::TrainingBufferOptions o;
  o.capacity = 300;
  o.channels = C;
  o.max_chunk_instances = 70;  // 64 after rounding: a visit of 50 samples straddles chunks
  mapping::TrainingBuffer buf(ctx(), o);
  ASSERT_EQ(buf.chunk_capacity(), 64u);
  ASSERT_EQ(buf.chunks(), 5u);
  EXPECT_EQ(buf.chunk(4).capacity, 300u - 256u);

  struct Visit {
    std::vector<float> features;  // C x cells
    std::vector<uint32_t> mask;
    nn::DType type;
    SamplingKey key;
    mapping::CameraView view;
  };
  std::vector<Visit> visits;
  for (uint32_t v = 0; v < 9; ++v) {
    Visit x;
    x.type = v % 2 ? nn::DType::F32 : nn::DType::F16;
    x.features = round_to_half(random_vector(size_t(C) * cells, 100 + v));
    x.mask = random_mask(cells, v == 3 ? 0.0 : (v == 5 ? 0.1 : 0.6), v);  // 3: none; 5: ~19 < 50
    x.key = mapping::sampling_key(9, v, 0);
    x.view.width = fw * 8 - 3;  // ceil(w / 8) = fw
    x.view.height = fh * 8 - 5;
    x.view.K = {100.0 + v, 101.0, 60.5, 40.25};
    x.view.camera_from_world(0, 3) = 0.5 * v;
    visits.push_back(x);
  }
  // Host model of the buffer: instance -> (features, pixel, visit row).
  std::vector<float> want_feat, want_pix;
  std::vector<uint32_t> want_vis;
  std::vector<mapping::VisitRecord> want_table;
  for (size_t v = 0; v < visits.size(); ++v) {
    const Visit& x = visits[v];
    gpu::Buffer f = upload(x.features, x.type);
    gpu::Buffer m = ctx().create_buffer(cells * 4, "mask");
    ctx().upload(m, x.mask.data(), cells * 4);
    mapping::VisitInput in;
    in.view = x.view;
    in.features = {&f};
    in.feature_type = x.type;
    in.mask = {&m};
    in.samples = 50;
    in.key = x.key;
    const uint64_t before = buf.size();
    gpu::Stream s(ctx());
    buf.record_visit(s, in);
    EXPECT_THROW(buf.record_visit(s, in), Error) << "one visit at a time";
    s.submit();
    const mapping::VisitStats st = buf.commit_visit();
    const uint32_t free_slots = uint32_t(std::min<uint64_t>(50, o.capacity - before));
    const auto drawn = free_slots ? cpu_reference::sample_cells(x.mask, free_slots, x.key) : std::vector<uint32_t>{};
    ASSERT_EQ(st.written, drawn.size()) << "visit " << v;
    EXPECT_EQ(buf.size(), before + drawn.size());
    if (drawn.empty()) {
      EXPECT_EQ(st.visit, -1);
      continue;
    }
    EXPECT_EQ(st.visit, int64_t(want_table.size()));
    for (uint32_t cell : drawn) {
      for (uint32_t k = 0; k < C; ++k) want_feat.push_back(x.features[size_t(k) * cells + cell]);
      want_pix.push_back(float(8 * (cell % fw) + 4));
      want_pix.push_back(float(8 * (cell / fw) + 4));
      want_vis.push_back(uint32_t(want_table.size()));
    }
    want_table.push_back(mapping::visit_record(x.view));
  }
  EXPECT_TRUE(buf.full()) << "9 visits x 50 > 300, visit 3 writes nothing";
  ASSERT_EQ(buf.size(), 300u);
  ASSERT_EQ(want_vis.size(), 300u);
  // Read every chunk back.
  std::vector<float> got_feat, got_pix;
  std::vector<uint32_t> got_vis;
  for (size_t c = 0; c < buf.chunks(); ++c) {
    const mapping::BufferChunk& ch = buf.chunk(c);
    std::vector<uint16_t> h(size_t(ch.capacity) * C);
    ctx().download(ch.buffer, h.data(), h.size() * 2, ch.features_offset);
    for (uint16_t x : h) got_feat.push_back(half_to_float(x));
    // Targets: 3 words an instance, pixel x and y as fp32 bits, then the visit.
    std::vector<uint32_t> t(size_t(ch.capacity) * mapping::kTargetWords);
    ctx().download(ch.buffer, t.data(), t.size() * 4, ch.targets_offset);
    for (uint32_t i = 0; i < ch.capacity; ++i) {
      float xy[2];
      std::memcpy(xy, &t[i * mapping::kTargetWords], 8);
      got_pix.insert(got_pix.end(), xy, xy + 2);
      got_vis.push_back(t[i * mapping::kTargetWords + 2]);
    }
  }
  // Features were fp16-representable, so both the fp16 copy and the fp32 -> fp16 conversion are exact.
  EXPECT_EQ(got_feat, want_feat);
  EXPECT_EQ(got_pix, want_pix);
  EXPECT_EQ(got_vis, want_vis);
  ASSERT_EQ(buf.visits().size(), want_table.size());
  gpu::Buffer table = buf.upload_visit_table();
  std::vector<mapping::VisitRecord> got_table(want_table.size());
  ctx().download(table, got_table.data(), got_table.size() * sizeof(mapping::VisitRecord));
  for (size_t i = 0; i < want_table.size(); ++i) {
    EXPECT_EQ(0, std::memcmp(&got_table[i], &want_table[i], sizeof(mapping::VisitRecord))) << "visit " << i;
    EXPECT_EQ(got_table[i].K[0], float(visits[i < 3 ? i : i + 1].view.K.fx)) << "visit 3 has no row";
  }
  // Full: a further visit reserves nothing and writes nothing.
  gpu::Stream s(ctx());
  gpu::Buffer f = upload(visits[0].features, nn::DType::F16);
  gpu::Buffer m = ctx().create_buffer(cells * 4, "mask");
  ctx().upload(m, visits[0].mask.data(), cells * 4);
  buf.record_visit(s, {visits[0].view, {&f}, nn::DType::F16, {&m}, 50, visits[0].key});
  s.submit();
  EXPECT_EQ(buf.commit_visit().written, 0u);
  EXPECT_EQ(buf.size(), 300u);
}

TEST_F(SamplingTest, ChunkSizeFollowsTheDeviceBindingLimit) {
  skip_without_fp16();
  mapping::TrainingBufferOptions o;
  o.capacity = 1000;
  o.channels = 512;
  mapping::TrainingBuffer buf(ctx(), o);
  // The features section (the largest) of a chunk fits one binding; a multiple of 64 instances.
  const uint64_t by_range = ctx().info().max_storage_buffer_range / (512 * 2) / 64 * 64;
  EXPECT_EQ(buf.chunk_capacity(), std::min<uint64_t>(by_range, (ctx().info().max_memory_allocation_size - 512) / (1024 + 12) / 64 * 64));
  EXPECT_LE(buf.chunk_capacity() * 512 * 2, ctx().info().max_storage_buffer_range);
  EXPECT_EQ(buf.chunks(), 1u);
  EXPECT_EQ(buf.chunk(0).capacity, 1000u);
  EXPECT_EQ(buf.chunk(0).features_bytes, 1000u * 1024);
  EXPECT_EQ(buf.chunk(0).targets_offset % 256, 0u);
  EXPECT_GE(buf.chunk(0).targets_offset, buf.chunk(0).features_bytes);
}

// The buffer fill of one real frame, end to end: warp with augmentation, XFeat, focus mask from
// the shared COLMAP model, sampling into the buffer; every instance must hold exactly the
// backbone's features at the cell the reference draws from the GPU mask.
TEST_F(SamplingTest, RealFrameThroughXFeatFocusMaskAndBuffer) {
  const std::string weights = shared_path("weights/xfeat/xfeat.onnx");
  const std::string probe = shared_path("data/7scenes_redkitchen/sfm/images.bin");
  const std::string poses = shared_path("data/7scenes_redkitchen/train/poses/frame-000000.pose.txt");
  if (weights.empty() || probe.empty() || poses.empty())
    GTEST_SKIP() << "SHARED DATA MISSING: weights/xfeat/xfeat.onnx or data/7scenes_redkitchen under " << shared_root();
  namespace fs = std::filesystem;
  const scene::SfmModel model = io::read_colmap_model(fs::path(probe).parent_path().string());
  const scene::Dataset train = io::read_ace_split(fs::path(poses).parent_path().parent_path().string());
  const io::SfmMatch match = io::match_frames_to_sfm(train, model, train.frames.size());
  auto net = backbone::create_backbone(ctx(), {"xfeat", weights, nn::Precision::Auto, io::load_backbone_weights("xfeat", weights)});
  const nn::DType act = net->feature_dtype();
  mapping::FocusSeeds seeds(ctx(), model);
  mapping::TrainingBufferOptions o;
  o.capacity = 5000;
  o.channels = net->channels();
  o.feature_type = act;
  mapping::TrainingBuffer buf(ctx(), o);

  const size_t fi = 42;
  const scene::Frame& f = train.frames[fi];
  const image::RgbaImage img = io::load_image(f.image_path);
  const image::Augmentation aug{1.2, 9.0, 1.05, 0.95};
  const image::WarpPlan plan = image::plan_warp(img.width, img.height, f.intrinsics(img.width, img.height), 96, aug);
  const mapping::CameraView view = mapping::warped_view(plan, f.camera_to_world);
  const backbone::FeatureSize fs_ = net->feature_size(plan.height, plan.width);
  ASSERT_EQ(fs_.width, view.cells_x());
  ASSERT_EQ(fs_.height, view.cells_y());
  const uint32_t cells = view.cells(), C = net->channels();
  const size_t px = size_t(plan.width) * plan.height;
  gpu::Buffer src = nn::upload_image(ctx(), img);
  gpu::Buffer gray = ctx().create_buffer(px * 4, "gray"), validity = ctx().create_buffer(px * 4, "validity");
  gpu::Buffer features = ctx().create_buffer(size_t(C) * cells * nn::dtype_bytes(act), "features");
  gpu::Buffer mask = ctx().create_buffer(size_t(cells) * 4, "mask");
  const SamplingKey key = mapping::sampling_key(7, fi, 0);
  mapping::FocusMaskArgs fa;
  fa.points = &seeds;
  fa.model_image = match.model_image_of_frame[fi];
  fa.sampling.radius = 9.0;
  fa.view = view;
  fa.validity = {&validity};
  fa.mask = {&mask};
  gpu::Stream s(ctx());
  nn::warp_to_gray(s, src, plan, net->gray_conversion(), img.mean_gray, {&gray}, {&validity});
  net->forward(s, {&gray}, plan.height, plan.width, {&features});
  mapping::focus_mask(s, fa);
  buf.record_visit(s, {view, {&features}, act, {&mask}, 100, key});
  s.submit();
  const mapping::VisitStats st = buf.commit_visit();

  std::vector<uint32_t> got_mask(cells);
  ctx().download(mask, got_mask.data(), cells * 4);
  const auto want_mask = cpu_reference::focus_mask(cpu_reference::seed_points(model, mapping::SeedMode::Observed, fa.model_image),
                                                  view, 9.0, download(validity, px), mapping::SamplingMode::Focus);
  uint32_t allowed = 0;
  for (uint32_t c = 0; c < cells; ++c) {
    allowed += got_mask[c];
    if (!want_mask.ambiguous[c]) {
      ASSERT_EQ(got_mask[c], want_mask.mask[c]) << "cell " << c;
    }
  }
  std::printf("[ sample  ] %ux%u warped, %u cells, %u allowed (%.1f%%), %u written\n", plan.width, plan.height, cells,
              allowed, 100.0 * allowed / cells, st.written);
  EXPECT_EQ(st.allowed, allowed);
  const auto drawn = cpu_reference::sample_cells(got_mask, 100, key);
  ASSERT_EQ(st.written, drawn.size());
  ASSERT_EQ(buf.size(), drawn.size());
  ASSERT_GT(drawn.size(), 0u);
  const std::vector<float> feat = download(features, size_t(C) * cells, act);
  const mapping::BufferChunk& ch = buf.chunk(0);
  const std::vector<float> got = download(ch.buffer, size_t(st.written) * C, act);  // features come first
  std::vector<uint32_t> t(size_t(st.written) * mapping::kTargetWords);
  ctx().download(ch.buffer, t.data(), t.size() * 4, ch.targets_offset);
  std::vector<float> pix(size_t(st.written) * 2);
  for (size_t i = 0; i < st.written; ++i) std::memcpy(&pix[2 * i], &t[i * mapping::kTargetWords], 8);
  for (size_t i = 0; i < drawn.size(); ++i) {
    const uint32_t cell = drawn[i];
    ASSERT_EQ(pix[2 * i], float(8 * (cell % view.cells_x()) + 4));
    ASSERT_EQ(pix[2 * i + 1], float(8 * (cell / view.cells_x()) + 4));
    for (uint32_t k = 0; k < C; ++k) ASSERT_EQ(got[i * C + k], feat[size_t(k) * cells + cell]) << i << " " << k;
  }
}

}  // namespace focustune::test
