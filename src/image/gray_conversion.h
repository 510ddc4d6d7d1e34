#pragma once
// How a backbone wants its input: RGB turned gray (the mean of R, G, B for XFeat; ITU-R 601 luma
// for ACE's encoder and its heads), then normalised as (gray - offset) * scale. The warp kernel
// (nn/ops/image_warp.h) applies it; maps record the mode.
#include <optional>
#include <string>
#include <vector>

namespace focustune::image {

enum class GrayMode { MeanRgb, Luma };

// "mean" and "luma": how maps and the command name the modes.
inline const char* gray_mode_name(GrayMode m) { return m == GrayMode::Luma ? "luma" : "mean"; }
inline const std::vector<std::string>& gray_mode_names() {
  static const std::vector<std::string> names = {gray_mode_name(GrayMode::MeanRgb), gray_mode_name(GrayMode::Luma)};
  return names;
}
inline std::optional<GrayMode> gray_mode_from_name(const std::string& name) {
  for (GrayMode m : {GrayMode::MeanRgb, GrayMode::Luma})
    if (name == gray_mode_name(m)) return m;
  return std::nullopt;
}

struct GrayConversion {
  GrayMode mode = GrayMode::MeanRgb;
  float offset = 0.0f;  // output = (gray - offset) * scale: ACE's (g - 0.4) / 0.25
  float scale = 1.0f;
};

}  // namespace focustune::image
