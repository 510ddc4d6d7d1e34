// The GPU head training step (src/train/head_trainer.h) against a CPU composition of the double
// references: cpu_reference::head_forward / head_backward, reprojection_loss and adamw_step, with the
// schedules of src/train/schedule.h.
#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <sstream>

#include "common/error.h"
#include "cpu_reference/adamw.h"
#include "cpu_reference/head.h"
#include "cpu_reference/reprojection_loss.h"
#include "gpu_test.h"
#include "head/head_spec.h"
#include "mapping/training_buffer.h"
#include "train/head_trainer.h"
#include "train/schedule.h"

namespace focustune::test {

using nn::DType;

namespace {

struct Case {
  uint32_t in, width;
  bool homogeneous;
  uint32_t batch;
  DType features;
  uint32_t offset;  // elements before the first feature / pixel / visit in their buffers
  // Parameters after three steps, error relative to the layer's largest: AdamW turns the ~1e-6
  // rounding of a near-zero gradient into a sizeable share of a step, more of them the wider the head.
  double step_tolerance = 1e-4;
  uint32_t tail_inputs = 0;  // > 0: a backbone tail in front (map --tune-backbone), fed this many values
  uint32_t inputs() const { return tail_inputs ? tail_inputs : in; }
};

std::ostream& operator<<(std::ostream& os, const Case& c) {
  return os << "in" << c.in << "_w" << c.width << (c.homogeneous ? "_hom" : "_xyz") << "_b" << c.batch << "_"
            << nn::dtype_suffix(c.features) << "_off" << c.offset << (c.tail_inputs ? "_tail" : "");
}

// Host copy of one batch: instances spread over visits that give valid predictions, predictions
// behind the camera, and reprojection errors above 1000 px.
struct HostBatch {
  std::vector<float> features, pixels;
  std::vector<uint32_t> visits;
  std::vector<mapping::VisitRecord> table;
};

mapping::VisitRecord record(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double f, double cx, double cy) {
  mapping::VisitRecord r{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.camera_from_world[4 * i + j] = float(R(i, j));
    r.camera_from_world[4 * i + 3] = float(t[i]);
  }
  r.K[0] = float(f);
  r.K[1] = float(f * 1.1);
  r.K[2] = float(cx);
  r.K[3] = float(cy);
  return r;
}

HostBatch make_batch(const Case& c, uint32_t seed) {
  HostBatch h;
  h.features = random_vector(size_t(c.batch) * c.inputs(), seed);
  if (c.features == DType::F16) h.features = round_to_half(h.features);
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1, 0.1).normalized()).toRotationMatrix();
  const Eigen::Matrix3d flip = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  h.table.push_back(record(tilt, {0.1, -0.2, 2.0}, 200, 64, 48));      // in front: valid
  h.table.push_back(record(flip, {0.0, 0.0, -1.0}, 200, 64, 48));      // behind the camera
  h.table.push_back(record(Eigen::Matrix3d::Identity(), {0.05, 0.0, 1.5}, 300, 60, 40));  // in front
  const std::vector<float> jitter = random_vector(size_t(c.batch) * 2, seed + 1, -40, 40);
  for (uint32_t i = 0; i < c.batch; ++i) {
    const uint32_t v = (i * 7 + 3) % 3;
    h.visits.push_back(v);
    // Targets near the principal point: predictions land within tens of px for visits 0 and 2;
    // every fifth instance of those is sent 3000 px away (error above 1000 px: invalid).
    const float far = (i % 5 == 0) ? 3000.0f : 0.0f;
    h.pixels.push_back(h.table[v].K[2] + jitter[2 * i] + far);
    h.pixels.push_back(h.table[v].K[3] + jitter[2 * i + 1]);
  }
  return h;
}

