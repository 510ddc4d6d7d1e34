#include "cli/common.h"

#include "cli/setting_options.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "common/byte_size.h"
#include "gpu/pipeline_cache_file.h"
#include "jobs/head_sources.h"

namespace focustune::cli {

int exit_code_for(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument:
    case ErrorCode::Io:
    case ErrorCode::Format: return kExitInput;
    case ErrorCode::NoDevice:
    case ErrorCode::Unsupported: return kExitNoDevice;
    case ErrorCode::OutOfMemory:
    case ErrorCode::DeviceLost:
    case ErrorCode::Vulkan: return kExitDevice;
    case ErrorCode::Internal: return kExitInternal;
    case ErrorCode::Interrupted: return kExitInterrupted;
  }
  return kExitInternal;
}

gpu::ContextOptions context_options(const GlobalOptions& g) {
  gpu::ContextOptions o;
  o.device = g.device;
  o.validation = g.validation;
  o.profile = g.profile;
  o.device_profile = g.device_profile;
  if (!g.memory_limit.empty()) o.memory_limit = parse_byte_size(g.memory_limit, "--memory-limit");
  // The next run skips the driver's compile of every kernel this one created (most mobile drivers
  // keep no cache of their own); $FOCUSTUNE_PIPELINE_CACHE=off or another folder overrides it.
  if (!std::getenv("FOCUSTUNE_PIPELINE_CACHE")) o.pipeline_cache_dir = gpu::default_pipeline_cache_dir();
  return o;
}

int run_guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const Error& e) {
    std::fprintf(stderr, "focustune: %s: %s\n", error_code_name(e.code()), e.what());
    return exit_code_for(e.code());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "focustune: out of host memory\n");
    return kExitDevice;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "focustune: internal error: %s\n", e.what());
    return kExitInternal;
  }
}

CLI::Option* add_precision_option(CLI::App* cmd, nn::Precision& value) {
  return add_choice_option(cmd, "--precision", value, nn::precision_words(), nn::precision_help());
}

std::string backbone_weights(const GlobalOptions& g, const std::string& backbone, const std::string& weights) {
  return jobs::backbone_weights_file(backbone, weights, g.shared, "--weights");
}

// Every pipeline the run created, the costliest first: what a cold driver cache pays before the
// first dispatch of each kernel variant. Beside the creation, the GPU time of the variant's first
// dispatch (with timestamps, --profile): lavapipe compiles there, not in vkCreateComputePipelines,
// so on a cold Mesa cache that column holds the compile (the later calls' time is in the table of
// kernels below).
void print_pipeline_costs(const gpu::PipelineCache& cache, const gpu::Profiler& profiler, std::ostream& out) {
  std::vector<const gpu::Pipeline*> ps = cache.created();
  const auto cost = [&](const gpu::Pipeline* p) {
    return p->create_seconds + std::max(0.0, profiler.first_dispatch_ms(p->key)) * 1e-3;
  };
  std::sort(ps.begin(), ps.end(), [&](const gpu::Pipeline* a, const gpu::Pipeline* b) { return cost(a) > cost(b); });
  char line[256];
  std::snprintf(line, sizeof line,
                "\npipelines created: %zu in %.2f s (vkCreateComputePipelines); their first dispatches: %.2f s\n",
                ps.size(), cache.creation_seconds(), profiler.first_dispatch_total_ms() * 1e-3);
  out << line;
  if (!cache.persist_status().empty()) out << "pipeline cache: " << cache.persist_status() << "\n";
  std::snprintf(line, sizeof line, "  %8s  %14s  %s\n", "create", "first dispatch", "pipeline (shader, local size; constants)");
  out << line;
  for (const gpu::Pipeline* p : ps) {
    const double first = profiler.first_dispatch_ms(p->key);
    char first_text[32] = "-";
    if (first >= 0) std::snprintf(first_text, sizeof first_text, "%.3f s", first * 1e-3);
    std::snprintf(line, sizeof line, "  %6.3f s  %14s  %s\n", p->create_seconds, first_text, p->key.c_str());
    out << line;
  }
}

void print_profile(gpu::Context& ctx, const GlobalOptions& g) {
  if (!g.profile) return;
  print_pipeline_costs(ctx.pipelines(), ctx.profiler(), std::cerr);
  if (!ctx.info().timestamps) {
    std::fprintf(stderr, "focustune: --profile: %s has no timestamp queries on its compute queue\n",
                 ctx.info().name.c_str());
    return;
  }
  std::cerr << "\nGPU time per kernel (" << ctx.info().name << "):\n";
  ctx.profiler().print(std::cerr);
}

}  // namespace focustune::cli
