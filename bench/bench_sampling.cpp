// One visit of the buffer fill after the backbone: FocusTune mask (1141 seed points, the
// redkitchen mean, at radius 5 on 80 x 60 cells), the draw of 1024 cells and the copy of their
// 64-d fp16 features into the training buffer, including the submit and the read-back of the
// count. Rows "focus_sample_640x480/focustune" (Vulkan) and ".../cpu" (the same steps on one
// host thread: scatter, compaction, draws with the shared generator, copies). This is not
// floating-point work: the "GFLOPS" counter counts copied feature values, the same for both, so
// the ratio column is the speed ratio and the ms column is what matters.
#include <Eigen/Geometry>
#include <cmath>
#include <algorithm>
#include <cstring>
#include <iostream>
#include <memory>
#include <vector>

#include "bench_common.h"
#include "common/half.h"
#include "common/numeric.h"
#include "common/random32.h"
#include "mapping/focus_mask.h"
#include "mapping/sample_cells.h"
#include "mapping/training_buffer.h"
#include "nn/dtype.h"
#include "nn/tensor_io.h"

namespace focustune::bench {
namespace {

constexpr uint32_t kW = 640, kH = 480, kC = 64, kSeeds = 1141, kSamples = 1024;

struct Scene {
  mapping::CameraView view;
  scene::SfmModel model;
};

Scene make_scene() {
  Scene s;
  s.view.width = kW;
  s.view.height = kH;
  s.view.K = {525, 525, 320, 240};
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, -0.1).normalized()).toRotationMatrix();
  s.view.camera_from_world.leftCols<3>() = r;
  s.view.camera_from_world.col(3) = Eigen::Vector3d(0.2, -0.1, 0.4);
  const auto u = random_vector(3 * kSeeds, 5, 0.0f, 1.0f);
  s.model.images.resize(1);
  for (uint32_t i = 0; i < kSeeds; ++i) {
    // Pixels over the frame (a few just outside), depths 1-4 m.
    const double px = u[3 * i] * (kW + 20.0) - 10.0, py = u[3 * i + 1] * (kH + 20.0) - 10.0, z = 1 + 3 * u[3 * i + 2];
    const Eigen::Vector3d c((px - 320) / 525 * z, (py - 240) / 525 * z, z);
    s.model.points.push_back(r.transpose() * (c - s.view.camera_from_world.col(3)));
    s.model.images[0].observed_points.push_back(i);
  }
  return s;
}

void ours(benchmark::State& state) {
  gpu::Context& ctx = context();
  if (!ctx.info().storage_16bit) return state.SkipWithError("no 16-bit storage");
  const Scene sc = make_scene();
  const uint32_t cells = sc.view.cells();
  mapping::FocusSeeds seeds(ctx, sc.model);
  gpu::Buffer validity = nn::upload_floats(ctx, std::vector<float>(size_t(kW) * kH, 1.0f), nn::DType::F32, "validity");
  gpu::Buffer features = nn::upload_floats(ctx, random_vector(size_t(kC) * cells, 3), nn::DType::F16, "features");
  gpu::Buffer mask = ctx.create_buffer(cells * 4, "mask");
  mapping::TrainingBufferOptions o;
  o.capacity = 200 * kSamples;
  o.channels = kC;
  auto buf = std::make_unique<mapping::TrainingBuffer>(ctx, o);
  uint64_t visit = 0;
  for (auto _ : state) {
    if (buf->size() + kSamples > buf->capacity()) {
      state.PauseTiming();
      buf.reset();
      buf = std::make_unique<mapping::TrainingBuffer>(ctx, o);
      state.ResumeTiming();
    }
    mapping::FocusMaskArgs a;
    a.points = &seeds;
    a.model_image = 0;
    a.view = sc.view;
    a.validity = {&validity};
    a.mask = {&mask};
    gpu::Stream s(ctx);
    mapping::focus_mask(s, a);
    buf->record_visit(s, {sc.view, {&features}, nn::DType::F16, {&mask}, kSamples, mapping::sampling_key(1, 0, visit++)});
    s.submit();
    benchmark::DoNotOptimize(buf->commit_visit());
  }
  // FOCUSTUNE_PROFILE=1: where the time goes, per kernel.
  if (!ctx.profiler().entries().empty()) ctx.profiler().print(std::cout);
  state.counters["GFLOPS"] = flops_counter(double(kSamples) * kC);
}

