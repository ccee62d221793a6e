// robust-smoother (plugins/smoother/robust_smoother.cpp) through the ABI and the host on synthetic recordings
// with exactly known attitude: its forward pass is robust, it is symmetric in time, it is at least as good as
// the forward filter, its outputs depend on later samples (and robust's do not), and the host gives it the
// whole recording in one call and refuses it inside the magnetometer gate.
#include <unistd.h>

#include <algorithm>
#include <attitude/core/synthetic.hpp>
#include <attitude/experiment/builtin_kinds.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/hosting/gate.hpp>
#include <attitude/io/text_reader.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "support.hpp"

using namespace attitude;
using namespace attitude::test;

namespace {

// A hand-held-like motion: turns about all three axes, with rests, gyro bias and sensor noise.
SyntheticSpec moving_spec() {
  SyntheticSpec s;
  s.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
  s.segments = {{3.0, {0, 0, 0}}, {4.0, {0.3, -0.2, 0.8}},  {3.0, {-0.5, 0.4, -0.2}}, {5.0, {0.1, 0.2, -0.9}},
                {2.0, {0, 0, 0}}, {6.0, {0.6, 0.1, 0.4}},   {4.0, {-0.2, -0.6, 0.3}}, {5.0, {0.2, 0.3, 0.7}},
                {3.0, {0, 0, 0}}, {5.0, {-0.4, 0.2, -0.6}}, {3.0, {0, 0, 0}}};
  s.gyro_noise = 0.003;
  s.accel_noise = 0.05;
  s.mag_noise = 0.5;
  s.gyro_bias = {0.004, -0.003, 0.006};
  s.seed = 7;
  return s;
}

// The recording run backwards: time t' = t_first + t_last - t, the gyro negated and moved by one sample
// (the step from k to k+1 is undone by -w_{k+1}), accelerometer and field of sample k at k.
Recording reversed(const Recording &r) {
  Recording b = r;
  const std::size_t n = r.samples.size();
  const int64_t t_sum = r.samples.front().t_ns + r.samples.back().t_ns;
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t k = n - 1 - j;
    const att_sample &g = r.samples[k + 1 < n ? k + 1 : k];
    att_sample x = r.samples[k];
    x.t_ns = t_sum - r.samples[k].t_ns;
    x.gyro = {-g.gyro.x, -g.gyro.y, -g.gyro.z};
    b.samples[j] = x;
    b.truth[j] = r.truth[k];
  }
  return b;
}

std::vector<att_output> outputs_of(const std::string &id, const std::map<std::string, double> &p, const Recording &r) {
  FilterInstance f = make_filter(id, p);
  std::vector<att_output> out;
  run_filter(f, r, nullptr, &out);
  return out;
}

double mean_error(const std::vector<Quat> &est, const Recording &r) {
  double s = 0;
  for (std::size_t k = 0; k < est.size(); ++k) s += angle_deg(est[k], r.truth[k]);
  return s / static_cast<double>(est.size());
}

std::vector<Quat> run(const std::string &id, const std::map<std::string, double> &p, const Recording &r) {
  FilterInstance f = make_filter(id, p);
  return run_filter(f, r);
}

Quat quat_of(const att_output &o) {
  return Quat(o.q.w, o.q.x, o.q.y, o.q.z);
}

// The angle between two nearly equal attitudes, rad: 2 |a - b| (sign-aligned), accurate to rounding where
// an acos of the dot product is not (its resolution is about 1e-8 rad).
double small_angle(const Quat &a, const Quat &b) {
  const double s = a.dot(b) < 0 ? -1.0 : 1.0;
  return 2.0 * (a.coeffs() - s * b.coeffs()).norm();
}

}  // namespace

