#include "common/error.h"

namespace focustune {

const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument: return "invalid argument";
    case ErrorCode::Io: return "I/O error";
    case ErrorCode::Format: return "malformed input";
    case ErrorCode::NoDevice: return "no Vulkan device";
    case ErrorCode::Unsupported: return "unsupported";
    case ErrorCode::OutOfMemory: return "out of memory";
    case ErrorCode::DeviceLost: return "device lost";
    case ErrorCode::Vulkan: return "Vulkan error";
    case ErrorCode::Internal: return "internal error";
    case ErrorCode::Interrupted: return "interrupted";
  }
  return "unknown error";
}

}  // namespace focustune
