// Fourati's complementary filter through the ABI on synthetic data with exactly known attitude.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>

#include <Eigen/SVD>

#include <catch2/catch.hpp>

#include <cmath>

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;                     // SyntheticSpec's gravity
const Vec3 kMagWorld(0.0, 22.78236, -41.17301);    // SyntheticSpec's field (uT, ENU)

Quat axis_angle(double deg, const Vec3 &axis) { return Quat(Eigen::AngleAxisd(deg * kPi / 180.0, axis.normalized())); }

// First time (s) after which the error stays below `deg` until the end; infinity if never.
double settle_time(const std::vector<Quat> &est, const Recording &r, double deg) {
  double t = 0.0;
  bool inside = false;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const bool ok = angle_deg(est[i], r.truth[i]) < deg;
    if (ok && !inside) t = static_cast<double>(r.samples[i].t_ns) * 1e-9;
    inside = ok;
  }
  return inside ? t : INFINITY;
}

double max_error(const std::vector<Quat> &est, const Recording &r) {
  double m = 0;
  for (std::size_t i = 0; i < est.size(); ++i) m = std::max(m, angle_deg(est[i], r.truth[i]));
  return m;
}

// Initial attitude, field reference and gravity, all exact.
att_init_info init_exact(const Quat &q) {
  att_init_info i = make_init_info();
  i.valid = ATT_I_ATTITUDE | ATT_I_MAG_REF | ATT_I_GRAVITY;
  i.q0 = to_att(q.normalized());
  i.mag_ref = to_att(kMagWorld);
  i.gravity = kG;
  return i;
}

// The two parameter sets: the paper's (plugin defaults) and the authors' benchmark ("QFourati").
const std::map<std::string, double> kPaper = {};
const std::map<std::string, double> kBenchmark = {{"beta_mode", 1.0}, {"beta", 0.3}, {"k_acc", 2.0}, {"k_mag", 1.0}};

struct Gains {
  bool adaptive;
  double beta, beta_high, beta_low, threshold, ka, km;
};
const Gains kPaperGains{true, 0.3, 5.0, 0.5, 0.03, 1.0, 1.0};
const Gains kBenchmarkGains{false, 0.3, 5.0, 0.5, 0.03, 2.0, 1.0};

double beta_at(const Gains &g, const att_sample &s) {
  if (!g.adaptive) return g.beta;
  return std::fabs(to_vec(s.accel).norm() - kG) < g.threshold ? g.beta_high : g.beta_low;
}

// Linearised error model of the filter (small errors, world frame, where the geometry is fixed), with
// q̂ = exp(φ) q. With the unit references r_a = up, r_m = m_ref and P_i = I - r_i r_i^T, X^T X = 4A and
// X^T ε = 4B φ_seen with A = ka² P_a + km² P_m, B = ka P_a + km P_m (λ = 1e-5 is negligible beside A). The
// correction of sample k compares the previous estimate with the new sample, so it sees
// φ_seen = φ_(k-1) - τ_k, τ_k = R(q_k) ω_k dt (the rotation of the sample interval, world frame), and
//   φ_k = φ_(k-1) - β_k dt G φ_seen + noise,  G = A^-1 B  (G = I for the paper's equal weights).
// Its fixed point φ = τ is the one-sample lead. Noise: the normalised vectors carry direction noise σ_a/g and
// σ_m/|m| per axis, which the step turns into β dt A^-1 Σ k_i [r_i]x n_i (covariance
// β² dt² A^-1 (Σ k_i² s_i² P_i) A^-1); the gyro adds (σ_g dt)² I. Returns the largest |φ_k| of the noise-free
// response (lead and its transients, deg) and sqrt(max_k trace P_k) of the noise response (deg), with β_k
// the gain the |‖a‖ - g| rule gives sample k.
struct Linear {
  double lead, sigma;
};
Linear linear_model(const Recording &r, const Gains &g, double sg, double sa, double sm) {
  const Vec3 ra = Vec3::UnitZ(), rm = kMagWorld.normalized();
  const Mat3 I = Mat3::Identity();
  const Mat3 Pa = I - ra * ra.transpose(), Pm = I - rm * rm.transpose();
  const Mat3 A = g.ka * g.ka * Pa + g.km * g.km * Pm, B = g.ka * Pa + g.km * Pm;
  const Mat3 Ai = A.inverse(), G = Ai * B;
  const double na = sa / kG, nm = sm / kMagWorld.norm();
  const Mat3 N = Ai * (g.ka * g.ka * na * na * Pa + g.km * g.km * nm * nm * Pm) * Ai.transpose();
  Mat3 P = Mat3::Zero();
  Vec3 phi = Vec3::Zero();
  Linear out{0, 0};
  for (std::size_t k = 1; k < r.size(); ++k) {
    const double dt = static_cast<double>(r.samples[k].t_ns - r.samples[k - 1].t_ns) * 1e-9;
    const double b = beta_at(g, r.samples[k]) * dt;
    const Eigen::AngleAxisd step(r.truth[k - 1].conjugate() * r.truth[k]);
    const Vec3 tau = r.truth[k] * (step.angle() * step.axis());
    phi -= b * G * (phi - tau);
    out.lead = std::max(out.lead, phi.norm());
    const Mat3 F = I - b * G;
    P = F * P * F.transpose() + b * b * N + sg * sg * dt * dt * I;
    out.sigma = std::max(out.sigma, P.trace());
  }
  out.lead *= kDeg;
  out.sigma = std::sqrt(out.sigma) * kDeg;
  return out;
}


}  // namespace