// With the output of the forward pass alone, no lead and no restart, the smoother is robust (gyro_delay 0, and
// the defaults the smoother's passes have apart from robust's: mag_new_time 0, mag_ref_tau 100 s, mag_norm_tol
// 10 uT, mag_clip 0.35, acc_noise 2 m/s^2, update_every 0, bias_max_rate 0.2, init_attitude_sigma 0.1,
// hard_iron_prior 0, acc_inflation 0.5, mag_inflation 25) bitwise: the forward pass is robust's filter class,
// continued across calls, untouched by the smoother (no held readings in this recording).
TEST_CASE("robust-smoother: its forward pass is robust, bitwise", "[robust][smoother]") {
  const Recording r = synthesize(moving_spec());
  const auto a = outputs_of("robust",
                            {{"gyro_delay", 0.0},
                             {"mag_new_time", 0.0},
                             {"mag_ref_tau", 100.0},
                             {"mag_norm_tol", 10.0},
                             {"mag_clip", 0.35},
                             {"acc_noise", 2.0},
                             {"update_every", 0.0},
                             {"bias_max_rate", 0.2},
                             {"init_attitude_sigma", 0.1},
                             {"hard_iron_prior", 0.0},
                             {"acc_inflation", 0.5},
                             {"mag_inflation", 25.0}},
                            r);
  const auto b =
      outputs_of("robust-smoother", {{"gyro_delay", 0.0}, {"smooth_output", 1.0}, {"smooth_restart", 0.0}}, r);
  REQUIRE(a.size() == b.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    differ += (a[k].q.w != b[k].q.w || a[k].q.x != b[k].q.x || a[k].q.y != b[k].q.y || a[k].q.z != b[k].q.z ||
               a[k].cov[8] != b[k].cov[8] || a[k].gyro_bias.z != b[k].gyro_bias.z);
  CHECK(differ == 0);
}

// The smoother of the reversed recording is the reversed smoother: both passes are the same filter, the
// backward pass of one is the forward pass of the other, and the fusion is symmetric in its two inputs (the
// mean about the midpoint). Exact up to rounding in the fusion (1e-12 rad), with the latencies zero (no
// re-timing, no lead), nothing handed from one pass to the other (bias, field references, attitude; no restart
// of the forward pass from the backward's end) and g given (else each pass takes it from its first
// accelerometer sample, at its own end of the recording).
TEST_CASE("robust-smoother is symmetric in time", "[robust][smoother]") {
  const Recording r = synthesize(moving_spec());
  const Recording b = reversed(r);
  const std::map<std::string, double> p = {
      {"gyro_delay", 0.0},       {"mag_delay_auto", 0.0},        {"mag_delay", 0.0},      {"smooth_bias_prior", 0.0},
      {"smooth_ref_prior", 0.0}, {"smooth_attitude_prior", 0.0}, {"smooth_restart", 0.0}, {"gravity", 9.80665}};
  for (const double mode : {0.0, 1.0}) {  // 9-axis and 6-axis
    std::map<std::string, double> pm = p;
    pm["mode"] = mode;
    const auto er = run("robust-smoother", pm, r), eb = run("robust-smoother", pm, b);
    double worst = 0;
    std::size_t where = 0;
    const std::size_t n = er.size();
    for (std::size_t k = 0; k < n; ++k)
      if (small_angle(er[k], eb[n - 1 - k]) > worst) {
        worst = small_angle(er[k], eb[n - 1 - k]);
        where = k;
      }
    INFO("mode " << mode << ": largest difference " << worst << " rad, at sample " << where << " of " << n);
    CHECK(worst < 1e-12);
  }
}

// Better than the forward filter (robust at its defaults) on a moving recording, clean and with a field
// disturbance that sets in slowly (the norm gate sees it late) and ends at once (the backward pass sees it
// at once). Measured: 0.319 -> 0.224 deg clean, 0.306 -> 0.220 deg disturbed. (A disturbance that stays
// steady longer than mag_new_time is taken as a new field by both passes, and the smoother is no better:
// README.md.)
TEST_CASE("robust-smoother is at least as good as robust on synthetic recordings", "[robust][smoother]") {
  SyntheticSpec spec = moving_spec();
  const Recording clean = synthesize(spec);
  spec.mag_disturbance = [](double t) {
    const double ramp = std::min(1.0, (t - 14) / 4.0);  // on over 4 s, off at once 4 s later
    return (t >= 14 && t < 22) ? Vec3(20.0 * ramp, 0, -20.0 * ramp) : Vec3::Zero();
  };
  const Recording dist = synthesize(spec);
  for (const Recording *r : {&clean, &dist}) {
    const double f = mean_error(run("robust", {}, *r), *r);
    const double s = mean_error(run("robust-smoother", {}, *r), *r);
    INFO((r == &clean ? "clean" : "disturbed") << ": robust " << f << " deg, smoother " << s << " deg");
    CHECK(s <= 0.8 * f);
  }
}

// smooth_restart: after the backward pass, the forward pass starts again from the backward pass's estimate
// of the first sample, with the gyro bias it learnt over the whole recording. The first forward pass starts
// with no bias (initialize()'s: the error is the true bias, |b| = 7.8e-3 rad/s) and learns it over tens of
// seconds; the restarted one starts within a tenth of it (measured 1.6e-4), and its bias error over the first
// 5 s stays below a quarter of the first pass's. (The attitude over those 5 s is not asserted: the recording
// starts at rest, where TRIAD and the accelerometer give the attitude, and the smoother's first-5 s error
// moves either way by 0.02 deg with the compiler: 0.141 -> 0.120 deg with GCC, 0.105 -> 0.124 with clang.)
TEST_CASE("robust-smoother: the forward pass restarts with the backward pass's bias", "[robust][smoother]") {
  const Recording r = synthesize(moving_spec());
  const Vec3 b_true(0.004, -0.003, 0.006);
  const auto bias_error = [&](const att_output &o) {
    return (Vec3(o.gyro_bias.x, o.gyro_bias.y, o.gyro_bias.z) - b_true).norm();
  };
  const std::map<std::string, double> fwd_once = {{"smooth_output", 1.0}, {"smooth_restart", 0.0}};
  const auto once = outputs_of("robust-smoother", fwd_once, r);
  const auto again = outputs_of("robust-smoother", {{"smooth_output", 1.0}}, r);
  REQUIRE(once.size() == again.size());
  REQUIRE((once[0].valid & ATT_O_GYRO_BIAS));
  REQUIRE((again[0].valid & ATT_O_GYRO_BIAS));
  INFO("bias error at the first sample: once " << bias_error(once[0]) << ", restarted " << bias_error(again[0])
                                               << " rad/s");
  CHECK(bias_error(once[0]) == Approx(b_true.norm()).epsilon(1e-6));
  CHECK(bias_error(again[0]) < 0.1 * b_true.norm());
  double once_5s = 0.0, again_5s = 0.0;
  std::size_t m = 0;
  for (std::size_t k = 0; k < once.size() && r.samples[k].t_ns - r.samples[0].t_ns < 5000000000; ++k, ++m) {
    once_5s += bias_error(once[k]);
    again_5s += bias_error(again[k]);
  }
  REQUIRE(m > 0);
  const double n5 = static_cast<double>(m);
  INFO("mean bias error over the first 5 s: once " << once_5s / n5 << ", restarted " << again_5s / n5 << " rad/s");
  CHECK(again_5s < 0.25 * once_5s);
}

// A gap in the sensor data held by the input (every sensor repeats its last reading, flagged ATT_S_*_HELD,
// as the benchmark's `gaps: hold` does; two dev-set recordings have such gaps, README.md): the smoother takes
// the run of held readings as absent, so its outputs are bitwise those of the same recording with the sensors
// flagged absent in the gap; the same repeated readings without the held flags are measurements (bitwise the
// outputs of smooth_gap 0); integrating the held rate instead (smooth_gap 0) turns the attitude by the
// rate change across the gap, which the widened covariance lets both passes correct after it.
TEST_CASE("robust-smoother: a held gap is a gap", "[robust][smoother]") {
  const Recording r = synthesize(moving_spec());
  Recording held = r, absent = r;
  const auto at = [&](double t) {
    return static_cast<std::size_t>(std::lround(t * 1e9 - static_cast<double>(r.samples.front().t_ns)) / 10000000);
  };
  const std::size_t k0 = at(21.0), k1 = at(25.0);  // across a change of rate (at 23 s)
  for (std::size_t k = k0 + 1; k <= k1; ++k) {
    held.samples[k].gyro = r.samples[k0].gyro;
    held.samples[k].accel = r.samples[k0].accel;
    held.samples[k].mag = r.samples[k0].mag;
    absent.samples[k].gyro = held.samples[k].gyro;
    absent.samples[k].accel = held.samples[k].accel;
    absent.samples[k].mag = held.samples[k].mag;
    absent.samples[k].valid &= ~uint32_t(ATT_S_GYRO | ATT_S_ACCEL | ATT_S_MAG);
  }
  const Recording unflagged = held;
  for (std::size_t k = k0 + 1; k <= k1; ++k)
    held.samples[k].valid |= ATT_S_GYRO_HELD | ATT_S_ACCEL_HELD | ATT_S_MAG_HELD;
  const auto count_differ = [](const std::vector<att_output> &a, const std::vector<att_output> &b) {
    REQUIRE(a.size() == b.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
      differ +=
          std::memcmp(&a[k].q, &b[k].q, sizeof a[k].q) != 0 || std::memcmp(a[k].cov, b[k].cov, sizeof a[k].cov) != 0;
    return differ;
  };
  CHECK(count_differ(outputs_of("robust-smoother", {}, held), outputs_of("robust-smoother", {}, absent)) == 0);
  CHECK(count_differ(outputs_of("robust-smoother", {}, unflagged),
                     outputs_of("robust-smoother", {{"smooth_gap", 0.0}}, unflagged)) == 0);
  // Scored outside the gap and its next 3 s. Integrating the held rate costs tens of degrees (measured 30),
  // as does the gap without the widened covariance (46: the passes, confident, do not re-converge). With the
  // gap taken out, the cost is set by how fast the heading re-converges after it: at a clip of 0.7 sigma
  // about a degree (1.2, against 0.2 without a gap), and at the smoother's defaults (clip 0.35 sigma, the
  // forward pass restarted) 1.3 (17 at the second round's defaults, clip 0.25 and no restart: the clipped first
  // update collapses the widened covariance and the heading error comes back a fraction of a sigma per sample).
  const auto outside = [&](const std::vector<Quat> &e) {
    double sum = 0.0;
    std::size_t m = 0;
    for (std::size_t k = 0; k < e.size(); ++k)
      if (k < k0 || k > k1 + 300) {
        sum += angle_deg(e[k], r.truth[k]);
        ++m;
      }
    return sum / static_cast<double>(m);
  };
  const double on = outside(run("robust-smoother", {}, held));
  const double off = outside(run("robust-smoother", {{"smooth_gap", 0.0}}, held));
  const double narrow = outside(run("robust-smoother", {{"smooth_gap_noise", 0.0}}, held));
  const double wide_clip = outside(run("robust-smoother", {{"mag_clip", 0.7}}, held));
  const double wide_clip_off = outside(run("robust-smoother", {{"mag_clip", 0.7}, {"smooth_gap", 0.0}}, held));
  const double clean = outside(run("robust-smoother", {}, r));
  INFO("outside the gap: held taken out " << on << ", integrated " << off << ", not widened " << narrow
                                          << "; clip 0.7: taken out " << wide_clip << ", integrated " << wide_clip_off
                                          << "; no gap " << clean << " deg");
  CHECK(on < 0.7 * off);
  CHECK(on < 0.5 * narrow);
  CHECK(wide_clip < 0.05 * wide_clip_off);
  CHECK(clean < wide_clip);
}

// Non-causal: changing the last samples moves earlier outputs of the smoother, never of robust.
TEST_CASE("robust-smoother's outputs depend on later samples, robust's do not", "[robust][smoother]") {
  const Recording r = synthesize(moving_spec());
  Recording c = r;
  for (std::size_t k = c.samples.size() - 500; k < c.samples.size(); ++k) c.samples[k].gyro.z += 0.2;
  const std::size_t at = r.samples.size() / 2;
  for (const char *id : {"robust", "robust-smoother"}) {
    const auto a = run(id, {}, r), b = run(id, {}, c);
    // small_angle, not angle_deg: the acos of the dot product of two bitwise equal unit quaternions is not
    // 0 when the dot rounds below 1 (1.7e-6 deg for one ulp, seen in the clang build).
    const double moved = small_angle(a[at], b[at]) * (180.0 / M_PI);
    INFO(id << ": output " << at << " moved " << moved << " deg");
    if (std::string(id) == "robust")
      CHECK(a[at].coeffs() == b[at].coeffs());  // bitwise: a causal output cannot see later samples
    else
      CHECK(moved > 1e-6);
  }
}

// The host hands a non-causal filter the whole recording in one call whatever the block size, so the
// outputs do not depend on it; update() (a batch of one, no later samples) gives another result; the
// same input twice gives bitwise the same outputs.
TEST_CASE("robust-smoother: the host runs it in one block; same input, same output", "[robust][smoother][host]") {
  const Recording r = synthesize(moving_spec());
  FilterInstance f = make_filter("robust-smoother");
  REQUIRE((f.desc().capabilities & ATT_CAP_NON_CAUSAL) != 0);
  auto run_with = [&](std::size_t block) {
    f.initialize();
    std::vector<att_output> out;
    const auto st = f.run(r.samples, out, block);
    REQUIRE(st.ok);
    return out;
  };
  const auto whole = run_with(1u << 24), small = run_with(64), again = run_with(1u << 24);
  std::size_t differ = 0, again_differ = 0;
  for (std::size_t k = 0; k < whole.size(); ++k) {
    differ += std::memcmp(&whole[k].q, &small[k].q, sizeof(att_quat)) != 0;
    again_differ += std::memcmp(&whole[k].q, &again[k].q, sizeof(att_quat)) != 0;
  }
  CHECK(differ == 0);
  CHECK(again_differ == 0);
  f.initialize();
  std::vector<att_output> one(r.samples.size(), make_output());
  for (std::size_t k = 0; k < r.samples.size(); ++k) REQUIRE(f.update(r.samples[k], one[k]) >= 0);
  double apart = 0;
  for (std::size_t k = 0; k < whole.size(); ++k) apart = std::max(apart, angle_deg(quat_of(whole[k]), quat_of(one[k])));
  CHECK(apart > 1e-3);
}

TEST_CASE("robust-smoother: the magnetometer gate refuses a non-causal filter, naming it", "[robust][smoother][host]") {
  const Recording r = synthesize(moving_spec());
  FilterInstance f = make_filter("robust-smoother");
  f.initialize();
  std::vector<att_output> out;
  const auto st = run_gated(f, r.samples, out, GateOptions{});
  CHECK_FALSE(st.ok);
  CHECK(st.message ==
        "robust-smoother: a non-causal filter (ATT_CAP_NON_CAUSAL) cannot run inside the magnetometer gate, which "
        "feeds it one sample at a time; run it without the gate");
}

// ... and so does the graph, before anything runs.
TEST_CASE("robust-smoother: a graph putting it inside the gate is refused at the gate's line",
          "[robust][smoother][graph]") {
  const auto problems = test::graph_problems(
      "experiment: t\ninputs: [{type: broad, paths: [a.mat]}]\nfilters:\n  - plugin: robust-smoother\n"
      "    gate: {threshold_uT: 15}\n");
  REQUIRE(problems.size() == 1);
  CHECK(problems[0] ==
        "g.yaml:5:11: filters[0].gate: filter 'robust-smoother' is non-causal (ATT_CAP_NON_CAUSAL): the "
        "gate feeds it one sample at a time; run it without the gate");
}

// The metrics sink scores a non-causal filter apart: robust in <out>.csv, robust-smoother only in
// <out>-offline.csv, with the same scores as the run's jobs; a graph without one writes no -offline table.
TEST_CASE("robust-smoother: the metrics sink writes it to its own -offline table", "[robust][smoother][sink]") {
  const std::string trial = source_dir() + "/datasets/broad/01_undisturbed_slow_rotation_A.mat";
  auto read = [](const std::string &path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const RunSummary s = run_graph_text(
      "smoother-offline", "experiment: offline\ninputs: [{type: broad, paths: [\"" + trial +
                              "\"]}]\nfilters: [robust, robust-smoother]\nsinks:\n  - {type: metrics, out: t.csv}\n");
  REQUIRE(s.problems.empty());
  REQUIRE(s.jobs.size() == 2);
  // run_graph_text's output folder (temp_dir would empty it).
  auto out_of = [](const std::string &name) {
    return (std::filesystem::temp_directory_path() / ("attitude-test-" + std::to_string(::getpid()) + "-" + name) /
            "out")
        .string();
  };
  const std::string dir = out_of("smoother-offline") + "/";
  const std::string causal = read(dir + "t.csv"), offline = read(dir + "t-offline.csv");
  CHECK(causal.find("robust,") != std::string::npos);
  CHECK(causal.find("robust-smoother") == std::string::npos);
  CHECK(offline.find("robust-smoother,") != std::string::npos);
  CHECK(offline.find("\nrobust,") == std::string::npos);
  for (const JobResult &j : s.jobs) {
    char total[32];
    std::snprintf(total, sizeof total, "%.3f", j.scores.total_rmse);
    INFO(j.filter_label << " total " << total);
    CHECK((j.filter_label == "robust" ? causal : offline).find(total) != std::string::npos);
  }
  const RunSummary c =
      run_graph_text("smoother-causal-only", "experiment: causal\ninputs: [{type: broad, paths: [\"" + trial +
                                                 "\"]}]\nfilters: [robust]\nsinks:\n  - "
                                                 "{type: metrics, out: t.csv}\n");
  REQUIRE(c.problems.empty());
  CHECK(std::filesystem::exists(out_of("smoother-causal-only") + "/t.csv"));
  CHECK_FALSE(std::filesystem::exists(out_of("smoother-causal-only") + "/t-offline.csv"));
  // A run removes every table a metrics sink may write before its jobs start, the offline ones too.
  MetricsSink sink;
  sink.out = "t.csv";
  const std::vector<std::string> files = sink.end_files();
  for (const char *f :
       {"t.csv", "t-offline.csv", "t-offline.md", "t-offline-sweep.json", "t-offline-selection.csv", "t-offline-cv.md"})
    CHECK(std::find(files.begin(), files.end(), f) != files.end());
}

// `attitude merge` parses the graph without loading plugins: run.json's filters record "non_causal", so the
// merged tables keep the smoother apart, as the unsharded run does.
TEST_CASE("robust-smoother: merged shards keep it in the -offline table", "[robust][smoother][shard][cli]") {
  const std::string trial = source_dir() + "/datasets/broad/01_undisturbed_slow_rotation_A.mat";
  const std::string dir = test::temp_dir("smoother-merge");
  std::ofstream(dir + "/g.yaml") << "experiment: offline\ninputs: [{type: broad, paths: [\"" << trial
                                 << "\"]}]\nfilters: [robust, robust-smoother]\nsinks:\n  - {type: metrics, out: t}\n";
  REQUIRE(test::run_cli("run -q -o " + dir + "/whole " + dir + "/g.yaml") == 0);
  for (const char *k : {"0", "1"})
    REQUIRE(test::run_cli("run -q --shard " + std::string(k) + "/2 -o " + dir + "/s" + k + " " + dir + "/g.yaml") == 0);
  std::string out;
  REQUIRE(test::run_cli("merge -o " + dir + "/merged " + dir + "/s0 " + dir + "/s1", &out) == 0);
  CHECK(read_run_json(dir + "/whole/run.json").filters.at(1).non_causal);
  CHECK_FALSE(read_run_json(dir + "/whole/run.json").filters.at(0).non_causal);
  for (const char *f : {"t.csv", "t-offline.csv"}) {
    INFO(f);
    CHECK(read_file(dir + "/merged/" + f) == read_file(dir + "/whole/" + f));
  }
  CHECK(read_file(dir + "/merged/t.csv").find("robust-smoother") == std::string::npos);
}