cpu_reference::LossInstance loss_instance(const mapping::VisitRecord& r, float px, float py) {
  cpu_reference::LossInstance in;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) in.rotation(i, j) = r.camera_from_world[4 * i + j];
    in.translation[i] = r.camera_from_world[4 * i + 3];
  }
  in.K << r.K[0], 0, r.K[2], 0, r.K[1], r.K[3], 0, 0, 1;
  in.target = {px, py};
  return in;
}

// The CPU composition of one iteration.
struct RefGradients {
  cpu_reference::HeadActivations acts;
  cpu_reference::HeadGradients grads;
  std::vector<double> losses;
  std::vector<bool> valid;
  double mean_loss = 0, valid_fraction = 0;
};

RefGradients ref_gradients(const head::HeadParams& p, const HostBatch& h, uint32_t batch, uint64_t it, uint64_t total) {
  RefGradients r;
  r.acts = cpu_reference::head_forward(p, h.features, batch);
  const double w = train::dyntanh_width(it, total);
  std::vector<double> grad_scene(size_t(batch) * 3);
  for (uint32_t i = 0; i < batch; ++i) {
    const Eigen::Vector3d x(r.acts.scene[3 * i], r.acts.scene[3 * i + 1], r.acts.scene[3 * i + 2]);
    const cpu_reference::LossValue l =
        cpu_reference::reprojection_loss(x, loss_instance(h.table[h.visits[i]], h.pixels[2 * i], h.pixels[2 * i + 1]), w);
    r.losses.push_back(l.loss);
    r.valid.push_back(l.valid);
    r.mean_loss += l.loss / batch;
    r.valid_fraction += (l.valid ? 1.0 : 0.0) / batch;
    for (int k = 0; k < 3; ++k) grad_scene[3 * i + k] = l.gradient[k] / batch;
  }
  r.grads = cpu_reference::head_backward(p, r.acts, grad_scene);
  return r;
}

// Master weights and Adam moments in double, per layer: weight then bias.
struct RefOptimiser {
  head::HeadParams params;
  std::vector<std::vector<double>> p, m, v;  // 2 per layer
  double tail_lr_scale = 1;                  // the learning rate of tail.0 and tail.1, relative

  explicit RefOptimiser(const head::HeadParams& init) : params(init) {
    for (const head::Layer& l : init.layers)
      for (const std::vector<float>* src : {&l.weight, &l.bias}) {
        p.emplace_back(src->begin(), src->end());
        m.emplace_back(src->size(), 0.0);
        v.emplace_back(src->size(), 0.0);
      }
  }
  void step(const HostBatch& h, uint32_t batch, uint64_t it, uint64_t total) {
    const RefGradients g = ref_gradients(params, h, batch, it, total);
    train::AdamWOptions o;
    const double lr = train::one_cycle_lr(it, total);
    for (size_t i = 0; i < params.layers.size(); ++i) {
      o.lr = i < params.spec.tail_layers() ? lr * tail_lr_scale : lr;
      cpu_reference::adamw_step(p[2 * i], m[2 * i], v[2 * i], g.grads.weight[i], it + 1, o);
      cpu_reference::adamw_step(p[2 * i + 1], m[2 * i + 1], v[2 * i + 1], g.grads.bias[i], it + 1, o);
      head::Layer& l = params.layers[i];
      for (size_t k = 0; k < l.weight.size(); ++k) l.weight[k] = float(p[2 * i][k]);
      for (size_t k = 0; k < l.bias.size(); ++k) l.bias[k] = float(p[2 * i + 1][k]);
    }
  }
};

// max |got - want| over max |want|: the error relative to the tensor's scale (a gradient entry
// near zero carries the rounding of the large terms that cancelled in it).
double scaled_error(const std::vector<float>& got, const std::vector<double>& want) {
  if (got.size() != want.size()) return INFINITY;
  double scale = 1e-30, err = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    scale = std::max(scale, std::abs(want[i]));
    const double e = std::abs(double(got[i]) - want[i]);
    err = std::isnan(e) ? INFINITY : std::max(err, e);
  }
  return err / scale;
}