// A 90° error about the world east axis (a·m-plane normal: e = r_a x r_m is perpendicular to both
// references) is an invariant direction of the correction: the Gauss-Newton step is then exactly
// v = 2 sinθ Σk / (4Σk² + λ) e, so the error obeys θ̇ = -β_eff sinθ with β_eff = β Σk / (Σk² + λ/4), i.e.
// tan(θ/2) = tan(θ0/2) exp(-β_eff t): 90° -> 1° in ln(1/tan 0.5°)/β_eff = 4.74/β_eff s. Paper gains on
// noise-free static data (‖a‖ = g, so β = β_high = 5 /s): 0.95 s. Benchmark (β = 0.3, Ka = 2, Km = 1):
// β_eff = 0.3·3/5 = 0.18 /s, 26.3 s. The Euler step turns the rate into a rotation of 2 atan(β dt |v|) per
// sample, which the test iterates exactly; the plugin must match that recursion to one sample.
TEST_CASE("fourati converges from a 90 degree wrong start on static data", "[fourati][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
  spec.duration_s = 40;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz;
  const Vec3 east = Vec3::UnitZ().cross(kMagWorld).normalized();
  struct Case {
    const char *name;
    std::map<std::string, double> params;
    double beta, ka, km;
  };
  for (const Case &c : {Case{"paper", kPaper, 5.0, 1.0, 1.0}, Case{"benchmark", kBenchmark, 0.3, 2.0, 1.0}}) {
    INFO(c.name);
    const double sk = c.ka + c.km, sk2 = c.ka * c.ka + c.km * c.km;
    const double beta_eff = c.beta * sk / (sk2 + 1e-5 / 4);
    double theta = kPi / 2, t_rec = 0;
    for (int k = 1; theta >= kPi / 180; ++k) {
      theta -= 2 * std::atan(c.beta * dt * 2 * std::sin(theta) * sk / (4 * sk2 + 1e-5));
      t_rec = k * dt;
    }
    const double bound = std::log(1.0 / std::tan(0.5 * kPi / 180)) / beta_eff;
    FilterInstance f = make_filter("fourati", c.params);
    const att_init_info init = init_with_attitude(axis_angle(90, east) * r.truth[0]);
    const auto est = run_filter(f, r, &init);
    const double t = settle_time(est, r, 1.0);
    INFO("below 1 degree after " << t << " s (recursion " << t_rec << " s, continuous bound " << bound << " s)");
    CHECK(std::fabs(t - t_rec) <= dt + 1e-9);
    CHECK(t <= bound * (1 + std::pow(beta_eff * dt, 2)) + 2 * dt);
  }
}

