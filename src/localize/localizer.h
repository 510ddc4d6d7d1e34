#pragma once
// One query image to one camera pose (docs/method.md#localization): image -> backbone features ->
// every head's scene coordinates (one submit) -> RANSAC per head -> the pose of the head with the
// most inliers (the ensemble rule). `focustune localize`, `focustune eval` and the C API all go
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
#include "image/gray_conversion.h"
#include "image/image.h"
#include "pose/ransac.h"

namespace focustune::localize {

class HeadInference;

// Everything that fixes what the heads expect as input.
struct HeadSource {
  std::vector<head::HeadParams> heads;  // one per cluster, all on the same backbone features
  // A map with embedded weights fills in `in_memory`; otherwise the caller fills in the weights
  // file (and activation storage). use_weights_file() switches to a file.
  backbone::BackboneOptions backbone;
  // Grayscale conversion the heads were trained with; unset: the backbone's own. ACE's XFeat
  // reference head needs Luma (its loader's grayscale); offset and scale stay the backbone's.
  std::optional<image::GrayMode> gray;
  // The backbone weights' hash the heads were trained with (a map records it); a mismatch is an
  // error, because a head is meaningless on other features. Unset for ACE's head files.
  std::optional<uint64_t> backbone_hash;
  uint32_t height = 480;  // rows of the images the heads were trained on
  std::string origin;     // the file(s) it came from, for messages
};

// A focustune map: its heads, backbone name and hash (and weights, when embedded), gray conversion
// and mapping height.
HeadSource head_source_from_map(const std::string& map_path);

// The weights a localizer uses: `given` when not empty (the user's choice wins, checked against
// the map's hash), else the map's embedded ones, else `fallback()` (the default file). Drops the
// embedded copy when a file is used.
void choose_backbone_weights(HeadSource& source, const std::string& given,
                             const std::function<std::string()>& fallback);
// The rows ACE's code maps and queries at (its image_height), so the rows its heads expect.
constexpr uint32_t kAceHeadHeight = 480;

// ACE's head.pt (a single head), trained at kAceHeadHeight rows on luma gray; the backbone is the
// caller's.
HeadSource head_source_from_ace_head(const std::string& head_path, const std::string& backbone_name);

struct LocalizerOptions {
  uint32_t height = 0;  // rows the query is resized to; 0: the source's height
  pose::RansacOptions ransac;
};

struct Localization {
  bool success = false;  // RANSAC's verdict for the chosen head (enough inliers)
  // Camera-to-world, OpenCV axes, in the frame of the original image (a resize does not change
  // it). NaN when no head found any hypothesis.
  geometry::Pose camera_to_world = geometry::Pose::Constant(std::numeric_limits<double>::quiet_NaN());
  uint32_t inliers = 0;
  uint32_t head = 0;                  // index of the chosen head
  std::vector<uint32_t> head_inliers;  // per head
  pose::RansacStats ransac;           // of the chosen head
  geometry::Intrinsics intrinsics;    // of the resized query image RANSAC worked in
  uint32_t width = 0, height = 0;     // of the resized query image
  // The chosen head's scene coordinates, cells_x * cells_y world points (x, y, z) row-major;
  // cell (x, y) belongs to pixel (8x + 4, 8y + 4) of the resized image. For pictures and checks.
  std::vector<double> scene_coordinates;
  uint32_t cells_x = 0, cells_y = 0;
  double backbone_ms = 0;  // device time of warp + backbone (wall time without timestamps)
  double head_ms = 0;      // device time of all heads plus the download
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
  uint32_t height() const { return height_; }
  const backbone::Backbone& backbone() const { return *net_; }

 private:
  gpu::Context& ctx_;
  LocalizerOptions options_;
  uint32_t height_;
  std::unique_ptr<backbone::Backbone> net_;
  image::GrayConversion gray_;
  std::vector<std::unique_ptr<HeadInference>> heads_;
  gpu::Buffer gray_buf_, mask_buf_, features_;
};

}  // namespace focustune::localize
