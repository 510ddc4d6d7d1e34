#pragma once
// One query image to one camera pose (docs/method.md#localization): image -> backbone features ->
// the heads' scene coordinates -> RANSAC per head -> the pose of the head with the most inliers
// (the ensemble rule). With many clusters only the heads of the clusters whose mapping views
// look most like the query run (cluster_selection.h, LocalizerOptions::top_clusters). `focustune localize`, `focustune eval` and the C API all go
// through here.
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "backbone/backbone.h"
#include "geometry/camera.h"
#include "gpu/context.h"
#include "head/head_spec.h"
#include "map/map_file.h"
#include "image/gray_conversion.h"
#include "image/image.h"
#include "pose/ransac.h"

namespace focustune::localize {

class HeadInference;

// Everything that fixes what the heads expect as input.
struct HeadSource {
  std::vector<head::HeadParams> heads;  // one per cluster, all on the same backbone features
  // The backbone and its weights (in_memory): a map's embedded copy, or a file the tools read.
  backbone::BackboneOptions backbone;
  bool embedded_weights = false;  // in_memory is the map's own copy (maybe fp16-rounded: no hash check)
  // Grayscale conversion the heads were trained with; unset: the backbone's own. ACE's XFeat
  // reference head needs Luma (its loader's grayscale); offset and scale stay the backbone's.
  std::optional<image::GrayMode> gray;
  // The backbone weights' hash the heads were trained with (a map records it); a mismatch is an
  // error, because a head is meaningless on other features. Unset for ACE's head files.
  std::optional<uint64_t> backbone_hash;
  uint32_t height = 480;  // rows of the images the heads were trained on
  std::string origin;     // the file(s) it came from, for messages
  std::vector<map::ClusterViews> views;  // per head, its mapping views; empty: no selection
  // The RANSAC the heads' budget was chosen with (map metadata query_hypotheses / query_threshold,
  // `map --query-hypotheses/--query-threshold`); 0: none recorded (ACE's head files never have one).
  uint32_t query_hypotheses = 0;
  double query_threshold_px = 0;
  double query_refine_threshold_px = 0;  // query_refine_threshold
};

// A focustune map: its heads, backbone name and hash (and weights, when embedded), gray conversion
// and mapping height. A map without embedded weights leaves backbone.in_memory empty: the tools
// read a weights file into it (jobs/head_sources.h).
HeadSource head_source_from_map(const std::string& map_path);
// The same from a map in memory (just made, say); `origin` names it in messages.
HeadSource head_source_from_map(map::Map map, const std::string& origin);

// The clusters a query runs by default, of a map with views: chosen on redkitchen's validation
// folds (docs/clusters.md#selection): one cluster lost 1.6 points within 10 cm / 5 deg against
// every head (queries between two clusters need both), two were level with every head at 1.3x a
// one-head map's query, three gained 0.6 points at 1.7x.
constexpr uint32_t kDefaultTopClusters = 2;

// RANSAC options whose hypotheses and threshold_px are 0 and refine_threshold_px -1, which a
// Localizer resolves with query_ransac: the map's where it records them, else DSAC*'s
// (pose::RansacOptions' defaults).
pose::RansacOptions ransac_from_the_map();
pose::RansacOptions query_ransac(const pose::RansacOptions& asked, const HeadSource& source);

struct LocalizerOptions {
  uint32_t height = 0;  // rows the query is resized to; 0: the source's height
  pose::RansacOptions ransac = ransac_from_the_map();
  // Run only the heads of this many clusters, those whose mapping views are nearest the query;
  // 0: every head (as do maps without views).
  uint32_t top_clusters = kDefaultTopClusters;
};

struct Localization {
  bool success = false;  // RANSAC's verdict for the chosen head (enough inliers)
  // Camera-to-world, OpenCV axes, in the frame of the original image (a resize does not change
  // it). NaN when no head found any hypothesis.
  geometry::Pose camera_to_world = geometry::Pose::Constant(std::numeric_limits<double>::quiet_NaN());
  uint32_t inliers = 0;
  uint32_t head = 0;                  // index of the chosen head
  std::vector<uint32_t> head_inliers;  // per head (0 for the heads that did not run)
  std::vector<uint32_t> heads_run;     // the heads that ran, the selection's best first
  pose::RansacStats ransac;           // of the chosen head
  geometry::Intrinsics intrinsics;    // of the resized query image RANSAC worked in
  uint32_t width = 0, height = 0;     // of the resized query image
  // The chosen head's scene coordinates, cells_x * cells_y world points (x, y, z) row-major;
  // cell (x, y) belongs to pixel (8x + 4, 8y + 4) of the resized image. For pictures and checks.
  std::vector<double> scene_coordinates;
  uint32_t cells_x = 0, cells_y = 0;
  double backbone_ms = 0;  // device time of warp + backbone (wall time without timestamps)
  double head_ms = 0;      // the selection, the device time of the heads run, and the downloads
  double ransac_ms = 0;    // host time of RANSAC over all heads
};

class Localizer {
 public:
  // Creates the backbone and uploads the heads. Error(InvalidArgument) when there is no head, the
  // weights' hash differs from the map's, or the heads' input size differs from the backbone's.
  Localizer(gpu::Context& ctx, const HeadSource& source, const LocalizerOptions& options = {});
  ~Localizer();

  // `K` belongs to `image` as given (any size; it is scaled with the resize). Data-dependent
  // failures only set success = false; Error(InvalidArgument) for unusable intrinsics or an image
  // that resizes to nothing.
  Localization localize(const image::RgbaImage& image, const geometry::Intrinsics& K);

  size_t heads() const { return heads_.size(); }
  void set_top_clusters(uint32_t top) { options_.top_clusters = top; }  // LocalizerOptions::top_clusters
  uint32_t height() const { return height_; }
  const pose::RansacOptions& ransac() const { return options_.ransac; }  // resolved (query_ransac)
  const backbone::Backbone& backbone() const { return *net_; }

 private:
  gpu::Context& ctx_;
  LocalizerOptions options_;
  uint32_t height_;
  std::unique_ptr<backbone::Backbone> net_;
  image::GrayConversion gray_;
  std::vector<std::unique_ptr<HeadInference>> heads_;
  std::vector<map::ClusterViews> views_;
  gpu::Buffer gray_buf_, mask_buf_, features_;
};

}  // namespace focustune::localize
