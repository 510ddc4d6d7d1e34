// nn::patches (the tuned tail's input, shaders/patches.comp) against its CPU reference and a hand
// case, and XFeat's TailPatches output: a head whose tail holds XFeat's own fusion.1 and fusion.2
// must predict from the patches what the plain head predicts from XFeat's descriptors.
#include "backbone/xfeat.h"
#include "common/error.h"
#include "cpu_reference/patches.h"
#include "gpu_test.h"
#include "head/head_spec.h"
#include "localize/head_inference.h"
#include "nn/ops/patches.h"
#include "reference_backbones.h"

namespace focustune::test {

using nn::DType;

class PatchesTest : public GpuTest {
 protected:
  std::vector<float> run(const std::vector<float>& in, nn::PatchesArgs a) {
    gpu::Buffer gi = upload(in, a.dtype);
    const size_t n = size_t(a.channels) * a.kernel * a.kernel * a.out_h * a.out_w;
    gpu::Buffer go = ctx().create_buffer(n * nn::dtype_bytes(a.dtype), "out");
    a.input = {&gi};
    a.output = {&go};
    gpu::Stream s(ctx());
    nn::patches(s, a);
    s.submit();
    return download(go, n, a.dtype);
  }
};

TEST_F(PatchesTest, HandCaseZeroPaddingAndWeightOrder) {
  // One 2x3 channel, values 1..6: the patch of cell (0, 0) is
  //   0 0 0
  //   0 1 2
  //   0 4 5   (planes ky * 3 + kx)
  const std::vector<float> in = {1, 2, 3, 4, 5, 6};
  const auto out = run(in, {1, 2, 3, 2, 3, 3, DType::F32, {}, {}});
  ASSERT_EQ(out.size(), 9u * 6);
  const float want[9] = {0, 0, 0, 0, 1, 2, 0, 4, 5};
  for (int k = 0; k < 9; ++k) EXPECT_EQ(out[k * 6 + 0], want[k]) << "tap " << k;
  // Cell (1, 2): its centre tap is 6, the taps below and right are padding.
  const float want12[9] = {2, 3, 0, 5, 6, 0, 0, 0, 0};
  for (int k = 0; k < 9; ++k) EXPECT_EQ(out[k * 6 + 5], want12[k]) << "tap " << k;
}

TEST_F(PatchesTest, MatchesReferenceCroppedAndInFp16) {
  const uint32_t c = 5, h = 11, w = 17;
  const auto in = round_to_half(random_vector(size_t(c) * h * w, 3));
  EXPECT_EQ(max_abs_error(run(in, {c, h, w, h, w, 3, DType::F32, {}, {}}), cpu_reference::patches(in, c, h, w, h, w, 3)), 0.0);
  EXPECT_EQ(max_abs_error(run(in, {c, h, w, 8, 13, 5, DType::F32, {}, {}}), cpu_reference::patches(in, c, h, w, 8, 13, 5)),
            0.0);
  if (!ctx().info().storage_16bit) return;
  EXPECT_EQ(max_abs_error(run(in, {c, h, w, 9, 9, 3, DType::F16, {}, {}}), cpu_reference::patches(in, c, h, w, 9, 9, 3)), 0.0);
}

TEST_F(PatchesTest, RejectsBadShapes) {
  gpu::Buffer b = ctx().create_buffer(1000 * 4, "b");
  gpu::Stream s(ctx());
  EXPECT_THROW(nn::patches(s, {1, 4, 4, 4, 4, 2, DType::F32, {&b}, {&b}}), Error);  // even kernel
  EXPECT_THROW(nn::patches(s, {1, 4, 4, 5, 4, 3, DType::F32, {&b}, {&b}}), Error);  // crop beyond the input
  EXPECT_THROW(nn::patches(s, {4, 10, 10, 10, 10, 3, DType::F32, {&b}, {&b}}), Error);  // output range too small
}

// The tail's patches plus fusion.1 and fusion.2 as head layers are XFeat's descriptor path: the same
// scene coordinates, padded and cropped sizes alike.
TEST_F(PatchesTest, XFeatTailPatchesThroughTheTailGiveTheDescriptorsHead) {
  const auto weights = random_xfeat_weights(6);
  auto plain = backbone::create_xfeat(ctx(), weights, DType::F32);
  auto patched = backbone::create_xfeat(ctx(), weights, DType::F32, false, backbone::BackboneOutput::TailPatches);
  EXPECT_EQ(patched->channels(), 576u);
  EXPECT_EQ(patched->weights_hash(), plain->weights_hash());
  head::HeadSpec spec;
  spec.width = 32;
  const head::HeadParams head = head::init_head(spec, 9);
  spec.tail_inputs = 576;
  head::HeadParams tuned = head::init_head(spec, 9);
  const backbone::TailWeights tw = backbone::tail_weights("xfeat", weights);
  EXPECT_EQ(tw.inputs, 576u);
  head::set_tail(tuned, tw.first, tw.first_bias, tw.second, tw.second_bias);
  for (auto [h, w] : {std::pair<uint32_t, uint32_t>{70, 90}, {64, 64}}) {
    const auto gray = random_vector(size_t(h) * w, h + w, 0.0f, 1.0f);
    const auto fs = plain->feature_size(h, w);
    const uint32_t cells = fs.height * fs.width;
    gpu::Buffer in = upload(gray);
    gpu::Buffer d = ctx().create_buffer(size_t(64) * cells * 4, "descriptors");
    gpu::Buffer p = ctx().create_buffer(size_t(576) * cells * 4, "patches");
    localize::HeadInference a(ctx(), head), b(ctx(), tuned);
    gpu::Stream s(ctx());
    plain->forward(s, {&in}, h, w, {&d});
    patched->forward(s, {&in}, h, w, {&p});
    a.forward(s, {&d}, DType::F32, cells);
    b.forward(s, {&p}, DType::F32, cells);
    s.submit();
    EXPECT_LE(max_error_relative_to_scale(b.download_raw(), a.download_raw()), 1e-5) << h << "x" << w;
  }
  EXPECT_THROW(backbone::create_xfeat(ctx(), weights, DType::F32, true, backbone::BackboneOutput::TailPatches), Error);
  EXPECT_THROW(backbone::tail_weights("ace", weights), Error);
}

}  // namespace focustune::test
