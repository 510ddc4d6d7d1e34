// The RANSAC a map's queries use: the settings its budget recorded (`map --query-hypotheses /
// --query-threshold / --query-refine-threshold`, issue 24), unless the query asks for others,
// else DSAC*'s.
#include <gtest/gtest.h>

#include <string>

#include "common/error.h"
#include "expect_error.h"
#include "jobs/head_sources.h"
#include "jobs/map_job.h"
#include "localize/localizer.h"
#include "map/map_file.h"
#include "mapping/map_settings.h"
#include "tiny_map.h"

namespace focustune::test {
namespace {

TEST(QueryRansac, TheQuerysOwnThenTheMapsThenDsacs) {
  localize::HeadSource none, recorded;
  recorded.query_hypotheses = 1024;
  recorded.query_threshold_px = 30;
  recorded.query_refine_threshold_px = 10;
  const pose::RansacOptions unset = localize::ransac_from_the_map();
  EXPECT_EQ(unset.hypotheses, 0u);
  EXPECT_EQ(unset.threshold_px, 0.0);
  EXPECT_EQ(unset.refine_threshold_px, -1.0);

  const pose::RansacOptions dsac = localize::query_ransac(unset, none);
  EXPECT_EQ(dsac.hypotheses, 64u);
  EXPECT_EQ(dsac.threshold_px, 10.0);
  EXPECT_EQ(dsac.max_error_px, 100.0);
  EXPECT_EQ(dsac.refine_threshold_px, 0.0);

  const pose::RansacOptions map = localize::query_ransac(unset, recorded);
  EXPECT_EQ(map.hypotheses, 1024u);
  EXPECT_EQ(map.threshold_px, 30.0);
  EXPECT_EQ(map.max_error_px, 100.0);
  EXPECT_EQ(map.refine_threshold_px, 10.0);
  EXPECT_EQ(map.seed, dsac.seed);

  pose::RansacOptions asked = unset;
  asked.hypotheses = 256;  // one flag given: the other still comes from the map
  const pose::RansacOptions mixed = localize::query_ransac(asked, recorded);
  EXPECT_EQ(mixed.hypotheses, 256u);
  EXPECT_EQ(mixed.threshold_px, 30.0);
  EXPECT_EQ(mixed.refine_threshold_px, 10.0);
  asked.refine_threshold_px = 0;  // off, though the map has one
  EXPECT_EQ(localize::query_ransac(asked, recorded).refine_threshold_px, 0.0);
  asked.threshold_px = 250;  // beyond the error clamp: the clamp follows
  const pose::RansacOptions wide = localize::query_ransac(asked, recorded);
  EXPECT_EQ(wide.threshold_px, 250.0);
  EXPECT_EQ(wide.max_error_px, 250.0);
}

TEST(QueryRansac, MapsRecordThemOnlyWhenSet) {
  mapping::MapOptions o;
  auto meta = mapping::recorded_settings(o, settings::kMapMetadata);
  EXPECT_EQ(meta.count("query_hypotheses"), 0u) << "maps without them stay as they were";
  EXPECT_EQ(meta.count("query_threshold"), 0u);
  EXPECT_EQ(meta.count("query_refine_threshold"), 0u);
  o.query.hypotheses = 1024;
  o.query.threshold_px = 30;
  o.query.refine_threshold_px = 10;
  meta = mapping::recorded_settings(o, settings::kMapMetadata);
  EXPECT_EQ(meta["query_hypotheses"], "1024");
  EXPECT_EQ(meta["query_threshold"], "30");
  EXPECT_EQ(meta["query_refine_threshold"], "10");
  EXPECT_EQ(mapping::recorded_settings(o, settings::kPlan).count("query_threshold"), 1u) << "parts of a plan agree";
}

TEST_F(TinyMapTest, TheMapsQuerySettingsReachTheLocalizerAndTheQuerysOwnWin) {
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  o.query.hypotheses = 256;
  o.query.threshold_px = 20;
  o.query.refine_threshold_px = 8;
  jobs::map_scene(ctx(), o);
  map::Map m = map::read_map(o.out);
  EXPECT_EQ(m.metadata.at("query_hypotheses"), "256");
  EXPECT_EQ(m.metadata.at("query_threshold"), "20");

  localize::HeadSource source = localize::head_source_from_map(o.out);
  jobs::choose_backbone_weights(source, "", [&] { return weights_; });
  EXPECT_EQ(source.query_hypotheses, 256u);
  EXPECT_EQ(source.query_threshold_px, 20.0);
  {
    localize::Localizer loc(ctx(), source);
    EXPECT_EQ(loc.ransac().hypotheses, 256u);
    EXPECT_EQ(loc.ransac().threshold_px, 20.0);
    EXPECT_EQ(loc.ransac().refine_threshold_px, 8.0);
  }
  localize::LocalizerOptions own;
  own.ransac.hypotheses = 64;
  {
    localize::Localizer loc(ctx(), source, own);
    EXPECT_EQ(loc.ransac().hypotheses, 64u);
    EXPECT_EQ(loc.ransac().threshold_px, 20.0);
  }

  // A value the reader would misread names the map and the key.
  m.metadata["query_threshold"] = "20px";
  EXPECT_NE(error_of([&] { localize::head_source_from_map(m, "odd.map"); }, ErrorCode::Format)
                .find("odd.map: map metadata 'query_threshold' is '20px'"),
            std::string::npos);
  m.metadata["query_threshold"] = "20";
  m.metadata["query_hypotheses"] = "2.5";
  EXPECT_NE(error_of([&] { localize::head_source_from_map(m, "odd.map"); }, ErrorCode::Format).find("query_hypotheses"),
            std::string::npos);
  EXPECT_EQ(ctx().validation_message_count(), 0u);
}

}  // namespace
}  // namespace focustune::test
