#include "common/numeric.h"
#include "cpu_reference/patches.h"
#include "nn/ops/patches.h"
#include "nn/tensor_io.h"
#include "selfcheck/checks.h"

namespace focustune::selfcheck {

// A tuned tail's input: 3x3 patches of an odd map, whole and cropped as XFeat crops its padded
// map; a copy with zero padding is exact.
void check_patches(gpu::Context& ctx, Results& out) {
  const uint32_t channels = 3, h = 9, w = 13;
  const auto x = round_to_half(random_vector(size_t(channels) * h * w, 73, -2.0f, 3.0f));
  for (nn::DType t : {nn::DType::F32, nn::DType::F16}) {
    if (t == nn::DType::F16 && !ctx.info().storage_16bit) continue;
    for (auto [oh, ow] : {std::pair<uint32_t, uint32_t>{h, w}, {7, 10}}) {
      gpu::Buffer gx = nn::upload_floats(ctx, x, t, "patches in");
      const size_t n = size_t(channels) * 9 * oh * ow;
      gpu::Buffer gy = ctx.create_buffer(n * nn::dtype_bytes(t), "patches out");
      gpu::Stream s(ctx);
      nn::patches(s, {channels, h, w, oh, ow, 3, t, {&gx}, {&gy}});
      s.submit();
      CheckResult r{std::string("patches_") + nn::dtype_suffix(t),
                    "3x9x13 -> 27x" + std::to_string(oh) + "x" + std::to_string(ow), 0, 0, false, {}};
      r.error = max_abs_error(nn::download_floats(ctx, gy, n, t), cpu_reference::patches(x, channels, h, w, oh, ow, 3));
      r.passed = r.error <= r.tolerance;
      out.push_back(r);
    }
  }
}

}  // namespace focustune::selfcheck
