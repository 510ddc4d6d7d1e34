// `focustune info MAP`: what a map holds, without a GPU.
#include <sys/stat.h>

#include <cinttypes>
#include <cstdio>

#include "cli/common.h"
#include "map/map_file.h"

namespace focustune::cli {

int cmd_info(const GlobalOptions&, const std::string& path) {
  const map::Map m = map::read_map(path);
  struct stat st {};
  ::stat(path.c_str(), &st);
  const head::HeadSpec& s = m.clusters[0].spec;
  std::printf("map            %s (%lld bytes, format version %u)\n", path.c_str(), static_cast<long long>(st.st_size),
              map::kMapVersion);
  std::printf("backbone       %s (weights hash %016" PRIx64 "), images %u rows high, gray = %s\n", m.backbone.c_str(),
              m.backbone_hash, m.image_height, m.gray_mode.c_str());
  if (m.embedded_backbone) {
    size_t values = 0;
    for (const weights::ConvLayer& l : m.embedded_backbone->weights->layers) values += l.weight.data.size() + l.bias.data.size();
    std::printf("               embedded: %zu layers, %zu weights in %s (%zu bytes); needs no weights file\n",
                m.embedded_backbone->weights->layers.size(), values, m.embedded_backbone->fp16 ? "fp16" : "fp32",
                values * (m.embedded_backbone->fp16 ? 2 : 4));
  } else {
    std::printf("               not embedded: localizing needs the %s weights file\n", m.backbone.c_str());
  }
  std::printf("head           %u -> %u%s, %u residual block(s), %s output, %zu parameters per head (fp16)\n",
              s.in_channels, s.width, s.has_skip_projection() ? " (projected skip)" : "", s.blocks,
              s.homogeneous ? "homogeneous" : "3-d", m.clusters[0].parameter_count());
  if (s.has_tail())
    std::printf("               tuned backbone tail in front: %u -> %u -> %u (tail.0, tail.1)\n", s.tail_inputs,
                s.in_channels, s.in_channels);
  if (s.homogeneous)
    std::printf("               scale clamp [%g, %g], softplus beta %.6g\n", s.min_scale, s.max_scale, s.beta());
  std::printf("clusters       %zu\n", m.clusters.size());
  for (size_t i = 0; i < m.clusters.size(); ++i) {
    std::printf("  %-3zu mean (%.4f, %.4f, %.4f)", i, m.clusters[i].mean.x(), m.clusters[i].mean.y(),
                m.clusters[i].mean.z());
    if (i < m.views.size()) std::printf(", %zu mapping views (%u-d)", m.views[i].frames(), m.views[i].dims);
    std::printf("\n");
  }
  if (m.clusters.size() > 1 && m.views.empty())
    std::printf("               no mapping views: every query runs every head\n");
  for (const auto& [k, v] : m.metadata) std::printf("%-14s %s\n", k.c_str(), v.c_str());
  return kExitOk;
}

}  // namespace focustune::cli
