// ns per update: Madgwick called directly (its C++ class, no ABI) vs through the loaded plugin, one
// update() per sample and update_batch() over blocks; then every plugin through the ABI.
//
// Data: BROAD trial 01 (shared datasets, else the trial shipped in datasets/broad/), all 56,940 samples
// per iteration. Report figures as ratios to direct/madgwick measured in the same run.
#include <benchmark/benchmark.h>

#include <attitude/hosting/filter_instance.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <attitude/hosting/sample_guard.hpp>
#include <attitude/io/broad.hpp>
#include <cstdlib>
#include <filesystem>

// The plugin's own source, compiled into this program: the "direct" baseline calls the same class the
// plugin exports, with no ABI in between.
#include "../../plugins/madgwick/madgwick.cpp"

namespace {

namespace fs = std::filesystem;
using namespace attitude;

const Recording &trial() {
  static const Recording r = [] {
    std::string d =
        std::getenv("ATTITUDE_DATASETS") ? std::getenv("ATTITUDE_DATASETS") : ATTITUDE_TEST_DEFAULT_DATASETS;
    std::string p = d + "/broad/mat/01_undisturbed_slow_rotation_A.mat";
    if (!fs::exists(p)) p = std::string(ATTITUDE_SOURCE_DIR) + "/datasets/broad/01_undisturbed_slow_rotation_A.mat";
    return read_broad(p);
  }();
  return r;
}

const PluginRegistry &registry() {
  static const PluginRegistry reg = [] {
    PluginRegistry r;
    r.scan({ATTITUDE_TEST_BUILD_PLUGIN_DIR});
    return r;
  }();
  return reg;
}

void direct_madgwick(benchmark::State &state) {
  const Recording &r = trial();
  sdk::Direct<Madgwick> f;
  f.params().zeta = 0.0;
  f.params().beta = 0.12;
  att_output out = make_output();
  const double dt = 1.0 / r.rate_hz;
  for (auto _ : state) {
    f.initialize();
    bool first = true;
    for (const att_sample &s : r.samples) {
      f.update(s, first ? 0.0 : dt, first, out);
      first = false;
    }
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * r.samples.size()));
  state.counters["ns_per_update"] =
      benchmark::Counter(static_cast<double>(r.samples.size()),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(direct_madgwick)->Name("direct/madgwick")->Unit(benchmark::kMillisecond);

// "<plugin>@<param>=<value>" sets one parameter (a variant measured beside the defaults).
FilterInstance make(const std::string &spec) {
  const auto at = spec.find('@');
  const std::string id = spec.substr(0, at);
  const FilterEntry *e = registry().find(id);
  if (!e) throw std::runtime_error("plugin " + id + " not found");
  FilterInstance f(*e, ATT_FRAME_ENU, trial().rate_hz);
  if (at != std::string::npos) {
    const auto eq = spec.find('=', at);
    f.set_param(spec.substr(at + 1, eq - at - 1), {std::stod(spec.substr(eq + 1))});
  }
  if (id == "madgwick") {
    f.set_param("beta", {0.12});
    f.set_param("zeta", {0.0});
  }
  return f;
}

void abi_per_sample(benchmark::State &state, const std::string &id) {
  const Recording &r = trial();
  FilterInstance f = make(id);
  att_output out = make_output();
  att_filter *raw = f.raw();
  for (auto _ : state) {
    f.initialize();
    for (const att_sample &s : r.samples) raw->update(raw, &s, &out);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * r.samples.size()));
  state.counters["ns_per_update"] =
      benchmark::Counter(static_cast<double>(r.samples.size()),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void abi_batch(benchmark::State &state, const std::string &id) {
  const Recording &r = trial();
  FilterInstance f = make(id);
  const auto block = static_cast<std::size_t>(state.range(0));
  std::vector<att_output> outs(block, make_output());
  att_filter *raw = f.raw();
  for (auto _ : state) {
    f.initialize();
    for (std::size_t i = 0; i < r.samples.size(); i += block) {
      const auto n = static_cast<uint32_t>(std::min(block, r.samples.size() - i));
      uint32_t done = 0;
      raw->update_batch(raw, &r.samples[i], n, sizeof(att_sample), outs.data(), sizeof(att_output), &done);
    }
    benchmark::DoNotOptimize(outs.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * r.samples.size()));
  state.counters["ns_per_update"] =
      benchmark::Counter(static_cast<double>(r.samples.size()),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// FilterInstance::run as a run uses it: blocks of `block` samples, each handed from a read-only copy, outputs
// behind guard bytes and checked.
void host_run(benchmark::State &state, const std::string &id) {
  const Recording &r = trial();
  FilterInstance f = make(id);
  std::vector<att_output> outs;
  for (auto _ : state) {
    f.initialize();
    const FilterInstance::RunStatus st = f.run(r.samples, outs, static_cast<std::size_t>(state.range(0)));
    benchmark::DoNotOptimize(st.processed);
    benchmark::DoNotOptimize(outs.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * r.samples.size()));
  state.counters["ns_per_update"] =
      benchmark::Counter(static_cast<double>(r.samples.size()),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// The read-only copies alone: the recording copied block by block into the mprotect'ed pages run() uses.
void host_read_only_copy(benchmark::State &state) {
  const Recording &r = trial();
  const auto block = static_cast<std::size_t>(state.range(0));
  ReadOnlySamples ro(block);
  for (auto _ : state) {
    for (std::size_t i = 0; i < r.samples.size(); i += block) {
      const att_sample *in = ro.load(&r.samples[i], std::min(block, r.samples.size() - i), "bench");
      benchmark::DoNotOptimize(in);
    }
    ro.done();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * r.samples.size()));
  state.counters["ns_per_update"] =
      benchmark::Counter(static_cast<double>(r.samples.size()),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

const int kRegistered = [] {
  benchmark::RegisterBenchmark("host/madgwick/run", host_run, std::string("madgwick"))
      ->Arg(4096)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("host/read_only_copy", host_read_only_copy)->Arg(4096)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("abi/madgwick/per_sample", abi_per_sample, std::string("madgwick"))
      ->Unit(benchmark::kMillisecond);
  // The Kalman filters for handheld devices, one update() per sample like madgwick above (ratios in
  // plugins/robust/README.md).
  for (const char *id : {"mekf", "vqf", "robust"})
    if (registry().find(id))
      benchmark::RegisterBenchmark((std::string("abi/") + id + "/per_sample").c_str(), abi_per_sample, std::string(id))
          ->Unit(benchmark::kMillisecond);
  // robust with its measurement updates at every sample (update_every 0, the default before 0.02 s), with its
  // latency estimator evaluating every window (mag_delay_every 0, the default before 0.02 s; README.md gives
  // the accuracy of both), in 6-axis mode (no magnetometer, no estimator), without the held-reading checks
  // (held_after 0) and without the online hard-iron estimate (hard_iron_prior 0).
  if (registry().find("robust"))
    for (const char *v : {"robust@update_every=0", "robust@mag_delay_every=0", "robust@mode=1", "robust@held_after=0",
                          "robust@hard_iron_prior=0"})
      benchmark::RegisterBenchmark((std::string("abi/") + v + "/per_sample").c_str(), abi_per_sample, std::string(v))
          ->Unit(benchmark::kMillisecond);
  for (int block : {64, 1024, 8192})
    benchmark::RegisterBenchmark("abi/madgwick/batch", abi_batch, std::string("madgwick"))
        ->Arg(block)
        ->Unit(benchmark::kMillisecond);
  for (const auto &f : registry().filters()) {
    const std::string id = f.desc->id;
    if (id == "madgwick") continue;
    benchmark::RegisterBenchmark(("abi/" + id + "/batch").c_str(), abi_batch, id)
        ->Arg(4096)
        ->Unit(benchmark::kMillisecond);
  }
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
