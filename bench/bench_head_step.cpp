// One ACE head training iteration (forward, loss, backward, AdamW) with 64-d fp16 features
// (XFeat's), ours on the Vulkan device against the same step in PyTorch on the CPU of this machine
// (Debian's python3-torch, an embedded script run through /usr/bin/python3), measured in the same
// run, at two shapes: ACE's batch of 5120 and width 512 ("head_step_b5120_w512/focustune" and
// ".../pytorch") and the `fast` budget's batch of 1024 and width 128 ("head_step_b1024_w128/...").
// The GFLOPS counter counts the GEMM work of the step.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <unistd.h>

#include "bench_common.h"
#include "common/numeric.h"
#include "gpu/stream.h"
#include "head/head_spec.h"
#include "mapping/training_buffer.h"
#include "nn/tensor_io.h"
#include "train/head_trainer.h"

namespace focustune::bench {
namespace {

constexpr uint32_t kIn = 64;

struct StepShape {
  uint32_t batch, width;
  int pytorch_steps;  // timed steps of the PyTorch script
};

head::HeadSpec spec(const StepShape& sh) {
  head::HeadSpec s;
  s.in_channels = kIn;
  s.width = sh.width;
  return s;
}

// Forward 2 B in out per layer; backward a weight-gradient GEMM per layer and a data-gradient
// GEMM for every layer but those reading the (frozen) features.
double step_flops(const StepShape& sh) {
  double f = 0;
  for (const head::Layer& l : head::head_layer_shapes(spec(sh))) {
    const double one = 2.0 * sh.batch * l.in * l.out;
    f += (l.in == kIn) ? 2 * one : 3 * one;
  }
  return f;
}

void ours(benchmark::State& state, StepShape sh) {
  const uint32_t batch = sh.batch;
  gpu::Context& ctx = context();
  if (!ctx.info().storage_16bit) return state.SkipWithError("no 16-bit storage");
  const head::HeadParams init = head::init_head(spec(sh), 1);
  train::HeadTrainerOptions o;
  o.max_batch = batch;
  train::HeadTrainer trainer(ctx, init, o);
  gpu::Buffer features = nn::upload_floats(ctx, random_vector(size_t(batch) * kIn, 2), nn::DType::F16, "features");
  // Targets: a pixel (x, y as fp32) and visit row 0 per instance.
  const std::vector<float> pixels = random_vector(size_t(batch) * 2, 3, 0, 480);
  std::vector<float> targets;
  for (size_t i = 0; i < batch; ++i) targets.insert(targets.end(), {pixels[2 * i], pixels[2 * i + 1], 0.0f});
  gpu::Buffer gtargets = nn::upload_floats(ctx, targets, nn::DType::F32, "targets");  // 0.0f is visit 0's bits
  mapping::VisitRecord r{{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 2}, {500, 500, 320, 240}};
  gpu::Buffer table = ctx.create_buffer(sizeof r, "visit table");
  ctx.upload(table, &r, sizeof r);
  train::HeadBatch b;
  b.size = batch;
  b.features = {&features};
  b.feature_type = nn::DType::F16;
  b.targets = {&gtargets};
  b.visit_table = {&table};
  b.visit_count = 1;
  uint64_t it = 0;
  {
    gpu::Stream s(ctx);  // pipelines compiled outside the timing
    trainer.step(s, b, it++, 1000);
    s.submit();
  }
  ctx.profiler().clear();
  gpu::Stream s(ctx);  // one stream for all steps, as mapping's training loop holds
  for (auto _ : state) {
    trainer.step(s, b, it++, 1000);
    s.submit();
  }
  if (ctx.options().profile) ctx.profiler().print(std::cerr);  // FOCUSTUNE_PROFILE=1: where a step goes
  state.counters["GFLOPS"] = flops_counter(step_flops(sh));
}

const char* kScript = R"PY(
import math, sys, time, torch
B, C, W, iters = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
torch.manual_seed(0)
def lin(i, o): return torch.nn.Linear(i, o)
layers = [lin(C, W)] + [lin(C if k == 0 else W, W) for k in range(3)] + [lin(W, W) for _ in range(5)] + [lin(W, 4)]
params = [p for l in layers for p in l.parameters()]
opt = torch.optim.AdamW(params, lr=2e-4, betas=(0.9, 0.999), eps=1e-8, weight_decay=0.01)
x = torch.rand(B, C).half()
target = torch.rand(B, 2) * 480
R = torch.eye(3); t = torch.tensor([0.0, 0.0, 2.0]); K = torch.tensor([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]])
beta = math.log(2) / (1 - 1 / 4)
def step(w):
    xf = x.float()
    skip, r = layers[0](xf), xf
    for l in layers[1:4]: r = torch.relu(l(r))
    res = skip + r
    y = res
    for l in layers[4:7]: y = torch.relu(l(y))
    res = res + y
    y = res
    for l in layers[7:9]: y = torch.relu(l(y))
    o = layers[9](y)
    h = torch.clamp(torch.nn.functional.softplus(o[:, 3:], beta=beta) + 0.25, max=100.0)
    sc = o[:, :3] / h
    c = sc @ R.T + t
    p = c @ K.T
    pz = torch.clamp(p[:, 2:], min=0.1)
    e = (p[:, :2] / pz - target).abs().sum(1)
    valid = (c[:, 2] >= 0.1) & (c[:, 2] <= 1000) & (e <= 1000)
    tc = 10 * torch.cat([target, torch.ones(B, 1)], 1) @ torch.linalg.inv(K).T
    loss = torch.where(valid, w * torch.tanh(e / w), (c - tc).abs().sum(1)).sum() / B
    opt.zero_grad(); loss.backward(); opt.step()
step(50.0)
t0 = time.time()
for _ in range(iters): step(50.0)
print("head_step", (time.time() - t0) / iters * 1000.0)
)PY";

