#pragma once
// Test fixture for everything that touches the GPU: one Context per test process (ctest runs each
// test as its own process), created with validation and synchronisation validation on. Any
// validation message recorded during a test fails that test.
#include <gtest/gtest.h>

#include <vector>

#include "common/numeric.h"
#include "gpu/context.h"
#include "gpu/stream.h"
#include "nn/dtype.h"
#include "nn/tensor_io.h"

namespace focustune::test {

gpu::Context& shared_context();

class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override { ctx().clear_validation_messages(); }
  void TearDown() override {
    const auto messages = ctx().validation_messages();
    EXPECT_EQ(messages.size(), 0u) << "validation messages during this test; first: "
                                   << (messages.empty() ? std::string() : messages.front());
  }
  gpu::Context& ctx() { return shared_context(); }

  gpu::Buffer upload(const std::vector<float>& data, nn::DType dtype = nn::DType::F32) {
    return nn::upload_floats(ctx(), data, dtype, "test input");
  }
  std::vector<float> download(const gpu::Buffer& b, size_t n, nn::DType dtype = nn::DType::F32) {
    return nn::download_floats(ctx(), b, n, dtype);
  }
  void skip_without_fp16() {
    if (!ctx().info().storage_16bit) GTEST_SKIP() << "device has no fp16 storage";
  }
};

}  // namespace focustune::test
