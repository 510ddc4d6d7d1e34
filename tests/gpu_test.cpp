#include "gpu_test.h"

#include <memory>

namespace focustune::test {

gpu::Context& shared_context() {
  static std::unique_ptr<gpu::Context> ctx = [] {
    gpu::ContextOptions o;
    o.validation = true;
    o.sync_validation = true;
    return std::make_unique<gpu::Context>(o);
  }();
  return *ctx;
}

}  // namespace focustune::test