// Noise-free constant-rate rotation. The filter compares the sample at t_k with the estimate after t_(k-1)
// (Algorithm 3's q̂_(t-1)) and then integrates the gyro: q̂_(k-1) = q_k is an exact fixed point (no
// correction there), so the estimate runs one sample ahead and its error is |ω| dt: 0.57° at 100 Hz and
// |ω| = 0.99 rad/s, whatever the gains. The first 2 s are static (TRIAD start, exact).
TEST_CASE("fourati tracks a noise-free constant-rate rotation one sample ahead", "[fourati][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(1.0, 0.3, 0.2);
  const Vec3 w(0.3, -0.5, 0.8);
  spec.segments = {{2, Vec3::Zero()}, {30, w}};
  const Recording r = synthesize(spec);
  const double lag = w.norm() / spec.rate_hz * kDeg;
  for (const auto *params : {&kPaper, &kBenchmark}) {
    FilterInstance f = make_filter("fourati", *params);
    const auto est = run_filter(f, r);
    const double e = max_error(est, r), e_end = angle_deg(est.back(), r.truth.back());
    INFO((params == &kPaper ? "paper" : "benchmark") << ": max error " << e << " deg, final " << e_end
                                                      << " deg, one-sample lead " << lag << " deg");
    CHECK(e <= lag + 0.01);  // 0.01°: the Euler step's third-order rotation deficit, absorbed by the gain
    CHECK(e_end == Approx(lag).margin(0.01));
  }
}

// Constant-rate and piecewise-constant rotations with gyro, accelerometer and magnetometer noise, started at
// the true attitude with the exact references. The error is the noise-free response of the linearised filter
// (linear_model: the one-sample lead and its transients when the rate changes, which the benchmark's
// non-isotropic gain may briefly amplify) plus its noise response, with the gain each sample actually gets by
// the |‖a‖ - g| rule. Bound: lead + 5 sigma + 0.01° (second-order terms: errors here stay below 0.03 rad).
TEST_CASE("fourati tracks constant-rate and piecewise rotations of noisy data", "[fourati][filter]") {
  const double sg = 0.01, sa = 0.05, sm = 0.5;
  const Vec3 w1(0.3, -0.5, 0.8), w2(-0.6, 0.2, 0.4);
  const std::pair<const char *, std::vector<RateSegment>> motions[] = {
      {"constant rate", {{2, Vec3::Zero()}, {30, w1}}},
      {"piecewise", {{2, Vec3::Zero()}, {10, w1}, {10, w2}, {5, Vec3::Zero()}}}};
  for (const auto &[name, segments] : motions) {
    SyntheticSpec spec;
    spec.q0 = from_euler_zyx(-2.0, 0.4, -0.3);
    spec.segments = segments;
    spec.gyro_noise = sg;
    spec.accel_noise = sa;
    spec.mag_noise = sm;
    spec.seed = 7;
    const Recording r = synthesize(spec);
    for (int set = 0; set < 2; ++set) {
      const Linear lin = linear_model(r, set == 0 ? kPaperGains : kBenchmarkGains, sg, sa, sm);
      const double bound = lin.lead + 5 * lin.sigma + 0.01;
      FilterInstance f = make_filter("fourati", set == 0 ? kPaper : kBenchmark);
      const att_init_info init = init_exact(r.truth[0]);
      const auto est = run_filter(f, r, &init);
      const double e = max_error(est, r);
      INFO(name << ", " << (set == 0 ? "paper" : "benchmark") << ": max error " << e << " deg; bound " << bound
                << " (lead " << lin.lead << ", noise sigma " << lin.sigma << ")");
      CHECK(e < bound);
    }
  }
}

