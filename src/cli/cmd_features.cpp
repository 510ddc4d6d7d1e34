// `focustune features`: one image's descriptor map as a NumPy .npy (C x H x W, float32), for
// users who inspect features and for tests that compare against PyTorch.
#include <chrono>
#include <cstdio>

#include "backbone/features.h"
#include "cli/common.h"
#include "common/stopwatch.h"
#include "io/backbone_weights_file.h"
#include "io/image_file.h"
#include "storage/npy.h"

namespace focustune::cli {

int cmd_features(const GlobalOptions& g, const FeaturesOptions& o) {
  // Read the input before anything else, so a bad file is reported first.
  const image::RgbaImage img = io::load_image(o.image);
  backbone::BackboneOptions bo = o.backbone;
  bo.weights = backbone_weights(g, bo.name, bo.weights);

  gpu::Context ctx(context_options(g));
  bo.in_memory = io::load_backbone_weights(bo.name, bo.weights);
  auto net = backbone::create_backbone(ctx, bo);
  const auto t0 = std::chrono::steady_clock::now();
  backbone::FeatureMap map = backbone::compute_features(ctx, *net, img, o.height);
  const double ms = ms_since(t0);
  if (o.normalize) backbone::l2_normalize_descriptors(map);
  storage::write_npy(o.out, {map.channels, map.height, map.width}, map.values);
  if (!g.quiet)
    std::printf("%s features %ux%ux%u (image %ux%u, %s activations) in %.1f ms -> %s\n", net->name().c_str(),
                map.channels, map.height, map.width, map.image_width, map.image_height,
                net->feature_dtype() == nn::DType::F16 ? "fp16" : "fp32", ms, o.out.c_str());
  print_profile(ctx, g);
  return kExitOk;
}

}  // namespace focustune::cli
