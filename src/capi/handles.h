#pragma once
// What the C API's opaque handles hold, and the one way every entry point turns C++ errors into
// a status plus this thread's message (ft_last_error).
#include <memory>
#include <string>

#include "common/error.h"
#include "focustune/focustune.h"
#include "gpu/context.h"
#include "localize/localizer.h"

struct ft_context {
  std::unique_ptr<focustune::gpu::Context> ctx;
};

struct ft_map {
  ft_context* context = nullptr;
  focustune::localize::HeadSource source;
};

struct ft_localizer {
  ft_context* context = nullptr;
  std::unique_ptr<focustune::localize::Localizer> localizer;
};

namespace focustune::capi {

// The calling thread's message of its last failed call.
std::string& last_error();

ft_status status_of(ErrorCode code);

// FT_ERROR_INVALID_ARGUMENT with `message`.
ft_status invalid(const std::string& message);

// Runs `body`; FT_OK, or the status and message of what it threw.
template <class Body>
ft_status guarded(Body&& body) {
  try {
    body();
    last_error().clear();
    return FT_OK;
  } catch (const Error& e) {
    last_error() = e.what();
    return status_of(e.code());
  } catch (const std::bad_alloc&) {
    last_error() = "out of host memory";
    return FT_ERROR_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    last_error() = std::string("internal error: ") + e.what();
    return FT_ERROR_INTERNAL;
  } catch (...) {
    last_error() = "internal error: unknown exception";
    return FT_ERROR_INTERNAL;
  }
}

// Error(InvalidArgument) naming `what` unless `image` is usable: pixels, a size, a known format and
// a stride of at least a row.
void check_image(const ft_image* image, const std::string& what);

}  // namespace focustune::capi
