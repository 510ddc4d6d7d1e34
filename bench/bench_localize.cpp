// Per-query latency of `focustune localize` / `eval` at 640x480 (issue 5): one real redkitchen
// photo through the Localizer (warp + backbone + head in one submit, then RANSAC on the host) with
// ACE's reference head (XFeat, width 512, the shapes of a full-size map) and with a 128-wide head
// (the CI budget's maps). Counters split the time into backbone, head and RANSAC, plus frames/s.
#include "bench_common.h"
#include "common/error.h"
#include "common/shared_data.h"
#include "image/image.h"
#include "io/image_file.h"
#include "localize/localizer.h"
#include "jobs/head_sources.h"

namespace focustune::bench {
namespace {

void localize_frame(benchmark::State& state, uint32_t head_width) {
  std::string head, weights, image;
  try {
    head = find_shared_file("reference/ace-xfeat-uniform/head.pt");
    weights = find_shared_file("weights/xfeat/xfeat.onnx");
    image = find_shared_file("data/7scenes_redkitchen/test/rgb/frame-000100.color.jpg");
  } catch (const Error& e) {
    state.SkipWithError((std::string("SHARED DATA MISSING: ") + e.what()).c_str());
    return;
  }
  localize::HeadSource source = jobs::head_source_from_ace_head(head, "xfeat");
  jobs::choose_backbone_weights(source, "", [&] { return weights; });
  if (head_width != source.heads[0].spec.width) {
    head::HeadSpec spec = source.heads[0].spec;
    spec.width = head_width;
    const Eigen::Vector3d mean = source.heads[0].mean;
    source.heads[0] = head::init_head(spec, 1);
    source.heads[0].mean = mean;
  }
  localize::Localizer localizer(context(), source);
  const image::RgbaImage img = io::load_image(image);
  const geometry::Intrinsics K{525, 525, 320, 240};
  localizer.localize(img, K);  // creates the pipelines (seconds on lavapipe): not a query's cost
  double bb = 0, hd = 0, rs = 0;
  for (auto _ : state) {
    const localize::Localization l = localizer.localize(img, K);
    bb += l.backbone_ms;
    hd += l.head_ms;
    rs += l.ransac_ms;
    benchmark::DoNotOptimize(l.camera_to_world);
  }
  const double n = double(std::max<int64_t>(state.iterations(), 1));
  state.counters["ms_backbone"] = bb / n;
  state.counters["ms_head"] = hd / n;
  state.counters["ms_ransac"] = rs / n;
  state.counters["fps"] = 1000.0 * n / (bb + hd + rs);
}

BENCHMARK_CAPTURE(localize_frame, w512, 512u)->Name("localize_640x480_head512/focustune")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(localize_frame, w128, 128u)->Name("localize_640x480_head128/focustune")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

}  // namespace
}  // namespace focustune::bench
