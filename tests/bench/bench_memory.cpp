// Peak memory of `attitude run` on a 2-hour BROAD recording (trial 01 tiled, long_broad.hpp), per number of
// jobs in flight (-j1, -j2), beside the same graph on the 200 s trial itself, measured in the same run:
// `ratio` is a run's peak over the 200 s trial's at -j1. One iteration each (a child process's ru_maxrss).
//
//   build/bin/attitude_bench_memory [--benchmark_filter=causal]
//
// The graphs: the causal filters of configs/broad.yaml (madgwick, mahony, gyro, robust, vqf, mekf), and
// apart, the non-causal robust-smoother, which takes the whole recording in one call by its nature
// (docs/streaming.md).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "long_broad.hpp"
#include "peak_memory.hpp"

namespace {

namespace fs = std::filesystem;
using namespace attitude::bench;

const char *kCausal = R"(
  - plugin: madgwick
    params: {beta: 0.12, zeta: 0.0}
  - plugin: mahony
    params: {kp: 0.74, ki: 0.0012, mag_reference: measured}
  - plugin: gyro
  - robust
  - vqf
  - mekf
)";
const char *kNonCausal = R"(
  - robust-smoother
)";

const fs::path &work() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("attitude-bench-memory-" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

std::string source_trial() {
  return std::string(ATTITUDE_SOURCE_DIR) + "/datasets/broad/01_undisturbed_slow_rotation_A.mat";
}

const std::string &long_trial() {
  static const std::string p = [] {
    const std::string out = (work() / "broad_2h.mat").string();
    write_long_broad(source_trial(), out, repeats_for(source_trial(), 7200.0));
    return out;
  }();
  return p;
}

std::string graph(const std::string &name, const std::string &recording, const char *filters) {
  const fs::path path = work() / (name + ".yaml");
  std::ofstream(path) << "experiment: " << name << "\ninputs:\n  - name: broad\n    type: broad\n    paths: [\""
                      << recording << "\"]\nfilters:" << filters
                      << "sinks:\n  - type: metrics\n    metrics: [total_rmse, heading_rmse, inclination_rmse]\n"
                         "    out: broad.csv\n";
  return path.string();
}

std::map<std::string, double> &baselines() {
  static std::map<std::string, double> b;
  return b;
}

// args: 0 = the 200 s trial, 1 = the 2-hour one; threads.
void peak(benchmark::State &state, const char *filters, const std::string &set) {
  const bool two_hours = state.range(0) == 1;
  const int threads = static_cast<int>(state.range(1));
  const std::string rec = two_hours ? long_trial() : source_trial();
  const std::string name = set + (two_hours ? "-2h" : "-200s") + "-j" + std::to_string(threads);
  const std::string g = graph(name, rec, filters);
  ChildRun run;
  for (auto _ : state) {
    run = run_child({ATTITUDE_CLI, "run", g, "-q", "-j", std::to_string(threads), "--plugin-path",
                     ATTITUDE_TEST_BUILD_PLUGIN_DIR, "--output-dir", (work() / name).string()},
                    (work() / (name + ".log")).string());
    state.SetIterationTime(run.seconds);
  }
  if (run.status != 0) {
    state.SkipWithError(("attitude run failed, see " + (work() / (name + ".log")).string()).c_str());
    return;
  }
  if (!two_hours && threads == 1) baselines()[set] = run.peak_mib;
  state.counters["peak_MiB"] = run.peak_mib;
  if (baselines().count(set)) state.counters["ratio"] = run.peak_mib / baselines()[set];
}

void causal(benchmark::State &s) {
  peak(s, kCausal, "causal");
}
void non_causal(benchmark::State &s) {
  peak(s, kNonCausal, "non-causal");
}

BENCHMARK(causal)->Args({0, 1})->Args({1, 1})->Args({1, 2})->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
BENCHMARK(non_causal)->Args({0, 1})->Args({1, 1})->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
