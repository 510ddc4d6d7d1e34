#include "cpu_reference/elementwise.h"
#include "gpu_test.h"
#include "nn/ops/elementwise.h"

namespace focustune::test {

using nn::DType;

class ElementwiseTest : public GpuTest, public ::testing::WithParamInterface<uint32_t> {};

TEST_P(ElementwiseTest, AddMatchesReferenceFp32) {
  const uint32_t n = GetParam();
  const auto a = random_vector(n, 1), b = random_vector(n, 2);
  gpu::Buffer ga = upload(a), gb = upload(b), gc = ctx().create_buffer(n * 4, "c");
  for (bool relu : {false, true}) {
    gpu::Stream s(ctx());
    nn::add(s, {&ga}, {&gb}, {&gc}, n, DType::F32, relu);
    s.submit();
    // Exact: one fp32 addition per element, same rounding on both sides.
    EXPECT_EQ(max_abs_error(download(gc, n), cpu_reference::add(a, b, relu)), 0.0) << "relu=" << relu;
  }
}

TEST_P(ElementwiseTest, AddMatchesReferenceFp16) {
  skip_without_fp16();
  const uint32_t n = GetParam();
  const auto a = round_to_half(random_vector(n, 3)), b = round_to_half(random_vector(n, 4));
  gpu::Buffer ga = upload(a, DType::F16), gb = upload(b, DType::F16), gc = ctx().create_buffer(n * 2, "c");
  gpu::Stream s(ctx());
  nn::add(s, {&ga}, {&gb}, {&gc}, n, DType::F16, true);
  s.submit();
  // The fp32 sum rounded once to fp16 on both sides: identical.
  EXPECT_EQ(max_abs_error(download(gc, n, DType::F16), round_to_half(cpu_reference::add(a, b, true))), 0.0);
}

INSTANTIATE_TEST_SUITE_P(OddSizes, ElementwiseTest, ::testing::Values(1u, 13u, 127u, 1000u, 70001u));

}  // namespace focustune::test