void pytorch(benchmark::State& state, StepShape sh) {
  char path[] = "/tmp/focustune_bench_head_stepXXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return state.SkipWithError("cannot create a temporary file for the PyTorch script");
  const std::string script = kScript;
  const bool written = write(fd, script.data(), script.size()) == ssize_t(script.size());
  close(fd);
  const std::string cmd = std::string("/usr/bin/python3 ") + path + " " + std::to_string(sh.batch) + " " +
                          std::to_string(kIn) + " " + std::to_string(sh.width) + " " +
                          std::to_string(sh.pytorch_steps) + " 2>&1";
  for (auto _ : state) {
    FILE* p = written ? popen(cmd.c_str(), "r") : nullptr;
    char line[512] = {0};
    const bool got = p && std::fgets(line, sizeof line, p);
    const int rc = p ? pclose(p) : -1;
    char name[64];
    double ms = 0;
    if (!got || rc != 0 || std::sscanf(line, "%63s %lf", name, &ms) != 2) {
      unlink(path);
      return state.SkipWithError(("PyTorch reference failed (needs Debian's python3-torch): " + std::string(line)).c_str());
    }
    state.SetIterationTime(ms / 1000.0);
  }
  unlink(path);
  state.counters["GFLOPS"] = flops_counter(step_flops(sh));
}

const bool registered = [] {
  using benchmark::kMillisecond;
  for (const StepShape sh : {StepShape{5120, 512, 3}, StepShape{1024, 128, 50}}) {
    const std::string name = "head_step_b" + std::to_string(sh.batch) + "_w" + std::to_string(sh.width);
    benchmark::RegisterBenchmark((name + "/focustune").c_str(), ours, sh)
        ->Unit(kMillisecond)
        ->UseRealTime()
        ->MinTime(2.0);
    benchmark::RegisterBenchmark((name + "/pytorch").c_str(), pytorch, sh)
        ->Unit(kMillisecond)->UseManualTime()->Iterations(1);
  }
  return true;
}();

}  // namespace
}  // namespace focustune::bench
