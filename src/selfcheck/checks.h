#pragma once
// `focustune selfcheck`: every GPU kernel run once on odd shapes against its CPU reference.
// One function per kernel family, each in its own check_<family>.cpp; selfcheck.cpp lists them.
#include <string>
#include <vector>

#include "gpu/context.h"

namespace focustune::selfcheck {

struct CheckResult {
  std::string kernel;       // e.g. "gemm_nt_f16a"
  std::string shape;        // e.g. "M=127 N=65 K=33"
  double error = 0;         // the measured error (max relative unless the detail says otherwise)
  double tolerance = 0;
  bool passed = false;
  std::string detail;       // what went wrong, if anything
};

using Results = std::vector<CheckResult>;

// Each appends one result per kernel variant it exercises. They must not throw for a numeric
// mismatch (record passed = false); a Vulkan error may propagate.
void check_elementwise(gpu::Context& ctx, Results& out);
void check_gemm(gpu::Context& ctx, Results& out);
void check_conv2d(gpu::Context& ctx, Results& out);
void check_pool_resize(gpu::Context& ctx, Results& out);
void check_normalize_reduce(gpu::Context& ctx, Results& out);
void check_copy_window(gpu::Context& ctx, Results& out);
void check_patches(gpu::Context& ctx, Results& out);
void check_image_warp(gpu::Context& ctx, Results& out);

// Runs all of the above; a thrown error becomes a failed result for that family.
Results run_all(gpu::Context& ctx);

}  // namespace focustune::selfcheck
