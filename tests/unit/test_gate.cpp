// The detect / wait / replay magnetometer gate around plugins, and the QSF detectors.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>
#include <attitude/hosting/gate.hpp>
#include <attitude/sensors/qsf.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace attitude;
using namespace attitude::test;
using Catch::Matchers::Contains;

namespace {

// Static device; from 10 s a field disturbance d = a (1, 0, 2) uT (world frame) grows at a = 5 uT/s for 4 s,
// stays for 4 s, then vanishes. |m| falls by about 1.75 uT per uT of a at first (less later), so it leaves the 15 uT band at
// a = 10.6 uT, t = 12.1 s: until then every filter using the magnetometer is pulled in heading.
Recording disturbed() {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.05, -0.1);
  spec.duration_s = 30;
  spec.mag_disturbance = [](double t) {
    double a = 0;
    if (t >= 10 && t < 14) a = 5.0 * (t - 10);
    else if (t >= 14 && t < 18) a = 20.0;
    return Vec3(a, 0.0, 2.0 * a);
  };
  return synthesize(spec);
}

// The largest heading error from t0 on.
double max_heading_error(const std::vector<att_output> &outs, const Recording &r, double t0 = 0.0) {
  double m = 0;
  for (std::size_t i = 0; i < outs.size(); ++i)
    if (static_cast<double>(r.samples[i].t_ns) * 1e-9 >= t0)
      m = std::max(m, broad_error(to_quat(outs[i].q), r.truth[i]).heading * kDeg);
  return m;
}

}  // namespace

TEST_CASE("the gate keeps a disturbed magnetometer out, and the replay undoes the pull before detection", "[gate]") {
  const Recording r = disturbed();
  const double ref = to_vec(r.samples[0].mag).norm();
  auto run = [&](bool wait, bool replay) {
    FilterInstance f = make_filter("madgwick", {{"beta", 0.1}, {"zeta", 0.0}});
    f.initialize();
    std::vector<att_output> outs;
    GateOptions g;
    g.reference_norm_uT = ref;
    g.wait = wait;
    g.replay = replay;
    const auto st = run_gated(f, r.samples, outs, g);
    INFO(st.message);
    REQUIRE(st.ok);
    return max_heading_error(outs, r, 12.5);  // once the disturbance has been detected (at 12.1 s)
  };
  FilterInstance plain = make_filter("madgwick", {{"beta", 0.1}, {"zeta", 0.0}});
  std::vector<att_output> outs;
  run_filter(plain, r, nullptr, &outs);
  const double none = max_heading_error(outs, r, 12.5);
  const double detect = run(false, false), wait = run(true, false), replay = run(true, true);
  INFO("max heading error: ungated " << none << ", detect " << detect << ", detect+wait " << wait
                                     << ", detect+wait+replay " << replay << " deg");
  // The disturbance, at 20 uT east and 40 uT down, turns the horizontal field by atan(20 / 22.78) = 41°:
  // ungated, the filter follows it.
  CHECK(none > 30.0);
  // Detection stops that once |m| leaves the band, but keeps the pull accumulated inside the band
  // (about 2 beta = 11.5°/s of heading correction towards the disturbed field for ~1.7 s).
  CHECK(detect > 10.0);
  CHECK(wait == Approx(detect).margin(1e-9));  // static and undisturbed after 20 s: waiting changes nothing here
  // Replay restores the state of 3 s before the detection, which predates the pull, and goes on without the
  // magnetometer: the heading is back at the undisturbed filter's chatter level, at most 2 beta dt = 0.11°.
  CHECK(replay < 2 * 0.1 * 0.01 * kDeg);
}

TEST_CASE("the gate's replay needs the state extension and says so", "[gate]") {
  const Recording r = disturbed();
  FilterInstance f(filter("c_complementary"));
  f.initialize();
  std::vector<att_output> outs;
  const auto st = run_gated(f, r.samples, outs, GateOptions{});
  CHECK_FALSE(st.ok);
  CHECK_THAT(st.message, Contains("cannot save its state"));
}

TEST_CASE("a gate with replay parameters restores them afterwards", "[gate]") {
  const Recording r = disturbed();
  FilterInstance f = make_filter("madgwick", {{"beta", 0.1}, {"zeta", 0.0}});
  f.initialize();
  std::vector<att_output> outs;
  GateOptions g;
  g.replay_params = {{"beta", {2.0}}};
  REQUIRE(run_gated(f, r.samples, outs, g).ok);
  CHECK(f.get_param("beta") == std::vector<double>{0.1});
}

