#include "gpu/driver_quirks.h"

#include <cstdlib>

namespace focustune::gpu {

namespace {

// The major version in "LLVM 15.0.6" within the device name or driver info; 0 when absent.
int llvm_major(const DeviceInfo& info) {
  for (const std::string* s : {&info.name, &info.driver_info}) {
    const size_t at = s->find("LLVM ");
    if (at != std::string::npos) return std::atoi(s->c_str() + at + 5);
  }
  return 0;
}

}  // namespace

std::string host_architecture() {
#if defined(__aarch64__)
  return "aarch64";
#elif defined(__x86_64__)
  return "x86_64";
#elif defined(__arm__)
  return "arm";
#elif defined(__riscv)
  return "riscv";
#else
  return "unknown";
#endif
}

void apply_driver_quirks(DeviceInfo& info, const std::string& host_arch) {
  const bool lavapipe = info.driver_name == "llvmpipe" || info.name.rfind("llvmpipe", 0) == 0;
  // LLVM 15's AArch64 back end aborts the process ("LLVM ERROR: Cannot select: v4f32 = fp_extend
  // v4i16") compiling any kernel that reads fp16 from a buffer: seen with Debian 12's arm64
  // lavapipe (Mesa 22.3.6, LLVM 15.0.6) under qemu-user, tools/cross_arm64.sh, 2026-12-21.
  const int llvm = llvm_major(info);
  if (lavapipe && host_arch == "aarch64" && llvm > 0 && llvm <= 15 && info.storage_16bit) {
    info.storage_16bit = false;
    info.driver_quirks.push_back("16-bit storage off: LLVM " + std::to_string(llvm) +
                                 " on aarch64 cannot compile fp16 buffer loads (the fp32 kernels run instead)");
  }
}

}  // namespace focustune::gpu