head::HeadParams make_head(const Case& c, uint64_t seed) {
  head::HeadSpec spec;
  spec.in_channels = c.in;
  spec.width = c.width;
  spec.blocks = 1;
  spec.homogeneous = c.homogeneous;
  spec.tail_inputs = c.tail_inputs;
  head::HeadParams p = head::init_head(spec, seed);
  p.mean = {0.3, -0.2, 0.5};
  return p;
}

// GPU copies of a HostBatch; each array starts `offset` elements into its buffer.
struct DeviceBatch {
  gpu::Buffer features, targets, table;
  train::HeadBatch batch;
};

// Targets as the training buffer stores them: per instance the pixel (x, y as fp32 bits), then
// the visit row.
std::vector<uint32_t> pack_targets(const std::vector<float>& pixels, const std::vector<uint32_t>& visits) {
  std::vector<uint32_t> w;
  for (size_t i = 0; i < visits.size(); ++i) {
    uint32_t xy[2];
    std::memcpy(xy, &pixels[2 * i], 8);
    w.insert(w.end(), {xy[0], xy[1], visits[i]});
  }
  return w;
}

template <class T>
std::vector<T> padded(const std::vector<T>& v, uint32_t offset) {
  std::vector<T> out(offset, T(0));
  out.insert(out.end(), v.begin(), v.end());
  return out;
}

DeviceBatch upload_batch(gpu::Context& ctx, const HostBatch& h, const Case& c) {
  DeviceBatch d;
  const size_t es = nn::dtype_bytes(c.features);
  d.features = nn::upload_floats(ctx, padded(h.features, c.offset), c.features, "features");
  const std::vector<uint32_t> targets = padded(pack_targets(h.pixels, h.visits), c.offset);
  d.targets = ctx.create_buffer(targets.size() * 4, "targets");
  ctx.upload(d.targets, targets.data(), targets.size() * 4);
  d.table = ctx.create_buffer(h.table.size() * sizeof(mapping::VisitRecord), "visit table");
  ctx.upload(d.table, h.table.data(), h.table.size() * sizeof(mapping::VisitRecord));
  d.batch.size = c.batch;
  d.batch.features = {&d.features, c.offset * es, VK_WHOLE_SIZE};
  d.batch.feature_type = c.features;
  d.batch.targets = {&d.targets, c.offset * 4ull, VK_WHOLE_SIZE};
  d.batch.visit_table = {&d.table};
  d.batch.visit_count = uint32_t(h.table.size());
  return d;
}

}  // namespace

class HeadTrainingTest : public GpuTest, public ::testing::WithParamInterface<Case> {
 protected:
  void SetUp() override {
    GpuTest::SetUp();
    if (GetParam().features == DType::F16) skip_without_fp16();
  }
  train::HeadTrainerOptions options() const {
    train::HeadTrainerOptions o;
    o.max_batch = GetParam().batch + 5;  // activations larger than the batch
    return o;
  }
};

