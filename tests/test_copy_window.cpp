#include "common/error.h"
#include "cpu_reference/copy_window.h"
#include "gpu_test.h"
#include "nn/ops/copy_window.h"

namespace focustune::test {

using nn::DType;

class CopyWindowTest : public GpuTest {
 protected:
  std::vector<float> run(const std::vector<float>& in, nn::WindowArgs a) {
    gpu::Buffer gi = upload(in, a.in_type);
    const size_t n = size_t(a.planes) * a.out_h * a.out_w;
    gpu::Buffer go = ctx().create_buffer(n * nn::dtype_bytes(a.out_type) + 64, "out");
    a.input = {&gi};
    a.output = {&go, 0, VK_WHOLE_SIZE};
    gpu::Stream s(ctx());
    nn::copy_window(s, a);
    s.submit();
    return download(go, n, a.out_type);
  }
};

TEST_F(CopyWindowTest, ReplicatePadToMultipleOf32AndCropBack) {
  const uint32_t planes = 3, h = 37, w = 45;
  const auto in = random_vector(size_t(planes) * h * w, 1);
  nn::WindowArgs pad{planes, h, w, 64, 64, 0, 0, DType::F32, DType::F32, {}, {}};
  const auto padded = run(in, pad);
  // Copies are exact.
  EXPECT_EQ(max_abs_error(padded, cpu_reference::copy_window(in, planes, h, w, 64, 64, 0, 0)), 0.0);
  // Hand-checked: the bottom-right padding repeats the last pixel of each plane.
  EXPECT_EQ(padded[63 * 64 + 63], in[(h - 1) * w + (w - 1)]);
  EXPECT_EQ(padded[64 * 64 + 10 * 64 + 50], in[h * w + 10 * w + (w - 1)]);
  nn::WindowArgs crop{planes, 64, 64, h, w, 0, 0, DType::F32, DType::F32, {}, {}};
  EXPECT_EQ(max_abs_error(run(padded, crop), in), 0.0);
}

TEST_F(CopyWindowTest, OffsetWindowsAndStorageConversions) {
  skip_without_fp16();
  const uint32_t planes = 2, h = 13, w = 7;
  const auto in = round_to_half(random_vector(size_t(planes) * h * w, 2));
  for (auto [ti, to] : {std::pair{DType::F16, DType::F16}, {DType::F32, DType::F16}, {DType::F16, DType::F32}}) {
    nn::WindowArgs a{planes, h, w, 17, 5, -3, 4, ti, to, {}, {}};
    EXPECT_EQ(max_abs_error(run(in, a), cpu_reference::copy_window(in, planes, h, w, 17, 5, -3, 4)), 0.0);
  }
}

TEST_F(CopyWindowTest, RejectsBadShapes) {
  gpu::Buffer b = ctx().create_buffer(100 * 4, "b");
  gpu::Stream s(ctx());
  EXPECT_THROW(nn::copy_window(s, {1, 10, 10, 0, 5, 0, 0, DType::F32, DType::F32, {&b}, {&b}}), Error);
  EXPECT_THROW(nn::copy_window(s, {2, 10, 10, 5, 5, 0, 0, DType::F32, DType::F32, {&b}, {&b}}), Error)
      << "input of 200 floats in a 100-float buffer";
}

}  // namespace focustune::test
