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
      const double ms = r.iterations ? r.real_accumulated_time / double(r.iterations) * 1e3 : 0.0;
      rows_[name.substr(0, slash)][impl] = {gflops, ms};
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    // Every focustune variant ("focustune", "focustune_fp16", ...) against every reference; the
    // ratio is ours / reference in GFLOP/s, i.e. > 1 means faster than the reference.
    std::printf("\n%-30s %-15s %10s %10s %-9s %10s %10s %7s\n", "case", "ours", "GF/s", "ms", "reference", "GF/s",
                "ms", "ratio");
    for (const auto& [kase, impls] : rows_) {
      for (const auto& [mine, ours] : impls) {
        if (mine.rfind("focustune", 0) != 0) continue;
        bool printed = false;
        for (const auto& [impl, ref] : impls) {
          if (impl.rfind("focustune", 0) == 0) continue;
          std::printf("%-30s %-15s %10.2f %10.3f %-9s %10.2f %10.3f %7.3f\n", kase.c_str(), mine.c_str(), ours.gflops,
                      ours.ms, impl.c_str(), ref.gflops, ref.ms, ours.gflops / ref.gflops);
          printed = true;
        }
        if (!printed)
          std::printf("%-30s %-15s %10.2f %10.3f %-9s\n", kase.c_str(), mine.c_str(), ours.gflops, ours.ms, "-");
      }
    }
    std::printf("\ndevice: %s\n", context().info().name.c_str());
  }

 private:
  struct Cell {
    double gflops = 0, ms = 0;
  };
  std::map<std::string, std::map<std::string, Cell>> rows_;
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