// One record_gradients() of `head` on `h` against the double reference: scene coordinates,
// losses, stats and every gradient.
void expect_gradients_match_reference(gpu::Context& ctx, const Case& c, const head::HeadParams& head,
                                      const HostBatch& h, const train::HeadTrainerOptions& options) {
  DeviceBatch d = upload_batch(ctx, h, c);
  const uint64_t it = 40, total = 100;  // a dyntanh width well inside (1, 51)
  const RefGradients ref = ref_gradients(head, h, c.batch, it, total);
  size_t valid = 0;
  for (bool v : ref.valid) valid += v;
  ASSERT_GT(valid, 0u);
  ASSERT_LT(valid, c.batch);  // a mix of valid and invalid predictions

  train::HeadTrainer trainer(ctx, head, options);
  gpu::Stream s(ctx);
  trainer.record_gradients(s, d.batch, it, total);
  s.submit();
  EXPECT_EQ(s.submits(), 1u);

  // (1) Forward: scene coordinates (fp32 GEMMs over <= 32-wide dot products).
  EXPECT_LE(max_relative_error(trainer.download_scene_coordinates(c.batch),
                               std::vector<float>(ref.acts.scene.begin(), ref.acts.scene.end())),
            1e-5);
  // (2) Loss per instance and over the batch, and every gradient.
  const std::vector<float> losses = trainer.download_instance_losses(c.batch);
  EXPECT_LE(max_relative_error(losses, std::vector<float>(ref.losses.begin(), ref.losses.end())), 1e-4);
  const train::HeadStepStats st = trainer.download_stats();
  EXPECT_NEAR(st.mean_loss, ref.mean_loss, 1e-4 * std::max(1.0, ref.mean_loss));
  EXPECT_NEAR(st.valid_fraction, ref.valid_fraction, 1e-6);
  const auto gw = trainer.download_weight_gradients(), gb = trainer.download_bias_gradients();
  for (size_t i = 0; i < head.layers.size(); ++i) {
    EXPECT_LE(scaled_error(gw[i], ref.grads.weight[i]), 1e-4) << head.layers[i].name << ".weight";
    EXPECT_LE(scaled_error(gb[i], ref.grads.bias[i]), 1e-4) << head.layers[i].name << ".bias";
  }
}

TEST_P(HeadTrainingTest, ForwardLossAndGradientsMatchReference) {
  const Case c = GetParam();
  expect_gradients_match_reference(ctx(), c, make_head(c, 11), make_batch(c, 21), options());
}

// Homogeneous heads only.
class LargeHomogeneousOutputTest : public HeadTrainingTest {};

TEST_P(LargeHomogeneousOutputTest, MatchesReference) {
  // Trained heads push the homogeneous output o3 far up (beyond 500 in a real run): h then sits
  // in softplus's linear range (o3 between 87 and 100) or at the 1 / min_scale clamp. An fp32
  // shortcut that saturates softplus there gives wrong coordinates and a gradient on o3 that
  // changes nothing, and training diverges.
  const Case c = GetParam();
  head::HeadParams head = make_head(c, 13);
  const HostBatch h = make_batch(c, 23);
  // o3 is affine in fc3's last row: map the batch's o3 range onto [76, 116].
  double lo = INFINITY, hi = -INFINITY;
  const std::vector<double> raw = cpu_reference::head_forward(head, h.features, c.batch).raw;
  for (uint32_t i = 0; i < c.batch; ++i) {
    const double o3 = raw[size_t(i) * 4 + 3];
    lo = std::min(lo, o3);
    hi = std::max(hi, o3);
  }
  head::Layer& fc3 = head.layers.back();
  const double a = 40 / (hi - lo);
  for (uint32_t k = 0; k < fc3.in; ++k) fc3.weight[size_t(3) * fc3.in + k] *= float(a);
  fc3.bias[3] = float(a * (fc3.bias[3] - 0.5 * (lo + hi)) + 96);
  const cpu_reference::HeadActivations acts = cpu_reference::head_forward(head, h.features, c.batch);
  const double linear_from = 80 / head.spec.beta(), clamp_from = 100 - 1 / head.spec.max_scale;
  size_t linear = 0, clamped = 0;
  for (uint32_t i = 0; i < c.batch; ++i) {
    const double o3 = acts.raw[size_t(i) * 4 + 3];
    linear += o3 > linear_from && o3 < clamp_from;
    clamped += o3 > clamp_from;
  }
  ASSERT_GT(linear, 0u) << "no o3 in (" << linear_from << ", " << clamp_from << ")";
  ASSERT_GT(clamped, 0u) << "no o3 beyond " << clamp_from;
  expect_gradients_match_reference(ctx(), c, head, h, options());
}

