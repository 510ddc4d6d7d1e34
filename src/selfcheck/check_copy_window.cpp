#include "common/numeric.h"
#include "nn/ops/copy_window.h"
#include "cpu_reference/copy_window.h"
#include "selfcheck/checks.h"
#include "nn/tensor_io.h"

namespace focustune::selfcheck {

// Replicate-pad then crop, as XFeat does, in every storage pair; a copy is exact.
void check_copy_window(gpu::Context& ctx, Results& out) {
  const uint32_t planes = 3, h = 13, w = 19;
  struct Window {
    uint32_t oh, ow;
    int32_t oy, ox;
    const char* shape;
  };
  const Window windows[] = {{32, 32, 0, 0, "3x13x19 -> 32x32 (pad)"}, {7, 5, 3, 11, "3x13x19 -> 7x5 at 3,11"},
                            {9, 9, -4, -2, "3x13x19 -> 9x9 at -4,-2"}};
  const auto x = round_to_half(random_vector(size_t(planes) * h * w, 71, -2.0f, 3.0f));
  for (nn::DType in : {nn::DType::F32, nn::DType::F16})
    for (nn::DType o : {nn::DType::F32, nn::DType::F16}) {
      if ((in == nn::DType::F16 || o == nn::DType::F16) && !ctx.info().storage_16bit) continue;
      for (const Window& win : windows) {
        // Every window in fp32; the storage conversions once each.
        if (&win != &windows[0] && (in != nn::DType::F32 || o != nn::DType::F32)) continue;
        gpu::Buffer gx = nn::upload_floats(ctx, x, in, "window in");
        const size_t n = size_t(planes) * win.oh * win.ow;
        gpu::Buffer gy = ctx.create_buffer(n * nn::dtype_bytes(o), "window out");
        gpu::Stream s(ctx);
        nn::copy_window(s, {planes, h, w, win.oh, win.ow, win.oy, win.ox, in, o, {&gx}, {&gy}});
        s.submit();
        CheckResult r{std::string("copy_window_") + nn::dtype_suffix(in) + "_" + nn::dtype_suffix(o), win.shape, 0, 0, false, {}};
        r.error = max_abs_error(nn::download_floats(ctx, gy, n, o),
                                cpu_reference::copy_window(x, planes, h, w, win.oh, win.ow, win.oy, win.ox));
        r.passed = r.error <= r.tolerance;
        out.push_back(r);
      }
    }
}

}  // namespace focustune::selfcheck
