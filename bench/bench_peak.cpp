// The device's practical fp32 peak (shaders/fma_peak.comp): the denominator of the "fraction of
// peak" tools/gpu_check.sh prints beside the GEMM and convolution figures. Nothing to compare
// against on the CPU side, so the case has no reference column.
#include <cstdint>

#include "bench_common.h"
#include "gpu/stream.h"
#include "nn/ops/launch.h"
#include "push_constants/fma_peak.h"

namespace focustune::bench {
namespace {

void fma_peak(benchmark::State& state) {
  gpu::Context& ctx = context();
  const uint32_t local = nn::local_size_1d(ctx);
  // Enough invocations to fill a large GPU many times over; lavapipe runs them on its threads.
  const uint32_t invocations = ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 1u << 14 : 1u << 21;
  const uint32_t iterations = ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 256 : 1024;
  gpu::Buffer out = ctx.create_buffer(uint64_t(invocations) * 16, "fma peak out");
  const gpu::Pipeline& p = ctx.pipeline({"fma_peak", {local, 1, 1}, {}, 0, 1, sizeof(push_constants::FmaPeakPush)});
  const push_constants::FmaPeakPush push{iterations, invocations, 0.999f};
  const gpu::GroupCount groups = gpu::fold_groups(nn::ceil_div(invocations, local), ctx);
  gpu::Stream s(ctx);
  s.dispatch(p, {gpu::out(out)}, push, groups);
  s.submit();
  for (auto _ : state) {
    s.dispatch(p, {gpu::out(out)}, push, groups);
    s.submit();
  }
  state.counters["GFLOPS"] = flops_counter(64.0 * iterations * invocations);
}

BENCHMARK(fma_peak)->Name("fma_peak/focustune")->UseRealTime()->MinTime(1.0);

}  // namespace
}  // namespace focustune::bench