TEST_P(HeadTrainingTest, StepsMatchCpuComposition) {
  // (3) Whole iterations (forward, loss, backward, AdamW with the one-cycle lr), one submit each.
  const Case c = GetParam();
  const head::HeadParams head = make_head(c, 12);
  const HostBatch h = make_batch(c, 22);
  DeviceBatch d = upload_batch(ctx(), h, c);
  const uint64_t total = 10;  // the warm-up ends at step 2: three steps see three learning rates
  train::HeadTrainer trainer(ctx(), head, options());
  RefOptimiser ref(head);
  for (uint64_t it = 0; it < 3; ++it) {
    gpu::Stream s(ctx());
    trainer.step(s, d.batch, it, total);
    s.submit();
    EXPECT_EQ(s.submits(), 1u);
    ref.step(h, c.batch, it, total);
    if (it != 0 && it != 2) continue;
    const head::HeadParams got = trainer.download_params();
    for (size_t i = 0; i < head.layers.size(); ++i) {
      EXPECT_LE(scaled_error(got.layers[i].weight, ref.p[2 * i]), c.step_tolerance) << head.layers[i].name << ".weight after "
                                                                       << it + 1 << " steps";
      EXPECT_LE(scaled_error(got.layers[i].bias, ref.p[2 * i + 1]), c.step_tolerance) << head.layers[i].name << ".bias after "
                                                                         << it + 1 << " steps";
    }
  }
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::ostringstream os;
  os << info.param;
  return os.str();
}

INSTANTIATE_TEST_SUITE_P(
    SmallHeads, HeadTrainingTest,
    ::testing::Values(Case{13, 16, true, 37, DType::F32, 0},   // skip projection
                      Case{16, 16, false, 29, DType::F32, 3},  // identity skip, 3 outputs, offsets
                      Case{16, 16, true, 67, DType::F16, 5},   // (4) fp16 features, identity skip
                      Case{5, 8, true, 13, DType::F16, 0},     // (4) fp16 features, skip projection
                      Case{7, 24, false, 300, DType::F32, 0},  // bias sums over two passes
                      Case{64, 128, true, 1024, DType::F16, 0, 3e-4},  // a mapping run's shapes (Subgroup GEMMs)
                      // A tuned backbone tail (map --tune-backbone): patches of 3x3 cells in front.
                      Case{5, 8, true, 37, DType::F32, 0, 1e-4, 45},     // skip projection behind it
                      // identity skip, fp16 patches: tail.0's 2,304 weights include some whose
                      // gradient is rounding alone (the gradients themselves match to 1e-4 above)
                      Case{16, 16, false, 29, DType::F16, 3, 3e-3, 144},
                      Case{64, 128, true, 1024, DType::F16, 0, 3e-4, 576}),  // XFeat's fusion.1-2 with a mapping run's head
    case_name);

INSTANTIATE_TEST_SUITE_P(
    HomogeneousHeads, LargeHomogeneousOutputTest,
    ::testing::Values(Case{13, 16, true, 37, DType::F32, 0}, Case{5, 8, true, 13, DType::F16, 0},
                      Case{64, 128, true, 1024, DType::F16, 0}),
    case_name);

class HeadTrainingDeterminism : public GpuTest {};

TEST_F(HeadTrainingDeterminism, SameInputsGiveBitIdenticalParameters) {
  // (5) No atomics and fixed reduction orders: two trainers, same inputs, same bits.
  const Case c{11, 16, true, 41, DType::F32, 0};
  const head::HeadParams head = make_head(c, 13);
  const HostBatch h = make_batch(c, 23);
  DeviceBatch d = upload_batch(ctx(), h, c);
  std::vector<head::HeadParams> results;
  train::HeadTrainerOptions o;
  o.max_batch = c.batch;
  for (int run = 0; run < 2; ++run) {
    train::HeadTrainer trainer(ctx(), head, o);
    for (uint64_t it = 0; it < 2; ++it) {
      gpu::Stream s(ctx());
      trainer.step(s, d.batch, it, 5);
      s.submit();
    }
    results.push_back(trainer.download_params());
  }
  for (size_t i = 0; i < head.layers.size(); ++i) {
    const head::Layer &a = results[0].layers[i], &b = results[1].layers[i];
    EXPECT_EQ(std::memcmp(a.weight.data(), b.weight.data(), a.weight.size() * 4), 0) << a.name;
    EXPECT_EQ(std::memcmp(a.bias.data(), b.bias.data(), a.bias.size() * 4), 0) << a.name;
    EXPECT_NE(a.weight, head.layers[i].weight) << a.name << " was not updated";
  }
}

