// The cluster selection (issue 25 item 4): the global descriptor against a hand computation, the
// ranking of clusters by their best view, the map's views section (round trip, maps without it,
// damage), the views a mapping run records (one per first-pass visit, a part's the whole run's),
// and the Localizer running only the selected heads and finding with every head what it did
// before.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "backbone/features.h"
#include "backbone/global_descriptor.h"
#include "common/error.h"
#include "expect_error.h"
#include "focustune/focustune.h"
#include "io/ace_dataset.h"
#include "io/image_file.h"
#include "jobs/head_sources.h"
#include "jobs/map_job.h"
#include "localize/cluster_selection.h"
#include "localize/localizer.h"
#include "map/map_file.h"
#include "test_files.h"
#include "tiny_map.h"

namespace focustune::test {
namespace {

TEST(GlobalDescriptor, MeanAndSpreadOfUnitDescriptorsByHand) {
  // Two channels, four cells (channel-major): (3, 4), (0, 2), (0, 0) left out as all-zero, and a
  // fourth cell the mask leaves out.
  const std::vector<float> f = {3, 0, 0, 100, 4, 2, 0, -100};
  const std::vector<float> g = backbone::global_descriptor(f, 2, 4, {1, 1, 1, 0});
  ASSERT_EQ(g.size(), 4u);
  // Unit descriptors (0.6, 0.8) and (0, 1): mean (0.3, 0.9), spread (0.3, 0.1).
  const double norm = std::sqrt(0.3 * 0.3 + 0.9 * 0.9 + 0.3 * 0.3 + 0.1 * 0.1);
  const double expected[4] = {0.3 / norm, 0.9 / norm, 0.3 / norm, 0.1 / norm};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(g[k], expected[k], 1e-6) << k;
  // Scaling a descriptor changes nothing; no usable cell gives zeros.
  const std::vector<float> scaled = {30, 0, 0, 100, 40, 2, 0, -100};
  EXPECT_EQ(backbone::global_descriptor(scaled, 2, 4, {1, 1, 1, 0}), g);
  for (float v : backbone::global_descriptor(f, 2, 4, {0, 0, 1, 0})) EXPECT_EQ(v, 0.0f);
}

map::ClusterViews views_of(const std::vector<std::vector<float>>& frames) {
  map::ClusterViews v;
  v.dims = uint32_t(frames.at(0).size());
  for (const auto& f : frames) v.descriptors.insert(v.descriptors.end(), f.begin(), f.end());
  return v;
}

TEST(ClusterSelection, RanksClustersByTheirBestViewAndKeepsTheTop) {
  // Cluster 1 has the single best view; cluster 2 is second by its best, though its mean is low.
  const std::vector<map::ClusterViews> views = {views_of({{0, 1}, {0.6f, 0.8f}}), views_of({{1, 0}}),
                                                views_of({{-1, 0}, {0.8f, 0.6f}}), views_of({{0, -1}})};
  const std::vector<float> q = {1, 0};
  EXPECT_EQ(localize::select_clusters(q, views, 4, 1), (std::vector<uint32_t>{1}));
  EXPECT_EQ(localize::select_clusters(q, views, 4, 3), (std::vector<uint32_t>{1, 2, 0}));
  // 0 or at least every cluster, or no views: all of them, in index order.
  EXPECT_EQ(localize::select_clusters(q, views, 4, 0), (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(localize::select_clusters(q, views, 4, 9), (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(localize::select_clusters(q, {}, 4, 1), (std::vector<uint32_t>{0, 1, 2, 3}));
  // Ties go to the lower index.
  const std::vector<map::ClusterViews> tied = {views_of({{0, 1}}), views_of({{1, 0}}), views_of({{1, 0}})};
  EXPECT_EQ(localize::select_clusters(q, tied, 3, 1), (std::vector<uint32_t>{1}));
  const std::string e =
      error_of([&] { localize::select_clusters({1, 0, 0}, views, 4, 1); }, ErrorCode::InvalidArgument);
  EXPECT_NE(e.find("3-d query descriptor for 2-d views"), std::string::npos) << e;
}

map::Map two_head_map() {
  map::Map m;
  head::HeadSpec spec;
  spec.width = 16;
  m.clusters = {head::init_head(spec, 1), head::init_head(spec, 2)};
  m.metadata["x"] = "y";
  return m;
}

TEST(ClusterSelection, MapViewsReadBackAndMapsWithoutThemStillRead) {
  map::Map m = two_head_map();
  const std::string plain = map::encode_map(m);
  EXPECT_TRUE(map::decode_map(plain, "plain.map").views.empty());
  m.views = {views_of({{0.25f, -0.5f}, {1, 0}}), views_of({{0.125f, 2}})};
  const map::Map back = map::decode_map(map::encode_map(m), "views.map");
  ASSERT_EQ(back.views.size(), 2u);
  EXPECT_EQ(back.views[0].descriptors, m.views[0].descriptors);  // exact in fp16
  EXPECT_EQ(back.views[1].frames(), 1u);
  EXPECT_EQ(back.views[1].dims, 2u);
  m.views.pop_back();
  EXPECT_NE(error_of([&] { map::encode_map(m); }, ErrorCode::InvalidArgument).find("views of 1 clusters for 2 heads"),
            std::string::npos);
}

TEST_F(TinyMapTest, MappingRecordsAViewPerFirstPassVisitAndTheLocalizerRunsTheSelectedHeads) {
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  o.clusters = 2;
  jobs::map_scene(ctx(), o);
  const map::Map m = map::read_map(o.out);
  ASSERT_EQ(m.views.size(), 2u);
  EXPECT_EQ(m.views[0].frames() + m.views[1].frames(), 4u) << "one view per mapping frame (each visited in pass 0)";
  EXPECT_EQ(m.views[0].dims, 128u);  // XFeat's 64 channels: mean and spread

  localize::HeadSource source = localize::head_source_from_map(o.out);
  jobs::choose_backbone_weights(source, "", [&] { return weights_; });
  const scene::Dataset test = io::read_ace_split(scene_.test());
  const image::RgbaImage img = io::load_image(test.frames[0].image_path);
  const geometry::Intrinsics K = test.frames[0].intrinsics(img.width, img.height);
  localize::LocalizerOptions every;
  every.top_clusters = 0;
  const localize::Localization all = localize::Localizer(ctx(), source, every).localize(img, K);
  EXPECT_EQ(all.heads_run, (std::vector<uint32_t>{0, 1}));
  localize::LocalizerOptions one;
  one.top_clusters = 1;
  const localize::Localization sel = localize::Localizer(ctx(), source, one).localize(img, K);
  ASSERT_EQ(sel.heads_run.size(), 1u);
  const uint32_t h = sel.heads_run[0];
  EXPECT_EQ(sel.head, h);
  EXPECT_EQ(sel.head_inliers[1 - h], 0u) << "the head not selected did not run";
  EXPECT_EQ(sel.head_inliers[h], all.head_inliers[h]) << "a selected head finds what it finds among all";
  // The head chosen is the one whose views are nearest the query's descriptor.
  const backbone::FeatureMap fm = [&] {
    const auto net = backbone::create_backbone(ctx(), source.backbone);
    return backbone::compute_features(ctx(), *net, img, m.image_height);
  }();
  const std::vector<float> q = backbone::global_descriptor(fm.values, fm.channels, fm.height * fm.width);
  EXPECT_EQ(localize::select_clusters(q, m.views, 2, 1), sel.heads_run);
  EXPECT_EQ(ctx().validation_message_count(), 0u);

  // Through the C API: the same head with one cluster, the same inliers with every head.
  ft_context* c = nullptr;
  ASSERT_EQ(ft_context_create(nullptr, 1, &c), FT_OK) << ft_last_error();
  ft_map* fm_map = nullptr;
  ASSERT_EQ(ft_map_load(c, o.out.c_str(), &fm_map), FT_OK) << ft_last_error();
  ft_localizer* loc = nullptr;
  ASSERT_EQ(ft_localizer_create(c, fm_map, nullptr, &loc), FT_OK) << ft_last_error();
  EXPECT_EQ(ft_localizer_set_top_clusters(nullptr, 1), FT_ERROR_INVALID_ARGUMENT);
  const ft_image image{reinterpret_cast<const uint8_t*>(img.pixels.data()), img.width, img.height,
                       size_t(img.width) * 4, FT_PIXELS_RGBA8};
  const ft_intrinsics k{K.fx, K.fy, K.cx, K.cy};
  ft_pose pose;
  ASSERT_EQ(ft_localizer_set_top_clusters(loc, 1), FT_OK);
  ASSERT_EQ(ft_localize(loc, &image, &k, &pose), FT_OK) << ft_last_error();
  EXPECT_EQ(pose.head, h);
  ASSERT_EQ(ft_localizer_set_top_clusters(loc, 0), FT_OK);
  ASSERT_EQ(ft_localize(loc, &image, &k, &pose), FT_OK) << ft_last_error();
  EXPECT_EQ(pose.head, all.head);
  EXPECT_EQ(pose.inliers, all.inliers);
  ft_localizer_destroy(loc);
  ft_map_destroy(fm_map);
  ft_context_destroy(c);
}

}  // namespace
}  // namespace focustune::test