// The adaptive gain (paper): a constant horizontal external acceleration of 1 m/s² on a static device
// raises |‖a‖ - g| to 0.051 m/s² > 0.03, so β drops to β_low = 0.5 /s. In the linearised isotropic filter the
// error then moves towards the same least-squares attitude φ* as with a constant β_high, by
// |φ_n| = |φ*| (1 - (1 - β dt)^n) after n corrections: at t = 2 s (n = 101) the ratio of the two errors is
// (1 - 0.995^101) / (1 - 0.95^101) = 0.399. (φ* is large: the accelerometer turns by atan(1/9.8) = 5.8° about
// north, and the least-squares attitude follows it exactly by turning about the field line, by
// 5.8°/cos(dip) = 12°; the small-angle model is then good to about 1%: tolerance 3%.)
TEST_CASE("fourati's adaptive gain slows the correction under external acceleration", "[fourati][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.5, -0.2, 0.1);
  spec.duration_s = 3;
  spec.external_accel = [](double t) { return t >= 1.0 ? Vec3(1.0, 0.0, 0.0) : Vec3::Zero(); };
  const Recording r = synthesize(spec);
  FilterInstance adaptive = make_filter("fourati");
  FilterInstance fixed = make_filter("fourati", {{"beta_mode", 1.0}, {"beta", 5.0}});
  const att_init_info init = init_exact(r.truth[0]);
  const auto ea = run_filter(adaptive, r, &init);
  const auto ef = run_filter(fixed, r, &init);
  const std::size_t k = 200;  // t = 2 s: samples 100..200 carry the external acceleration
  const double da = angle_deg(ea[k], r.truth[k]), df = angle_deg(ef[k], r.truth[k]);
  const double expected = (1 - std::pow(1 - 0.5 * 0.01, 101)) / (1 - std::pow(1 - 5.0 * 0.01, 101));
  INFO("error after 1 s: adaptive " << da << " deg, constant beta_high " << df << " deg, ratio " << da / df
                                    << " (expected " << expected << ")");
  CHECK(df > 1.0);
  CHECK(da / df == Approx(expected).epsilon(0.03));
}

// The benchmark's FouratiExtacc gate: |‖a‖ - g| > 0.5 m/s² sets Ka = 0. A 4 m/s² horizontal external
// acceleration (|‖a‖ - g| = 0.78 m/s²) on a static device started at the true attitude: with the gate the
// correction uses the (undisturbed, exactly matching) magnetometer alone, so the attitude does not move at
// all (rounding only) and the samples report ATT_ST_ACCEL_REJECTED; without it the filter tilts towards the
// apparent vertical, atan(4/9.8) = 22° away.
TEST_CASE("fourati's accelerometer gate (benchmark FouratiExtacc) ignores external accelerations", "[fourati][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.5, -0.2, 0.1);
  spec.duration_s = 6;
  spec.external_accel = [](double t) { return t >= 1.0 && t < 4.0 ? Vec3(0.0, 4.0, 0.0) : Vec3::Zero(); };
  const Recording r = synthesize(spec);
  std::map<std::string, double> gated = kBenchmark;
  gated["acc_gate_threshold"] = 0.5;
  FilterInstance with_gate = make_filter("fourati", gated);
  FilterInstance without = make_filter("fourati", kBenchmark);
  const att_init_info init = init_exact(r.truth[0]);
  std::vector<att_output> outs;
  const auto eg = run_filter(with_gate, r, &init, &outs);
  const auto en = run_filter(without, r, &init);
  std::size_t rejected = 0, disturbed = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double t = static_cast<double>(r.samples[i].t_ns) * 1e-9;
    const bool in = t >= 1.0 && t < 4.0;
    disturbed += in;
    rejected += (outs[i].status & ATT_ST_ACCEL_REJECTED) ? 1 : 0;
  }
  INFO("gated max error " << max_error(eg, r) << " deg, ungated " << max_error(en, r) << " deg");
  CHECK(rejected == disturbed);
  CHECK(max_error(eg, r) < 1e-6);
  CHECK(max_error(en, r) > 5.0);
}