TEST_F(HeadTrainingDeterminism, RejectsOversizedBatch) {
  const Case c{5, 8, true, 13, DType::F32, 0};
  const head::HeadParams head = make_head(c, 14);
  const HostBatch h = make_batch(c, 24);
  DeviceBatch d = upload_batch(ctx(), h, c);
  train::HeadTrainerOptions o;
  o.max_batch = 12;
  train::HeadTrainer trainer(ctx(), head, o);
  gpu::Stream s(ctx());
  EXPECT_THROW(trainer.step(s, d.batch, 0, 1), Error);
}

TEST_F(HeadTrainingDeterminism, LossFallsOnAFixedBatch) {
  // Smoke test of the whole loop: repeated steps on one batch lower the loss. The dyntanh width
  // shrinks over the schedule, which lowers the loss by itself, so the loss before and after is
  // measured at the same schedule point (iteration 0: w = 51 px) from the GPU's own reduction.
  const Case c{8, 16, true, 64, DType::F32, 0};
  const head::HeadParams head = make_head(c, 15);
  const HostBatch h = make_batch(c, 25);
  DeviceBatch d = upload_batch(ctx(), h, c);
  train::HeadTrainerOptions o;
  o.max_batch = c.batch;
  o.lr.max_lr = 0.05;
  train::HeadTrainer trainer(ctx(), head, o);
  const uint64_t total = 100;
  auto loss_at_start_of_schedule = [&] {
    gpu::Stream s(ctx());
    trainer.record_gradients(s, d.batch, 0, total);
    s.submit();
    return trainer.download_stats();
  };
  const train::HeadStepStats before = loss_at_start_of_schedule();
  for (uint64_t it = 0; it < total; ++it) {
    gpu::Stream s(ctx());
    trainer.step(s, d.batch, it, total);
    s.submit();
  }
  const train::HeadStepStats after = loss_at_start_of_schedule();
  EXPECT_LT(after.mean_loss, 0.8 * before.mean_loss) << "before " << before.mean_loss << ", after " << after.mean_loss;
  EXPECT_GE(after.valid_fraction, before.valid_fraction);
}

class GatherBatchTest : public GpuTest, public ::testing::WithParamInterface<DType> {};

