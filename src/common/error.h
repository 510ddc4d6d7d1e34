#pragma once
// One error style inside focustune: throw focustune::Error. The C API (include/focustune/focustune.h)
// turns it into a status code and a message; nothing else crosses that boundary.
#include <stdexcept>
#include <string>

namespace focustune {

enum class ErrorCode {
  InvalidArgument,  // the caller passed something unusable
  Io,               // a file could not be read or written
  Format,           // a file was read but its content is malformed
  NoDevice,         // no Vulkan device (or no loader) is available
  Unsupported,      // the device lacks a feature or limit we need
  OutOfMemory,      // host or device memory exhausted
  DeviceLost,       // the GPU was lost (a driver reset or its hang detection)
  Vulkan,           // any other Vulkan failure
  Internal,         // a bug in focustune
  Interrupted,      // the user (or the embedding application) asked a long job to stop
};

const char* error_code_name(ErrorCode code);

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

[[noreturn]] inline void fail(ErrorCode code, const std::string& message) { throw Error(code, message); }

}  // namespace focustune
