#pragma once
// How a backbone wants its input: RGB turned gray (the mean of R, G, B for XFeat; ITU-R 601 luma
// for ACE's encoder and its heads), then normalised as (gray - offset) * scale. The warp kernel
// (nn/ops/image_warp.h) applies it; maps record the mode.
namespace focustune::image {

enum class GrayMode { MeanRgb, Luma };

struct GrayConversion {
  GrayMode mode = GrayMode::MeanRgb;
  float offset = 0.0f;  // output = (gray - offset) * scale: ACE's (g - 0.4) / 0.25
  float scale = 1.0f;
};

}  // namespace focustune::image
