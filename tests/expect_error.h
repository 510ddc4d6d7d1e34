#pragma once
// The message of the focustune::Error that `body` throws, after checking its code; a test
// failure (and "") if it throws nothing.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "common/error.h"

namespace focustune::test {

inline std::string error_of(const std::function<void()>& body, ErrorCode expected = ErrorCode::Format) {
  try {
    body();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), expected) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return "";
}

}  // namespace focustune::test
