// The CPU references training is built on: ACE's loss and its gradient, the head's backward pass,
// AdamW and the schedules; checked against finite differences, hand-computed values, and PyTorch
// (ACE's head file run by a PyTorch head written from the paper; torch's AdamW and OneCycleLR).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "common/number_text.h"
#include "common/numeric.h"
#include "common/random.h"
#include "cpu_reference/adamw.h"
#include "cpu_reference/head.h"
#include "cpu_reference/reprojection_loss.h"
#include "io/ace_head_file.h"
#include "head/dehomogenise.h"
#include "head/head_spec.h"
#include "python_reference.h"
#include "shared_data.h"
#include "test_files.h"
#include "torch_pt_writer.h"
#include "train/schedule.h"

namespace focustune::test {
namespace {

using cpu_reference::LossInstance;

LossInstance camera(uint64_t seed) {
  CounterRng r(seed);
  LossInstance in;
  const Eigen::Vector3d axis = Eigen::Vector3d(r.uniform() - 0.5, r.uniform() - 0.5, r.uniform() - 0.5).normalized();
  in.rotation = Eigen::AngleAxisd(r.uniform() * 3, axis).toRotationMatrix();
  in.translation = Eigen::Vector3d(r.uniform() - 0.5, r.uniform() - 0.5, r.uniform() * 2);
  in.K << 500 + 100 * r.uniform(), 0, 300 + 40 * r.uniform(), 0, 480 + 90 * r.uniform(), 230 + 30 * r.uniform(), 0, 0,
      1;  // fx != fy, off-centre principal point
  in.target = Eigen::Vector2d(640 * r.uniform(), 480 * r.uniform());
  return in;
}

// A scene point at camera depth `depth` whose projection lies `offset` px from the target.
Eigen::Vector3d point_at(const LossInstance& in, double depth, const Eigen::Vector2d& offset) {
  const Eigen::Vector3d ray = in.K.inverse() * Eigen::Vector3d(in.target.x() + offset.x(), in.target.y() + offset.y(), 1);
  return in.rotation.transpose() * (ray * depth - in.translation);
}

TEST(ReprojectionLoss, GradientMatchesFiniteDifferencesInEveryRegime) {
  struct Case {
    double depth;
    Eigen::Vector2d offset;
    bool valid;
    const char* what;
  };
  const Case cases[] = {{3.0, {4.3, -2.1}, true, "valid, small error"},
                        {2.0, {-300.7, 120.2}, true, "valid, large error (tanh saturating)"},
                        {5.0, {800.0, 400.0}, false, "error above 1000 px"},
                        {0.05, {3.0, 1.0}, false, "closer than 0.1 m (projection clamped)"},
                        {-2.0, {3.0, 1.0}, false, "behind the camera"},
                        {1500.0, {1.0, 1.0}, false, "farther than 1000 m"}};
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const LossInstance in = camera(seed);
    for (const Case& c : cases) {
      for (double w : {50.0, 7.5, 1.0}) {
        const Eigen::Vector3d x = point_at(in, c.depth, c.offset);
        const auto v = cpu_reference::reprojection_loss(x, in, w);
        EXPECT_EQ(v.valid, c.valid) << c.what;
        for (int k = 0; k < 3; ++k) {
          const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
          Eigen::Vector3d xp = x, xm = x;
          xp[k] += h;
          xm[k] -= h;
          const double fd =
              (cpu_reference::reprojection_loss(xp, in, w).loss - cpu_reference::reprojection_loss(xm, in, w).loss) / (2 * h);
          EXPECT_NEAR(v.gradient[k], fd, 1e-5 * std::max(1.0, std::abs(fd))) << c.what << " w=" << w << " k=" << k;
        }
      }
    }
  }
}

TEST(ReprojectionLoss, HandComputedValues) {
  LossInstance in;
  in.rotation.setIdentity();
  in.translation.setZero();
  in.K << 100, 0, 50, 0, 200, 40, 0, 0, 1;
  in.target = Eigen::Vector2d(60, 40);
  // x = (0.2, 0, 2): u = (100 * 0.1 + 50, 40) = (60, 40): on target.
  auto v = cpu_reference::reprojection_loss({0.2, 0, 2}, in, 50);
  EXPECT_TRUE(v.valid);
  EXPECT_NEAR(v.loss, 0, 1e-12);
  // x = (0.4, 0.1, 2): u = (70, 50), e = 20, loss = 50 tanh(0.4).
  v = cpu_reference::reprojection_loss({0.4, 0.1, 2}, in, 50);
  EXPECT_NEAR(v.error, 20, 1e-9);
  EXPECT_NEAR(v.loss, 50 * std::tanh(0.4), 1e-9);
  // Behind the camera: pulled to 10 m along the target's ray, K^-1 (60, 40, 1) * 10 = (1, 0, 10).
  v = cpu_reference::reprojection_loss({0.5, 0.5, -1}, in, 50);
  EXPECT_FALSE(v.valid);
  EXPECT_NEAR(v.loss, 0.5 + 0.5 + 11, 1e-9);
}

head::HeadSpec small_spec(uint32_t in, bool homogeneous) {
  head::HeadSpec s;
  s.in_channels = in;
  s.width = 8;
  s.blocks = 1;
  s.homogeneous = homogeneous;
  return s;
}

TEST(HeadReference, DehomogenisationJacobianIncludingTheClamp) {
  const head::HeadSpec spec;  // ACE's: max_scale 4, min_scale 0.01
  const Eigen::Vector3d mean(0.3, -1, 2);
  for (double o3 : {-8.0, -0.7, 0.0, 0.9, 6.0, 500.0}) {  // 500: h clamped to 1 / min_scale
    const double raw[4] = {1.3, -0.4, 2.2, o3};
    double s[3], jac[3][4];
    head::dehomogenise(spec, raw, mean, s, jac);
    if (o3 == 0.0) {
      EXPECT_NEAR(s[0], 1.3 + 0.3, 1e-12);  // softplus(0) + 1/4 == 1
    }
    if (o3 == 500.0) {
      EXPECT_NEAR(s[0], 1.3 / 100 + 0.3, 1e-12);
    }
    for (int c = 0; c < 4; ++c) {
      double rp[4] = {raw[0], raw[1], raw[2], raw[3]}, rm[4] = {raw[0], raw[1], raw[2], raw[3]};
      rp[c] += 1e-6;
      rm[c] -= 1e-6;
      double sp[3], sm[3], j[3][4];
      head::dehomogenise(spec, rp, mean, sp, j);
      head::dehomogenise(spec, rm, mean, sm, j);
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(jac[r][c], (sp[r] - sm[r]) / 2e-6, 1e-6) << "o3=" << o3;
    }
  }
}

// d (sum_b g_b . scene_b) / d every parameter and input, against central differences.
void check_backward(const head::HeadSpec& spec) {
  SCOPED_TRACE("in " + std::to_string(spec.in_channels) + ", tail " + std::to_string(spec.tail_inputs));
  head::HeadParams head = head::init_head(spec, 3);
  head.mean = Eigen::Vector3d(0.5, -0.2, 1.0);
  const size_t batch = 5;
  const std::vector<float> x = random_vector(batch * spec.input_channels(), 17, -1.0f, 1.0f);
  const std::vector<float> gf = random_vector(batch * 3, 18, -1.0f, 1.0f);
  const std::vector<double> g(gf.begin(), gf.end());
  auto objective = [&](const head::HeadParams& h, const std::vector<float>& in) {
    const auto a = cpu_reference::head_forward(h, in, batch);
    double s = 0;
    for (size_t i = 0; i < g.size(); ++i) s += g[i] * a.scene[i];
    return s;
  };
  const auto grads = cpu_reference::head_backward(head, cpu_reference::head_forward(head, x, batch), g);
  const double base = objective(head, x);
  size_t checked = 0, kinks = 0;
  for (size_t li = 0; li < head.layers.size(); ++li) {
    for (int which = 0; which < 2; ++which) {
      std::vector<float>& values = which ? head.layers[li].bias : head.layers[li].weight;
      const std::vector<double>& analytic = which ? grads.bias[li] : grads.weight[li];
      for (size_t k = 0; k < values.size(); k += 3) {
        const float orig = values[k];
        values[k] = orig + 1e-3f;
        const double up = objective(head, x), hp = double(values[k]) - orig;
        values[k] = orig - 1e-3f;
        const double down = objective(head, x), hm = orig - double(values[k]);
        values[k] = orig;
        const double fd = (up - down) / (hp + hm);
        // A ReLU crossing zero within the step makes the one-sided slopes differ by far more than
        // the curvature does: the function has no derivative to compare there. A deeper net
        // has more units to cross, so a few such steps are allowed, never many.
        const double right = (up - base) / hp, left = (base - down) / hm;
        if (std::abs(right - left) > 1e-3 * std::max(1.0, std::abs(fd))) {
          ++kinks;
          continue;
        }
        EXPECT_NEAR(analytic[k], fd, 2e-5 * std::max(1.0, std::abs(fd))) << head.layers[li].name << (which ? ".bias[" : ".weight[") << k << "]";
        ++checked;
      }
    }
  }
  EXPECT_LE(kinks * 20, checked) << kinks << " of " << checked + kinks << " steps crossed a ReLU kink";
  std::vector<float> xx = x;
  for (size_t k = 0; k < x.size(); ++k) {
    xx[k] = x[k] + 1e-3f;
    const double up = objective(head, xx), hp = double(xx[k]) - x[k];
    xx[k] = x[k] - 1e-3f;
    const double down = objective(head, xx), hm = x[k] - double(xx[k]);
    xx[k] = x[k];
    EXPECT_NEAR(grads.input[k], (up - down) / (hp + hm), 2e-5) << "input[" << k << "]";
  }
  EXPECT_GT(checked, 100u);
}

TEST(HeadReference, BackwardMatchesFiniteDifferences) {
  check_backward(small_spec(5, true));   // projecting skip, homogeneous output
  check_backward(small_spec(8, true));   // identity skip
  check_backward(small_spec(6, false));  // plain 3-d output
  // A tuned backbone tail in front (map --tune-backbone): its two layers and the patch input
  // are checked against finite differences like the head's own.
  head::HeadSpec tail = small_spec(5, true);
  tail.tail_inputs = 9 * 5;  // a 3x3 patch of 5 channels
  check_backward(tail);
  tail.in_channels = 8;  // identity skip behind the tail
  tail.tail_inputs = 16;
  check_backward(tail);
}

TEST(HeadReference, TailLayersComeFirstAndKeepTheHeadsInitialisation) {
  head::HeadSpec plain = small_spec(5, true);
  head::HeadSpec tuned = plain;
  tuned.tail_inputs = 45;
  const std::vector<head::Layer> shapes = head::head_layer_shapes(tuned);
  ASSERT_EQ(shapes.size(), head::head_layer_shapes(plain).size() + 2);
  EXPECT_EQ(shapes[0].name, "tail.0");
  EXPECT_EQ(shapes[0].in, 45u);
  EXPECT_EQ(shapes[0].out, 5u);
  EXPECT_TRUE(shapes[0].relu);
  EXPECT_EQ(shapes[1].name, "tail.1");
  EXPECT_EQ(shapes[1].in, 5u);
  EXPECT_FALSE(shapes[1].relu);
  EXPECT_EQ(tuned.input_channels(), 45u);
  EXPECT_EQ(plain.input_channels(), 5u);
  // The same seed gives the same head behind the tail.
  const head::HeadParams a = head::init_head(plain, 7), b = head::init_head(tuned, 7);
  for (size_t i = 0; i < a.layers.size(); ++i) {
    EXPECT_EQ(b.layers[i + 2].name, a.layers[i].name);
    EXPECT_EQ(b.layers[i + 2].weight, a.layers[i].weight);
  }
  // set_tail checks sizes and puts the weights in.
  head::HeadParams c = b;
  const std::vector<float> w0(45 * 5, 0.25f), b0(5, 0.5f), w1(25, -1.0f), b1(5, 2.0f);
  head::set_tail(c, w0, b0, w1, b1);
  EXPECT_EQ(c.layer("tail.0").weight, w0);
  EXPECT_EQ(c.layer("tail.1").bias, b1);
  EXPECT_THROW(head::set_tail(c, w1, b0, w1, b1), Error);
  head::HeadParams d = a;
  EXPECT_THROW(head::set_tail(d, w0, b0, w1, b1), Error);
}

TEST(HeadReference, InitialisationIsPyTorchsDefaultAndDeterministic) {
  const head::HeadSpec spec;  // 64 -> 512
  const head::HeadParams a = head::init_head(spec, 7), b = head::init_head(spec, 7), c = head::init_head(spec, 8);
  EXPECT_EQ(a.layers.front().name, "head_skip");
  EXPECT_EQ(a.layers.back().name, "fc3");
  EXPECT_EQ(a.layers.size(), 10u);
  EXPECT_EQ(a.parameter_count(), size_t(2 * (64 * 512 + 512) + 7 * (512 * 512 + 512) + 4 * 512 + 4));
  EXPECT_EQ(head::parameter_count(spec), a.parameter_count());
  EXPECT_EQ(a.layers[3].weight, b.layers[3].weight);
  EXPECT_NE(a.layers[3].weight, c.layers[3].weight);
  for (const head::Layer& l : a.layers) {
    const double bound = 1 / std::sqrt(double(l.in));
    double lo = 0, hi = 0, sum = 0;
    for (float w : l.weight) lo = std::min(lo, double(w)), hi = std::max(hi, double(w)), sum += w;
    EXPECT_LE(hi, bound);
    EXPECT_GE(lo, -bound);
    EXPECT_GT(hi, 0.95 * bound) << l.name;  // uniform over the whole range
    EXPECT_NEAR(sum / l.weight.size(), 0, 0.05 * bound) << l.name;
  }
}

TEST(Schedules, OneCycleAndDyntanhHandValues) {
  const uint64_t total = 1000;
  EXPECT_NEAR(train::one_cycle_lr(0, total), 2e-4, 1e-15);
  EXPECT_NEAR(train::one_cycle_lr(299, total), 5e-3, 1e-15);  // warm-up ends at 0.3 * total - 1
  EXPECT_NEAR(train::one_cycle_lr(999, total), 2e-8, 1e-18);
  // Half-way through the warm-up the cosine is at its midpoint.
  EXPECT_NEAR(train::one_cycle_lr(1, 10), (2e-4 + 5e-3) / 2, 1e-15);  // warm-up 0..2: step 1 is its midpoint
  // A shorter warm-up (map --warmup 0.1): the peak at step 0.1 * 1000 - 1 = 99, the annealing's
  // midpoint half-way from there to step 999, the same end.
  train::OneCycle short_warmup;
  short_warmup.pct_start = 0.1;
  EXPECT_NEAR(train::one_cycle_lr(0, total, short_warmup), 2e-4, 1e-15);
  EXPECT_NEAR(train::one_cycle_lr(99, total, short_warmup), 5e-3, 1e-15);
  EXPECT_NEAR(train::one_cycle_lr(549, total, short_warmup), (5e-3 + 2e-8) / 2, 1e-15);
  EXPECT_NEAR(train::one_cycle_lr(999, total, short_warmup), 2e-8, 1e-18);
  // No warm-up: PyTorch's warm-up phase then ends at step -1, so step 0 is already 1/1000 of the
  // way down the cosine from the peak.
  short_warmup.pct_start = 0;
  EXPECT_NEAR(train::one_cycle_lr(0, total, short_warmup), 2e-8 + (5e-3 - 2e-8) / 2 * (std::cos(M_PI / 1000) + 1), 1e-15);
  EXPECT_NEAR(train::one_cycle_lr(999, total, short_warmup), 2e-8, 1e-18);
  EXPECT_NEAR(train::dyntanh_width(0, 100), 51, 1e-12);
  EXPECT_NEAR(train::dyntanh_width(100, 100), 1, 1e-12);
  EXPECT_NEAR(train::dyntanh_width(50, 100), std::sqrt(0.75) * 50 + 1, 1e-12);
}

TEST(Schedules, OneCycleMatchesPyTorch) {
  FT_REQUIRE_PYTHON(python, "torch");
  const std::string out = temp_path("onecycle.txt");
  const char* script = R"PY(
import sys, torch
p = torch.nn.Parameter(torch.zeros(1))
opt = torch.optim.AdamW([p], lr=5e-3)
sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=5e-3, total_steps=2496, pct_start=float(sys.argv[2]),
                                            cycle_momentum=False)
with open(sys.argv[1], "w") as f:
    for step in range(2496):
        f.write("%.17g\n" % opt.param_groups[0]["lr"])
        opt.step()
        sched.step()
)PY";
  // ACE's warm-up share and two of `map --warmup`'s.
  for (const double warmup : {0.3, 0.1, 0.0}) {
    train::OneCycle c;
    c.pct_start = warmup;
    ASSERT_EQ(run_python(python, script, shell_quote(out) + " " + number_text(warmup, 17)), 0);
    std::ifstream f(out);
    double lr;
    uint64_t step = 0;
    while (f >> lr) {
      EXPECT_NEAR(train::one_cycle_lr(step, 2496, c), lr, 1e-12 * 5e-3 + 1e-9 * lr) << "warm-up " << warmup << " step " << step;
      ++step;
    }
    EXPECT_EQ(step, 2496u) << "warm-up " << warmup;
  }
  std::remove(out.c_str());
}