TEST_CASE("Renaudin's QSF windows and the norm gates flag disturbed samples", "[qsf]") {
  std::vector<att_sample> s;
  for (int k = 0; k < 40; ++k) {
    att_sample x = make_sample(k * 10000000LL);
    x.valid = ATT_S_ACCEL | ATT_S_MAG;
    x.accel = {0, 0, 9.81 + ((k >= 20 && k < 25) ? 4.0 * ((k % 2) ? 1 : -1) : 0.0)};
    x.mag = {0, 22.8, -41.2 + ((k == 30) ? 20.0 : 0.0)};
    s.push_back(x);
  }
  QsfDetector acc;
  acc.kind = QsfDetector::kRenaudinAcc;
  acc.window = 10;
  acc.threshold = 3.92;
  QsfDetector mag;
  mag.kind = QsfDetector::kRenaudinMag;
  mag.window = 10;
  mag.threshold = 6.0;
  mag.outlier = 8.0;
  apply_qsf(s, {acc, mag}, 47.06, 9.81);
  for (const auto &x : s) CHECK((x.valid & ATT_S_QSF_KNOWN));
  CHECK_FALSE((s[8].valid & ATT_S_QSF_ACC));  // window not full yet
  CHECK((s[9].valid & ATT_S_QSF_ACC));
  CHECK((s[19].valid & ATT_S_QSF_ACC));
  // |a| alternates 13.81 / 5.81 from k = 20: the variance of the window exceeds 3.92 from the second such
  // sample on (var of {9.81 x 9, 5.81} = 1.6; with 13.81 too it is 3.6 ... then 5.8).
  CHECK_FALSE((s[24].valid & ATT_S_QSF_ACC));
  CHECK((s[39].valid & ATT_S_QSF_ACC));  // window clean again
  CHECK((s[0].valid & ATT_S_QSF_MAG));   // no "window full" requirement for the magnetometer
  CHECK_FALSE((s[30].valid & ATT_S_QSF_MAG));  // a 20 uT jump: outlier and variance
  CHECK_FALSE((s[31].valid & ATT_S_QSF_MAG));  // still inside the window's variance
  QsfDetector gate;
  gate.kind = QsfDetector::kMagNorm;
  gate.threshold = 15.0;
  std::vector<att_sample> t = s;
  apply_qsf(t, {gate}, 47.06, 9.81);
  CHECK((t[29].valid & ATT_S_QSF_MAG));
  CHECK((t[30].valid & ATT_S_QSF_MAG) == 0);  // |m| = 33.5 uT: 13.6 uT below... plus 20 -> outside
  CHECK((t[31].valid & ATT_S_QSF_MAG));
}

// The step durations a recording may carry (Recording::step_s, the smartphone benchmark's reference steps):
// the wait timer sums those, not the differences of t_ns. At 10 Hz the magnetometer comes back 20 samples
// (2.0 s) after the last detection; with steps of 0.09 s the sum reaches 2 s after 23 (22 x 0.09 = 1.98).
TEST_CASE("the gate's wait timer sums the recording's steps when it carries them", "[gate]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.05, -0.1);
  spec.duration_s = 6;
  spec.rate_hz = 10;
  // One disturbed sample, at 1.0 s: |m| 40 uT off.
  spec.mag_disturbance = [](double t) { return std::fabs(t - 1.0) < 0.01 ? Vec3(0.0, 0.0, -40.0) : Vec3::Zero(); };
  const Recording r = synthesize(spec);
  const double ref = to_vec(r.samples[0].mag).norm();
  std::size_t disturbed = r.samples.size();
  for (std::size_t i = 0; i < r.samples.size(); ++i)
    if (std::fabs(to_vec(r.samples[i].mag).norm() - ref) > 15.0) disturbed = std::min(disturbed, i);
  REQUIRE(disturbed == 10);
  auto first_used_after = [&](const std::vector<double> &steps) {
    FilterInstance f = make_filter("madgwick", {{"beta", 0.1}, {"zeta", 0.0}});
    f.initialize();
    std::vector<att_output> outs;
    GateOptions g;
    g.reference_norm_uT = ref;
    g.replay = false;
    const auto st = run_gated(f, r.samples, outs, g, steps);
    INFO(st.message);
    REQUIRE(st.ok);
    for (std::size_t i = disturbed; i < outs.size(); ++i)
      if (!(outs[i].status & ATT_ST_MAG_REJECTED)) return i;
    return outs.size();
  };
  CHECK(first_used_after({}) == disturbed + 20);
  CHECK(first_used_after(std::vector<double>(r.samples.size(), 0.09)) == disturbed + 23);
  // A steps vector of the wrong size is an error naming the counts.
  FilterInstance f = make_filter("madgwick");
  f.initialize();
  std::vector<att_output> outs;
  const auto st = run_gated(f, r.samples, outs, GateOptions{}, std::vector<double>(3, 0.1));
  CHECK_FALSE(st.ok);
  CHECK_THAT(st.message, Contains("3 step durations for"));
}
