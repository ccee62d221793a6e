// Memory on a 2-hour BROAD recording (trial 01 tiled, long_broad.hpp): `attitude run` streams it, so its
// peak resident memory stays under 200 MiB and a second job in flight adds no memory per sample
// (docs/streaming.md). Measured with the kernel's peak RSS of the child (wait4); the program as built
// with sanitizers is not measured (their shadow memory is no property of the program).
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "long_broad.hpp"
#include "peak_memory.hpp"
#include "support.hpp"

namespace {

namespace fs = std::filesystem;

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

struct Measured {
  double peak_mib;
  int status;
};

Measured run(const std::string &dir, const std::string &name, const std::string &recording, int threads) {
  const std::string graph = dir + "/" + name + ".yaml";
  std::ofstream(graph) << "experiment: " << name << "\ninputs:\n  - name: broad\n    type: broad\n    paths: [\""
                       << recording
                       << "\"]\nfilters:\n  - plugin: madgwick\n    params: {beta: 0.12, zeta: 0.0}\n  - vqf\n"
                          "sinks:\n  - type: metrics\n    metrics: [total_rmse]\n    out: broad.csv\n";
  const attitude::bench::ChildRun r =
      attitude::bench::run_child({ATTITUDE_CLI, "run", graph, "-q", "-j", std::to_string(threads), "--plugin-path",
                                  ATTITUDE_TEST_BUILD_PLUGIN_DIR, "--output-dir", dir + "/" + name},
                                 dir + "/" + name + ".log");
  return {r.peak_mib, r.status};
}

}  // namespace

TEST_CASE("a 2-hour BROAD recording runs in under 200 MiB, whatever the jobs in flight", "[memory][streaming]") {
  if (kSanitized) {
    WARN("not measured under sanitizers");
    return;
  }
  const std::string dir = attitude::test::temp_dir("memory-long");
  const std::string trial = attitude::test::source_dir() + "/datasets/broad/01_undisturbed_slow_rotation_A.mat";
  const std::string longer = dir + "/broad_2h.mat";
  const std::size_t n = attitude::bench::write_long_broad(trial, longer, attitude::bench::repeats_for(trial, 7200));
  REQUIRE(n > 2000000);
  const Measured base = run(dir, "short", trial, 1), one = run(dir, "long-j1", longer, 1),
                 two = run(dir, "long-j2", longer, 2);
  REQUIRE(base.status == 0);
  REQUIRE(one.status == 0);
  REQUIRE(two.status == 0);
  INFO("peak RSS: 200 s trial " << base.peak_mib << " MiB; 2 h at -j1 " << one.peak_mib << " MiB, at -j2 "
                                << two.peak_mib << " MiB");
  // The budget (issue 16): under 200 MiB for the 2-hour recording. Held whole, its samples alone would be
  // 136 bytes each (273 MiB), its outputs 152 (305 MiB) and each job's estimates 32 (64 MiB).
  CHECK(one.peak_mib < 200);
  CHECK(two.peak_mib < 200);
  // A second job in flight holds no per-sample array: far less than one job's estimates (64 MiB).
  CHECK(two.peak_mib - one.peak_mib < 16);
  fs::remove(longer);
}