TEST(AdamW, FirstStepByHandAndThreeStepsAgainstPyTorch) {
  // Step 1 from zero moments: m = 0.1 g, v = 0.001 g^2, so the update is lr * g / (|g| + eps').
  train::AdamWOptions o;
  o.lr = 0.01;
  std::vector<double> p{1.0, -2.0}, m(2, 0.0), v(2, 0.0);
  cpu_reference::adamw_step(p, m, v, {0.5, -4.0}, 1, o);
  EXPECT_NEAR(p[0], 1.0 * (1 - 0.01 * 0.01) - 0.01 * 0.5 / (0.5 + 1e-8), 1e-12);
  EXPECT_NEAR(p[1], -2.0 * (1 - 0.01 * 0.01) + 0.01 * 4.0 / (4.0 + 1e-8), 1e-12);

  FT_REQUIRE_PYTHON(python, "torch");
  const std::string out = temp_path("adamw.txt");
  const char* script = R"PY(
import sys, torch
p = torch.nn.Parameter(torch.tensor([1.0, -2.0, 0.3], dtype=torch.float64))
opt = torch.optim.AdamW([p], lr=0.01, betas=(0.9, 0.999), eps=1e-8, weight_decay=0.01)
grads = [[0.5, -4.0, 1e-9], [0.2, 3.0, -0.5], [-0.1, 0.0, 2.0]]
for g in grads:
    p.grad = torch.tensor(g, dtype=torch.float64)
    opt.step()
with open(sys.argv[1], "w") as f:
    f.write(" ".join("%.17g" % x for x in p.tolist()))
)PY";
  ASSERT_EQ(run_python(python, script, shell_quote(out)), 0);
  std::vector<double> q{1.0, -2.0, 0.3}, qm(3, 0.0), qv(3, 0.0);
  const std::vector<std::vector<double>> grads{{0.5, -4.0, 1e-9}, {0.2, 3.0, -0.5}, {-0.1, 0.0, 2.0}};
  for (size_t t = 0; t < grads.size(); ++t) cpu_reference::adamw_step(q, qm, qv, grads[t], t + 1, o);
  std::ifstream f(out);
  for (double want : q) {
    double got;
    ASSERT_TRUE(f >> got);
    EXPECT_NEAR(want, got, 1e-14);
  }
  std::remove(out.c_str());
}

