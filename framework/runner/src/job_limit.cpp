#include <attitude/core/error.hpp>
#include <attitude/core/synthetic.hpp>
#include <attitude/experiment/sweep.hpp>
#include <attitude/hosting/filter_instance.hpp>
#include <attitude/hosting/isolate.hpp>
#include <attitude/runner/job_limit.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace attitude {
namespace {

// The filter's first parameter set (every parameter at its first alternative).
ParamSet first_set(const FilterSpec &f) {
  ParamSet s;
  for (const auto &p : f.params)
    if (!p.alternatives.empty()) s.values.emplace_back(p.desc, p.alternatives[0]);
  return s;
}

// Samples per second of f on r, run in this process for at least kCalibrationSeconds.
double rate_in_process(const FilterSpec &f, const Recording &r) {
  const ParamSet ps = first_set(f);
  std::size_t samples = 0;
  double elapsed = 0;
  std::vector<att_output> outs;
  for (int round = 0; round < 1000 && elapsed < kCalibrationSeconds; ++round) {
    FilterInstance inst(f.entry, f.frame, r.rate_hz);
    for (const auto &[desc, values] : ps.values) inst.set_param(desc->key, values);
    att_init_info init = make_init_info();
    init.valid |= ATT_I_MAG_REF | ATT_I_GRAVITY;
    init.mag_ref = to_att(r.mag_ref);
    init.gravity = r.gravity;
    inst.initialize(&init);
    const auto t0 = std::chrono::steady_clock::now();
    const FilterInstance::RunStatus st = inst.run(r.samples, outs);
    elapsed += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    samples += st.processed;
    if (!st.ok) throw Error(st.message);
  }
  return elapsed > 0 ? static_cast<double>(samples) / elapsed : 0.0;
}

Recording calibration_recording() {
  SyntheticSpec spec;
  spec.rate_hz = 100;
  spec.segments = {{5, {0.3, 0, 0}}, {5, {0, 0.4, 0}}, {5, {0, 0, 0.5}}, {5, {0.2, -0.2, 0.1}}};
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.3;
  Recording r = synthesize(spec);
  r.has_reference = true;
  r.mag_ref = spec.mag_world;
  r.gravity = spec.gravity_world.norm();
  return r;
}

}  // namespace

double measure_filter_rate(const FilterSpec &f, std::string &why) {
  const Recording r = calibration_recording();
  double rate = 0;
  IsolatedPool child(1, 20 * kCalibrationSeconds + 5);
  child.run(
      1, [](std::size_t) { return true; },
      [&](std::size_t, std::string &payload) {
        try {
          char buf[64];
          std::snprintf(buf, sizeof buf, "%.17g", rate_in_process(f, r));
          payload = buf;
        } catch (const std::exception &e) {
          payload = std::string("!") + e.what();
        }
      },
      [&](std::size_t, const IsolatedPool::Outcome &o) {
        if (!o.completed)
          why = o.failure;
        else if (!o.payload.empty() && o.payload[0] == '!')
          why = o.payload.substr(1);
        else
          rate = std::strtod(o.payload.c_str(), nullptr);
      });
  return rate;
}

std::string human_duration(double s) {
  char buf[64];
  if (!(s < 1e300)) return "longer than anyone will wait";
  if (s >= 365.25 * 86400)
    std::snprintf(buf, sizeof buf, "%.3g years", s / (365.25 * 86400));
  else if (s >= 2 * 86400)
    std::snprintf(buf, sizeof buf, "%.1f days", s / 86400);
  else if (s >= 2 * 3600)
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  else if (s >= 120)
    std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  else
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  return buf;
}

std::string job_limit_message(const Graph &g, const std::vector<InputSize> &inputs, std::size_t jobs,
                              std::size_t max_jobs, unsigned workers) {
  constexpr std::size_t kMax = std::numeric_limits<std::size_t>::max();
  std::size_t recordings = 0;
  for (const auto &in : inputs) recordings += in.recordings;
  std::string m =
      g.path + ": the graph makes " + (jobs == kMax ? std::string("more than 2^64") : std::to_string(jobs)) + " jobs (";
  for (std::size_t i = 0; i < g.filters.size(); ++i) {
    const std::size_t n = param_set_count(g.filters[i]);
    m += (i ? " + " : "") + std::string("'") + g.filters[i].name +
         "': " + (n == kMax ? std::string("more than 2^64") : std::to_string(n)) + " parameter set" +
         (n == 1 ? "" : "s");
  }
  m += ", x " + std::to_string(recordings) + " recording" + (recordings == 1 ? "" : "s") +
       "), more than the limit of " + std::to_string(max_jobs) + " (`attitude run --max-jobs N` raises it).";
  // The time: sum over filters and inputs of jobs x samples / measured rate, shared by the workers.
  double seconds = 0;
  bool known = true;
  std::string rates, sizes;
  for (const auto &f : g.filters) {
    std::string why;
    const double rate = measure_filter_rate(f, why);
    char buf[96];
    if (rate > 0) std::snprintf(buf, sizeof buf, "%.3g samples/s", rate);
    rates += (rates.empty() ? "" : ", ") + f.name + " " + (rate > 0 ? std::string(buf) : "not measured (" + why + ")");
    if (!(rate > 0)) known = false;
    for (const auto &in : inputs) {
      if (in.first_samples == 0) known = false;
      if (rate > 0)
        seconds += static_cast<double>(param_set_count(f)) * static_cast<double>(in.recordings) *
                   static_cast<double>(in.first_samples) / rate;
    }
  }
  for (const auto &in : inputs)
    sizes +=
        (sizes.empty() ? "" : ", ") + in.name + ": " +
        (in.first_samples ? std::to_string(in.first_samples) + " samples (" + in.first + ")" : std::string("unknown"));
  seconds /= std::max(1u, workers);
  m += " Measured on a 20 s synthetic 100 Hz recording, one thread: " + rates +
       ". Taking each recording as long as its input's first (" + sizes + "), the filters alone would take " +
       (known ? "about " : "at least ") + human_duration(seconds) + " on " + std::to_string(std::max(1u, workers)) +
       " worker thread" + (workers == 1 ? "" : "s") + ".";
  return m;
}

}  // namespace attitude