TEST_P(GatherBatchTest, CopiesRowsAndTargetsExactly) {
  const DType t = GetParam();
  if (t == DType::F16) skip_without_fp16();
  const uint32_t capacity = 50, channels = 13, slots = 30, off = 3;
  std::vector<float> features = random_vector(size_t(capacity) * channels, 31), pixels = random_vector(capacity * 2, 32, 0, 640);
  if (t == DType::F16) features = round_to_half(features);
  std::vector<uint32_t> visits(capacity), pairs;
  for (uint32_t i = 0; i < capacity; ++i) visits[i] = i * 37 + 5;
  // 23 distinct slots in a scrambled order, one source index past the chunk (reads the last
  // instance) and one pair aimed past the batch (skipped).
  for (uint32_t k = 0; k < 23; ++k) pairs.insert(pairs.end(), {(k * 17 + 4) % capacity, (k * 7 + 2) % slots});
  pairs.insert(pairs.end(), {capacity + 9, 27u, 0u, slots + 4});  // slot 27 is free
  const uint32_t count = uint32_t(pairs.size() / 2);
  auto words = [&](const std::vector<uint32_t>& v) {
    const std::vector<uint32_t> w = padded(v, off);
    gpu::Buffer b = ctx().create_buffer(w.size() * 4, "words");
    ctx().upload(b, w.data(), w.size() * 4);
    return b;
  };
  const std::vector<uint32_t> targets = pack_targets(pixels, visits);
  gpu::Buffer sf = upload(padded(features, off), t), st = words(targets), pr = words(pairs);
  const std::vector<float> sentinel_f(size_t(slots) * channels + off, -7.0f);
  gpu::Buffer df = upload(sentinel_f, t), dt = words(std::vector<uint32_t>(slots * 3, 0xdeadu));
  const size_t es = nn::dtype_bytes(t);
  gpu::Stream s(ctx());
  train::gather_batch(s, {count, channels, t, capacity, {&sf, off * es}, {&st, off * 4}, {&pr, off * 4}, slots,
                          {&df, off * es}, {&dt, off * 4}});
  s.submit();

  std::vector<float> want_f(sentinel_f.begin() + off, sentinel_f.end());
  std::vector<uint32_t> want_t(slots * 3, 0xdeadu);
  for (uint32_t k = 0; k < count; ++k) {
    const uint32_t src = std::min(pairs[2 * k], capacity - 1), dst = pairs[2 * k + 1];
    if (dst >= slots) continue;
    for (uint32_t c = 0; c < channels; ++c) want_f[dst * channels + c] = features[src * channels + c];
    for (uint32_t w = 0; w < 3; ++w) want_t[3 * dst + w] = targets[3 * src + w];
  }
  std::vector<float> got_f = download(df, sentinel_f.size(), t);
  std::vector<uint32_t> got_t(slots * 3 + off);
  ctx().download(dt, got_t.data(), got_t.size() * 4);
  EXPECT_EQ(std::vector<float>(got_f.begin() + off, got_f.end()), want_f);
  EXPECT_EQ(std::vector<uint32_t>(got_t.begin() + off, got_t.end()), want_t);
  EXPECT_EQ(got_f[0], -7.0f);  // nothing before the destination's offset
}

INSTANTIATE_TEST_SUITE_P(Types, GatherBatchTest, ::testing::Values(DType::F32, DType::F16),
                         [](const ::testing::TestParamInfo<DType>& info) { return nn::dtype_suffix(info.param); });

// A tail at a tenth of the head's learning rate (map --tune-lr-scale): its parameters are a
// separate AdamW group, the head's step as at scale 1. At 0 the tail's weights stay put but for
// the weight decay of a zero rate, i.e. exactly.
TEST_F(HeadTrainingDeterminism, TailStepsAtItsOwnLearningRate) {
  const Case c{5, 8, true, 37, DType::F32, 0, 1e-4, 45};
  const head::HeadParams head = make_head(c, 12);
  const HostBatch h = make_batch(c, 22);
  DeviceBatch d = upload_batch(ctx(), h, c);
  for (double scale : {0.1, 0.0}) {
    train::HeadTrainerOptions o;
    o.max_batch = c.batch;
    o.tail_lr_scale = scale;
    train::HeadTrainer trainer(ctx(), head, o);
    RefOptimiser ref(head);
    ref.tail_lr_scale = scale;
    for (uint64_t it = 0; it < 3; ++it) {
      gpu::Stream s(ctx());
      trainer.step(s, d.batch, it, 10);
      s.submit();
      ref.step(h, c.batch, it, 10);
    }
    const head::HeadParams got = trainer.download_params();
    for (size_t i = 0; i < head.layers.size(); ++i) {
      EXPECT_LE(scaled_error(got.layers[i].weight, ref.p[2 * i]), c.step_tolerance) << head.layers[i].name << " at " << scale;
      EXPECT_LE(scaled_error(got.layers[i].bias, ref.p[2 * i + 1]), c.step_tolerance) << head.layers[i].name << " at " << scale;
    }
    if (scale == 0) {
      EXPECT_EQ(got.layers[0].weight, head.layers[0].weight);
      EXPECT_EQ(got.layers[1].bias, head.layers[1].bias);
      EXPECT_NE(got.layers[2].weight, head.layers[2].weight);
    }
  }
}

}  // namespace focustune::test