TEST(HeadReference, AceHeadFilesAreReadAndCheckedByName) {
  head::HeadSpec spec = small_spec(5, true);
  spec.blocks = 2;
  const head::HeadParams h = head::init_head(spec, 4);
  std::vector<PtTensor> t;
  for (const head::Layer& l : h.layers) {
    t.push_back({l.name + ".weight", {l.out, l.in, 1, 1}, l.weight, PtType::F16});
    t.push_back({l.name + ".bias", {l.out}, l.bias, PtType::F16});
  }
  t.push_back({"mean", {1, 3, 1, 1}, {0.5f, -1.0f, 2.0f}, PtType::F16});
  for (auto [name, v] : std::vector<std::pair<const char*, float>>{
           {"max_scale", 4.0f}, {"min_scale", 0.01f}, {"max_inv_scale", 0.25f}, {"min_inv_scale", 100.0f}, {"h_beta", 0.924f}})
    t.push_back({name, {1}, {v}, PtType::F16});
  const std::string path = temp_path("small_head.pt");
  write_torch_pt(path, t);
  const head::HeadParams r = io::load_ace_head(path);
  EXPECT_EQ(r.spec.in_channels, 5u);
  EXPECT_EQ(r.spec.width, 8u);
  EXPECT_EQ(r.spec.blocks, 2u);
  EXPECT_EQ(r.layers.size(), h.layers.size());
  EXPECT_FLOAT_EQ(r.layer("1c2").weight[3], round_to_half(std::vector<float>{h.layer("1c2").weight[3]})[0]);
  EXPECT_EQ(r.mean, Eigen::Vector3d(0.5, -1.0, 2.0));
  EXPECT_NEAR(r.spec.min_scale, 0.01, 1e-12);

  t.erase(t.begin() + 5);  // res3_conv2.bias
  write_torch_pt(path, t);
  try {
    io::load_ace_head(path);
    ADD_FAILURE() << "a head without res3_conv2.bias was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Format);
    EXPECT_NE(std::string(e.what()).find("res3_conv2.bias"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

// ACE's own head file run by our reference and by a PyTorch head written from the paper's
// description (tools/reference/ace_head.py) on the same random descriptors.
TEST(HeadReference, AceHeadFileMatchesPyTorch) {
  const std::string path = shared_path("reference/ace-xfeat-uniform/head.pt");
  if (path.empty()) GTEST_SKIP() << "SHARED DATA MISSING: reference/ace-xfeat-uniform/head.pt under " << shared_root();
  const head::HeadParams h = io::load_ace_head(path);
  EXPECT_EQ(h.spec.in_channels, 64u);
  EXPECT_EQ(h.spec.blocks, 1u);
  EXPECT_TRUE(h.spec.homogeneous);
  EXPECT_TRUE(h.spec.has_skip_projection());
  EXPECT_NEAR(h.spec.beta(), std::log(2.0) / 0.75, 2e-4);  // stored in fp16
  FT_REQUIRE_PYTHON(python, "torch numpy");
  const size_t batch = 37;
  const std::vector<float> x = random_vector(batch * 64, 23, -0.5f, 0.5f);
  const std::string in = temp_path("head_in.npy"), out = temp_path("head_out.txt");
  {
    std::ofstream f(in + ".txt");
    for (float v : x) f << v << "\n";
  }
  const std::string script = "import sys; sys.path.insert(0, '" + std::string(FOCUSTUNE_SOURCE_DIR) +
                             "/tools/reference'); import ace_head; ace_head.main()";
  ASSERT_EQ(run_python(python, script, shell_quote(path) + " " + shell_quote(in + ".txt") + " " + std::to_string(batch) +
                                           " " + shell_quote(out)),
            0);
  // Our reference reads the descriptors exactly as printed.
  std::vector<float> xs;
  {
    std::ifstream f(in + ".txt");
    for (float v; f >> v;) xs.push_back(v);
  }
  const auto a = cpu_reference::head_forward(h, xs, batch);
  std::ifstream f(out);
  double scale = 0, err = 0;
  for (size_t i = 0; i < batch * 3; ++i) {
    double want;
    ASSERT_TRUE(f >> want);
    scale = std::max(scale, std::abs(want));
    err = std::max(err, std::abs(want - a.scene[i]));
  }
  EXPECT_LE(err / scale, 1e-6) << "max abs error " << err;
  std::remove((in + ".txt").c_str());
  std::remove(out.c_str());
}

}  // namespace
}  // namespace focustune::test