void cpu(benchmark::State& state) {
  const Scene sc = make_scene();
  const mapping::CameraView& v = sc.view;
  const uint32_t cx_n = v.cells_x(), cy_n = v.cells_y(), cells = cx_n * cy_n;
  std::vector<float> pts;
  for (const auto& p : sc.model.points)
    for (int i = 0; i < 3; ++i) pts.push_back(float(p[i]));
  std::vector<uint16_t> features(size_t(kC) * cells);
  for (size_t i = 0; i < features.size(); ++i) features[i] = float_to_half(float(i % 1000) / 1000.0f);
  std::vector<float> validity(size_t(kW) * kH, 1.0f);
  std::vector<uint32_t> mask(cells), list(cells), sampled(kSamples);
  std::vector<uint16_t> out(size_t(kSamples) * kC);
  float m[12];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) m[4 * i + j] = float(v.camera_from_world(i, j));
  const float fx = float(v.K.fx), fy = float(v.K.fy), ppx = float(v.K.cx), ppy = float(v.K.cy), r = 5.0f;
  uint32_t visit = 0;
  for (auto _ : state) {
    std::fill(mask.begin(), mask.end(), 0u);
    for (uint32_t i = 0; i < kSeeds; ++i) {
      const float X = pts[3 * i], Y = pts[3 * i + 1], Z = pts[3 * i + 2];
      const float cz = m[8] * X + m[9] * Y + m[10] * Z + m[11];
      if (!(cz > 0)) continue;
      const float u = fx * ((m[0] * X + m[1] * Y + m[2] * Z + m[3]) / cz) + ppx;
      const float vv = fy * ((m[4] * X + m[5] * Y + m[6] * Z + m[7]) / cz) + ppy;
      if (!(u >= 0 && u < kW && vv >= 0 && vv < kH)) continue;
      const int x0 = std::max(0, int(std::floor((u - r - 4) / 8))), x1 = std::min(int(cx_n) - 1, int(std::ceil((u + r - 4) / 8)));
      const int y0 = std::max(0, int(std::floor((vv - r - 4) / 8))), y1 = std::min(int(cy_n) - 1, int(std::ceil((vv + r - 4) / 8)));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const float dx = float(8 * x + 4) - u, dy = float(8 * y + 4) - vv;
          if (dx * dx + dy * dy <= r * r) mask[uint32_t(y) * cx_n + uint32_t(x)] = 1;
        }
    }
    uint32_t n = 0;
    for (uint32_t c = 0; c < cells; ++c) {
      const uint32_t px = 8 * (c % cx_n) + 4, py = 8 * (c / cx_n) + 4;
      if (mask[c] && px < kW && py < kH && validity[size_t(py) * kW + px] > 0.5f) list[n++] = c;
    }
    if (n) {
      const mapping::SamplingKey k = mapping::sampling_key(1, 0, visit++);
      const uint32_t key = rng32_key(k.seed, k.stream);
      for (uint32_t s = 0; s < kSamples; ++s)
        sampled[s] = list[n >= kSamples ? rng32_permute(key, s, n) : rng32_draw(key, s) % n];
      for (uint32_t s = 0; s < kSamples; ++s)
        for (uint32_t ch = 0; ch < kC; ++ch) out[size_t(s) * kC + ch] = features[size_t(ch) * cells + sampled[s]];
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["GFLOPS"] = flops_counter(double(kSamples) * kC);
}

const bool registered = [] {
  benchmark::RegisterBenchmark("focus_sample_640x480/focustune", ours)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
  benchmark::RegisterBenchmark("focus_sample_640x480/cpu", cpu)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
  return true;
}();

}  // namespace
}  // namespace focustune::bench
