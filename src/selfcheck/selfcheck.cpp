#include "common/error.h"
#include "selfcheck/checks.h"

namespace focustune::selfcheck {

Results run_all(gpu::Context& ctx) {
  using Check = void (*)(gpu::Context&, Results&);
  const std::pair<const char*, Check> families[] = {
      {"elementwise", check_elementwise},
      {"gemm", check_gemm},
      {"conv2d", check_conv2d},
      {"pool_resize", check_pool_resize},
      {"normalize_reduce", check_normalize_reduce},
      {"copy_window", check_copy_window},
      {"patches", check_patches},
      {"image_warp", check_image_warp},
  };
  Results out;
  for (const auto& [family, check] : families) {
    try {
      check(ctx, out);
    } catch (const Error& e) {
      out.push_back({family, "", 0, 0, false, e.what()});
    }
  }
  return out;
}

}  // namespace focustune::selfcheck
