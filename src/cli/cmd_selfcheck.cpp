// `focustune selfcheck`: runs every GPU kernel once on odd shapes against its CPU reference and
// reports pass/fail, so a user can trust a new device or driver before mapping on it.
#include <cstdio>

#include "cli/common.h"
#include "selfcheck/checks.h"

namespace focustune::cli {

int cmd_selfcheck(const GlobalOptions& g) {
  gpu::Context ctx(context_options(g));
  if (!g.quiet) std::printf("self-check on %s\n", ctx.info().display_name().c_str());
  const auto results = selfcheck::run_all(ctx);
  int failed = 0;
  for (const auto& r : results) {
    if (!r.passed) failed++;
    if (g.quiet && r.passed) continue;
    std::printf("  %-4s %-26s %-28s error %.3g (tolerance %.3g)%s%s\n", r.passed ? "ok" : "FAIL", r.kernel.c_str(),
                r.shape.c_str(), r.error, r.tolerance, r.detail.empty() ? "" : ": ", r.detail.c_str());
  }
  const size_t messages = ctx.validation_message_count();
  if (messages) {
    std::printf("  FAIL %zu validation message(s)\n", messages);
    failed++;
  }
  std::printf("%zu kernels checked: %zu passed, %d failed\n", results.size(), results.size() - (failed - (messages ? 1 : 0)),
              failed);
  // Say what was not run, so a short count on a mobile profile is not mistaken for coverage.
  if (!ctx.info().storage_16bit)
    std::printf("fp16 variants not run: the device has no 16-bit storage (storageBuffer16BitAccess)\n");
  print_profile(ctx, g);
  return failed ? kExitFailed : kExitOk;
}

}  // namespace focustune::cli