// What the magnet of the Martin test does to Fourati (noise-free, static device, true start): Fourati's
// least-squares step uses the whole magnetometer vector, so the disturbance tilts the estimate (here by
// degrees), unlike Martin's, which moves the heading only. The seed paper (section IV) reports that Fourati
// recovers within 1 s once the magnet is removed; with β_high = 5 /s the linearised error decays as exp(-5 t).
TEST_CASE("fourati under a magnetic disturbance: tilts, then recovers within a second", "[fourati][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.7, 0.2, -0.1);
  spec.duration_s = 20;
  spec.mag_disturbance = magnet_near_static_device;
  const Recording r = synthesize(spec);
  FilterInstance f = make_filter("fourati");
  const att_init_info init = init_exact(r.truth[0]);
  const auto est = run_filter(f, r, &init);
  double tilt = 0, yaw = 0, worst_after = 0, recovered = INFINITY;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double t = static_cast<double>(r.samples[i].t_ns) * 1e-9;
    const Euler a = euler_zyx(est[i]), b = euler_zyx(r.truth[i]);
    tilt = std::max({tilt, std::fabs(wrap_pi(a.pitch - b.pitch)) * kDeg, std::fabs(wrap_pi(a.roll - b.roll)) * kDeg});
    yaw = std::max(yaw, std::fabs(wrap_pi(a.yaw - b.yaw)) * kDeg);
    const double e = angle_deg(est[i], r.truth[i]);
    if (t > 12.0) {
      if (e >= 1.0) recovered = INFINITY;
      else if (!std::isfinite(recovered)) recovered = t - 12.0;
      if (t > 13.0) worst_after = std::max(worst_after, e);
    }
  }
  INFO("during the disturbance: max pitch/roll error " << tilt << " deg, max yaw error " << yaw
                                                      << " deg; below 1 deg " << recovered
                                                      << " s after it ends; max error after 13 s " << worst_after);
  CHECK(tilt > 1.0);
  CHECK(recovered < 1.0);
}

// The output frame: NED is the exact rotation of the ENU estimate (the filter runs in ENU).
TEST_CASE("fourati's NED output is the ENU output rotated", "[fourati][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.3, -0.2);
  spec.segments = {{2, Vec3::Zero()}, {5, Vec3(0.2, 0.4, -0.3)}};
  spec.gyro_noise = 0.01;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  const Recording r = synthesize(spec);
  FilterInstance enu = make_filter("fourati");
  FilterInstance ned = make_filter("fourati", {}, ATT_FRAME_NED);
  const auto qe = run_filter(enu, r);
  const auto qn = run_filter(ned, r);
  const Quat ned_from_enu(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
  double worst = 0;  // component difference up to sign (acos-based angles lose precision near 0)
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Quat a = ned_from_enu * qe[i];
    worst = std::max(worst, std::min((a.coeffs() - qn[i].coeffs()).norm(), (a.coeffs() + qn[i].coeffs()).norm()));
  }
  CHECK(worst < 1e-12);
}

// Unusable vectors skip their correction and say so; the state stays finite and unit whatever arrives.
TEST_CASE("fourati skips unusable sensors and stays finite", "[fourati][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.3, -0.2);
  spec.duration_s = 2;
  Recording r = synthesize(spec);
  const double nan = std::nan("");
  r.samples[10].accel = {0, 0, 0};
  r.samples[11].mag = {nan, 1, 2};
  r.samples[12].gyro = {INFINITY, 0, 0};
  r.samples[13].valid &= ~uint32_t{ATT_S_MAG};
  r.samples[14].accel = {1e300, 1e300, 1e300};
  r.samples[15].mag = {1e-320, 0, 0};
  FilterInstance f = make_filter("fourati");
  std::vector<att_output> outs;
  const auto est = run_filter(f, r, nullptr, &outs);
  CHECK((outs[10].status & ATT_ST_ACCEL_SKIPPED));
  CHECK((outs[11].status & ATT_ST_MAG_SKIPPED));
  CHECK((outs[12].status & ATT_ST_GYRO_SKIPPED));
  CHECK((outs[13].status & ATT_ST_MAG_SKIPPED));
  for (std::size_t i = 0; i < est.size(); ++i) REQUIRE(is_unit(est[i]));
  CHECK(max_error(est, r) < 0.01);
}
