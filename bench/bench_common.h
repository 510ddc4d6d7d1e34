#pragma once
// Shared by every benchmark file. Naming convention, which the summary table relies on:
//   "<case>/focustune"  our kernel on the Vulkan device
//   "<case>/<ref>"      the reference on the same machine (e.g. "<case>/openblas")
// each reporting the counter "GFLOPS" (use flops_counter()). After the run, bench/main.cpp prints
// one row per case: our GFLOP/s, the reference's, and the ratio ours / reference.
#include <benchmark/benchmark.h>

#include "gpu/context.h"

namespace focustune::bench {

// One Context for the whole benchmark run (no validation: it would distort timings).
gpu::Context& context();

// A GFLOP/s counter for `flops` floating-point operations per iteration.
inline benchmark::Counter flops_counter(double flops) {
  return benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}

}  // namespace focustune::bench
