// Benchmark entry point: runs every registered benchmark, then prints the ratio table of
// focustune against the CPU reference measured in the same run (machines here are noisy, so only
// same-run ratios are meaningful).
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "bench_common.h"

namespace focustune::bench {

gpu::Context& context() {
  static std::unique_ptr<gpu::Context> ctx = std::make_unique<gpu::Context>();
  return *ctx;
}

namespace {

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const std::string name = r.benchmark_name();
      const auto slash = name.find('/');
      if (slash == std::string::npos) continue;
      auto it = r.counters.find("GFLOPS");
      if (it == r.counters.end()) continue;
      // Counter rates are per second of CPU time unless the benchmark uses real time; all of
      // ours use UseRealTime(), so this is wall-clock GFLOP/s (kIs1000: giga = 1e9 below).
      const double gflops = it->second.value / 1e9;
      std::string impl = name.substr(slash + 1);
      const auto extra = impl.find('/');
      if (extra != std::string::npos) impl = impl.substr(0, extra);
      rows_[name.substr(0, slash)][impl] = gflops;
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n%-34s %14s %14s %10s %8s\n", "case", "focustune", "reference", "ref", "ratio");
    for (const auto& [kase, impls] : rows_) {
      auto ours = impls.find("focustune");
      if (ours == impls.end()) continue;
      bool printed = false;
      for (const auto& [impl, g] : impls) {
        if (impl == "focustune") continue;
        std::printf("%-34s %10.2f GF/s %10.2f GF/s %10s %8.3f\n", kase.c_str(), ours->second, g, impl.c_str(),
                    ours->second / g);
        printed = true;
      }
      if (!printed) std::printf("%-34s %10.2f GF/s %14s %10s %8s\n", kase.c_str(), ours->second, "-", "-", "-");
    }
    std::printf("\ndevice: %s\n", context().info().name.c_str());
  }

 private:
  std::map<std::string, std::map<std::string, double>> rows_;
};

}  // namespace
}  // namespace focustune::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  focustune::bench::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
