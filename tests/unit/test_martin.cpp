// Martin & Salaün's invariant observer through the ABI on synthetic data with exactly known attitude.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;                   // SyntheticSpec's gravity
const Vec3 kMagWorld(0.0, 22.78236, -41.17301);  // SyntheticSpec's field (uT, ENU)

Quat axis_angle(double deg, const Vec3 &axis) { return Quat(Eigen::AngleAxisd(deg * kPi / 180.0, axis.normalized())); }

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

att_init_info init_exact(const Quat &q) {
  att_init_info i = make_init_info();
  i.valid = ATT_I_ATTITUDE | ATT_I_MAG_REF | ATT_I_GRAVITY;
  i.q0 = to_att(q.normalized());
  i.mag_ref = to_att(kMagWorld);
  i.gravity = kG;
  return i;
}

Mat3 skew(const Vec3 &v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

struct Gains {
  double ka, kc, kd, kn, ko, ks;
};
const Gains kPaperGains{0.7, 0.1, 0.01, 0.01, 0.01, 0.05};
// The benchmark's "Martin": unit sign references, its scale errors, sigma = 0.002.
const std::map<std::string, double> kBenchmark = {{"k_sigma", 0.002}, {"reference_scale", 1.0}, {"scale_error", 1.0}};

// World references with their magnitudes (the default reference_scale): A = [0,0,g], C = A x B, D = C x A.
struct Refs {
  Vec3 A, B, C, D;
};
Refs refs() {
  Refs r;
  r.A = Vec3(0, 0, kG);
  r.B = kMagWorld;
  r.C = r.A.cross(r.B);
  r.D = r.C.cross(r.A);
  return r;
}

// Linearised observer (small errors, world frame, scales at their true value 1), with q̂ = exp(φ) q and the
// bias error ẽ = b̂ - b seen in the world frame as ε = R ẽ. The correction of sample k compares the previous
// estimate with the new sample, so it sees φ_seen = φ_(k-1) - τ_k, τ_k = R(q_k) ω_k dt (the rotation of the
// sample interval, world frame), and L = -K φ_seen + δL:
//   φ_k = φ_(k-1) - 2 dt K φ_seen - dt ε + 2 dt δL + dt R n_g,
//   ε_k = (I + dt [ω_world]x) ε + dt k_σ K φ_seen - dt k_σ δL,
//   K = ka (I - ÂÂ^T) + kc (I - ĈĈ^T) + kd (I - D̂D̂^T),
// where δL = G_a n_a + G_m n_m is the correction caused by the (world-frame, isotropic) accelerometer and
// magnetometer noise through E_A, E_C (c = a x m) and E_D (d = c x a). Its fixed point φ = τ, ε = 0 is the
// one-sample lead. Returns the largest |φ_k| of the noise-free response (the lead and its transients when
// the rate changes, deg) and sqrt(max_k trace P_φφ) of the noise response (covariance recursion, deg).
struct Linear {
  double lead, sigma;
};
Linear linear_model(const Recording &r, const Gains &g, double sg, double sa, double sm) {
  const Refs f = refs();
  const Mat3 I = Mat3::Identity();
  auto proj = [&](const Vec3 &v) -> Mat3 { return I - v.normalized() * v.normalized().transpose(); };
  const Mat3 K = g.ka * proj(f.A) + g.kc * proj(f.C) + g.kd * proj(f.D);
  const double a2 = f.A.squaredNorm(), c2 = f.C.squaredNorm(), d2 = f.D.squaredNorm();
  const Mat3 Ga = -g.ka / a2 * skew(f.A) + g.kc / c2 * skew(f.C) * skew(f.B) -
                  g.kd / d2 * skew(f.D) * (skew(f.A) * skew(f.B) + skew(f.C));
  const Mat3 Gm = -g.kc / c2 * skew(f.C) * skew(f.A) + g.kd / d2 * skew(f.D) * skew(f.A) * skew(f.A);
  const Mat3 S = sa * sa * Ga * Ga.transpose() + sm * sm * Gm * Gm.transpose();
  using M6 = Eigen::Matrix<double, 6, 6>;
  M6 P = M6::Zero();
  Vec3 phi = Vec3::Zero(), eps = Vec3::Zero();
  Linear out{0, 0};
  for (std::size_t k = 1; k < r.size(); ++k) {
    const double dt = static_cast<double>(r.samples[k].t_ns - r.samples[k - 1].t_ns) * 1e-9;
    const Eigen::AngleAxisd step(r.truth[k - 1].conjugate() * r.truth[k]);
    const Vec3 tau = r.truth[k] * (step.angle() * step.axis());
    const Mat3 rot = I + skew(tau);  // I + dt [ω_world]x
    const Vec3 seen = phi - tau;
    const Vec3 phi_new = phi - 2 * dt * K * seen - dt * eps;
    eps = rot * eps + dt * g.ks * K * seen;
    phi = phi_new;
    out.lead = std::max(out.lead, phi.norm());
    M6 F = M6::Identity();
    F.block<3, 3>(0, 0) = I - 2 * dt * K;
    F.block<3, 3>(0, 3) = -dt * I;
    F.block<3, 3>(3, 0) = dt * g.ks * K;
    F.block<3, 3>(3, 3) = rot;
    M6 Q;
    Q.block<3, 3>(0, 0) = 4 * dt * dt * S + sg * sg * dt * dt * I;
    Q.block<3, 3>(0, 3) = -2 * dt * dt * g.ks * S;
    Q.block<3, 3>(3, 0) = -2 * dt * dt * g.ks * S;
    Q.block<3, 3>(3, 3) = dt * dt * g.ks * g.ks * S;
    P = F * P * F.transpose() + Q;
    out.sigma = std::max(out.sigma, P.block<3, 3>(0, 0).trace());
  }
  out.lead *= kDeg;
  out.sigma = std::sqrt(out.sigma) * kDeg;
  return out;
}

// The loop s² + 2k s + k_σ k = 0 of one world axis (error and bias integrator): its roots s1 < s2 < 0.
void roots(double k, double ks, double &s1, double &s2) {
  const double d = std::sqrt(k * k - ks * k);
  s1 = -k - d;
  s2 = -k + d;
}


}  // namespace

// Proportional observer (k_σ = k_n = k_o = 0, scales exact from the first sample). An error about the west
// axis C leaves C fixed and turns A and D about C: L = (ka + kd) sinθ along C exactly, so
// θ̇ = -2(ka + kd) sinθ and 90° -> 1° takes ln(1/tan 0.5°)/(2(ka + kd)) = 3.34 s. An error about the
// vertical leaves A fixed and turns C and D: θ̇ = -2(kc + kd) sinθ, 21.5 s. Per sample the Euler step rotates
// by 2 atan(dt |L|), which the test iterates exactly; the plugin must match that recursion to one sample.
TEST_CASE("martin's proportional observer converges from a 90 degree wrong start", "[martin][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
  spec.duration_s = 30;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz;
  const Refs f = refs();
  struct Case {
    const char *name;
    Vec3 axis;
    double k;
  };
  for (const Case &c : {Case{"west axis", f.C, 0.7 + 0.01}, Case{"vertical axis", f.A, 0.1 + 0.01}}) {
    INFO(c.name);
    double theta = kPi / 2, t_rec = 0;
    for (int k = 1; theta >= kPi / 180; ++k) {
      theta -= 2 * std::atan(dt * c.k * std::sin(theta));
      t_rec = k * dt;
    }
    const double bound = std::log(1.0 / std::tan(0.5 * kPi / 180)) / (2 * c.k);
    FilterInstance m = make_filter("martin", {{"k_sigma", 0.0}, {"kn", 0.0}, {"ko", 0.0}});
    const att_init_info init = init_with_attitude(axis_angle(90, c.axis) * r.truth[0]);
    const auto est = run_filter(m, r, &init);
    const double t = settle_time(est, r, 1.0);
    INFO("below 1 degree after " << t << " s (recursion " << t_rec << " s, continuous bound " << bound << " s)");
    CHECK(std::fabs(t - t_rec) <= dt + 1e-9);
    CHECK(t <= bound * (1 + std::pow(2 * c.k * dt, 2)) + 2 * dt);
  }
}

// The paper's gains: the bias integrator closes each axis into s² + 2k s + k_σ k = 0 (k = ka + kd = 0.71 for
// the west axis; roots s1 = -1.395, s2 = -0.0255). The fast mode removes the 90° error, while the
// integrator picks up k_σ ∫L dt = k_σ φ0 / 2 (∫L dt = φ0/2 also for large angles, since θ̇ = -2L), which the
// slow mode then carries: φ(t) ≈ A2 e^(s2 t), A2 = φ0 s2/(s2 - s1) = -1.67°. So the error crosses 1° for good
// at ln(|A2|/1°)/|s2| = 20.2 s. Bound: |A2| raised by 2% (the scale estimates move by under 1% during the
// transient and scale the gains) plus 1 s; and at least the proportional-only time.
TEST_CASE("martin with the paper's gains converges and settles on the slow bias mode", "[martin][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
  spec.duration_s = 60;
  const Recording r = synthesize(spec);
  const Refs f = refs();
  FilterInstance m = make_filter("martin");
  const att_init_info init = init_with_attitude(axis_angle(90, f.C) * r.truth[0]);
  const auto est = run_filter(m, r, &init);
  const double t = settle_time(est, r, 1.0);
  double s1, s2;
  roots(0.71, 0.05, s1, s2);
  const double a2 = (kPi / 2) * s2 / (s2 - s1) * kDeg;
  const double bound = std::log(1.02 * std::fabs(a2)) / std::fabs(s2) + 1.0;
  INFO("below 1 degree after " << t << " s (slow-mode amplitude " << a2 << " deg, bound " << bound << " s)");
  CHECK(t < bound);
  CHECK(t > std::log(1.0 / std::tan(0.5 * kPi / 180)) / (2 * 0.71));
}

// A constant gyro bias of 0.05 rad/s per axis, static device, TRIAD start. In the world basis (C, D, A) the
// linearised loops are decoupled with k = ka + kd, ka + kc, kc + kd; starting from ẽ = -b and no attitude
// error, each world component of the bias error is ε0 (s1 e^(s2 t) - s2 e^(s1 t))/(s1 - s2), whose size is
// at most |s1|/(s1 - s2)... so below 10% once t > ln(10 |s1|/(|s1| - |s2|))/|s2|: 91.3 s (the slow roots are
// all close to -k_σ/2). The heading error this bias causes peaks near 13°, where sin θ/θ = 0.99: 2% margin.
TEST_CASE("martin recovers a constant gyro bias", "[martin][filter][bias]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.2, 0.1, 0.3);
  spec.gyro_bias = Vec3(0.05, -0.05, 0.05);
  spec.duration_s = 120;
  const Recording r = synthesize(spec);
  FilterInstance m = make_filter("martin");
  std::vector<att_output> outs;
  run_filter(m, r, nullptr, &outs);
  double bound = 0;
  for (double k : {0.7 + 0.01, 0.7 + 0.1, 0.1 + 0.01}) {
    double s1, s2;
    roots(k, 0.05, s1, s2);
    bound = std::max(bound, std::log(10 * std::fabs(s1) / (std::fabs(s1) - std::fabs(s2))) / std::fabs(s2));
  }
  double t10 = 0;
  bool inside = false;
  for (const auto &o : outs) {
    REQUIRE((o.valid & ATT_O_GYRO_BIAS));
    const bool ok = (to_vec(o.gyro_bias) - spec.gyro_bias).norm() < 0.1 * spec.gyro_bias.norm();
    if (ok && !inside) t10 = static_cast<double>(o.t_ns) * 1e-9;
    inside = ok;
  }
  INFO("final estimate " << to_vec(outs.back().gyro_bias).transpose() << "; within 10% from " << t10
                         << " s (bound " << bound << " s)");
  REQUIRE(inside);
  CHECK(t10 < 1.02 * bound);
  CHECK(t10 > 0.8 * bound);
}

// A magnet near the static device (field norm up to about 240 uT, tens of uT of fluctuation, 6 s). The
// magnetometer enters only through c = a x m and d = c x a, both perpendicular to a: with the tilt right,
// E_C and E_D are horizontal and C x E_C, D x E_D vertical, so the correction (and through M = -k_σ L the
// bias estimate) turns the estimate about the vertical only. Noise-free: pitch and roll move by rounding
// only (the test asks < 0.1°) while the yaw moves by degrees (the disturbance does reach the filter). With
// noise: pitch and roll with and without the magnet (same noise) differ by < 0.1°.
TEST_CASE("martin: a magnetic disturbance moves the heading only", "[martin][filter]") {
  for (int noisy = 0; noisy < 2; ++noisy) {
    SyntheticSpec spec;
    spec.q0 = from_euler_zyx(0.7, 0.2, -0.1);
    spec.duration_s = 20;
    if (noisy) {
      spec.gyro_noise = 0.01;
      spec.accel_noise = 0.05;
      spec.mag_noise = 0.5;
    }
    SyntheticSpec clean_spec = spec;
    spec.mag_disturbance = magnet_near_static_device;
    const Recording r = synthesize(spec), clean = synthesize(clean_spec);
    FilterInstance m = make_filter("martin"), m0 = make_filter("martin");
    const att_init_info init = init_exact(r.truth[0]);
    const auto est = run_filter(m, r, &init);
    const auto est0 = run_filter(m0, clean, &init);
    double tilt = 0, yaw = 0, peak_field = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const Euler a = euler_zyx(est[i]), b = noisy ? euler_zyx(est0[i]) : euler_zyx(r.truth[i]);
      tilt = std::max({tilt, std::fabs(wrap_pi(a.pitch - b.pitch)) * kDeg, std::fabs(wrap_pi(a.roll - b.roll)) * kDeg});
      yaw = std::max(yaw, std::fabs(wrap_pi(a.yaw - b.yaw)) * kDeg);
      peak_field = std::max(peak_field, to_vec(r.samples[i].mag).norm());
    }
    INFO((noisy ? "noisy (difference from the undisturbed run)" : "noise-free (error)")
         << ": max pitch/roll " << tilt << " deg, max yaw " << yaw << " deg, field up to " << peak_field << " uT");
    CHECK(peak_field > 200.0);
    CHECK(tilt < 0.1);
    CHECK(yaw > 2.0);
  }
}

// Rotations, noise-free and noisy. Martin compares the sample at t_k with the estimate after t_(k-1)
// (Algorithm 4's q̂_(t-1)): q̂_(k-1) = q_k makes every E_R parallel to its reference, so L = 0 there whatever
// the gains and scales, an exact fixed point one sample ahead (error |ω| dt = 0.57° here). When the rate
// changes, the loop (with its bias integrator) moves to the new fixed point; linear_model gives that
// response. Noise-free, the plugin must follow it to 0.01° (second-order terms), for the paper's gains and
// for the benchmark's variant once its unit-reference scales have grown (that variant is only checked
// against the fixed point: its gains change with its scales). With noise (paper gains, exact start and
// references): below the linear response plus 5 sigma of its noise response plus 0.01°.
TEST_CASE("martin tracks constant-rate and piecewise rotations, noise-free and noisy", "[martin][filter]") {
  const double sg = 0.01, sa = 0.05, sm = 0.5;
  const Vec3 w1(0.3, -0.5, 0.8), w2(-0.6, 0.2, 0.4);
  const std::pair<const char *, std::vector<RateSegment>> motions[] = {
      {"constant rate", {{2, Vec3::Zero()}, {30, w1}}},
      {"piecewise", {{2, Vec3::Zero()}, {10, w1}, {10, w2}, {5, Vec3::Zero()}}}};
  for (const auto &[name, segments] : motions) {
    SyntheticSpec spec;
    spec.q0 = from_euler_zyx(1.0, 0.3, 0.2);
    spec.segments = segments;
    const Recording clean = synthesize(spec);
    const Linear lin = linear_model(clean, kPaperGains, 0, 0, 0);
    FilterInstance m = make_filter("martin");
    const double e = max_error(run_filter(m, clean), clean);
    INFO(name << ", noise-free, paper: max error " << e << " deg (linear model " << lin.lead << ")");
    CHECK(e == Approx(lin.lead).margin(0.01));
    FilterInstance mb = make_filter("martin", kBenchmark);
    const auto eb = run_filter(mb, clean);
    double tail = 0;  // the last second: the lead of the last segment's rate
    const double lead_end = segments.back().omega_body.norm() / spec.rate_hz * kDeg;
    for (std::size_t i = clean.size() - 100; i < clean.size(); ++i) tail = std::max(tail, angle_deg(eb[i], clean.truth[i]));
    INFO(name << ", noise-free, benchmark: max error " << max_error(eb, clean) << " deg, last second " << tail
              << " deg (fixed point " << lead_end << ")");
    CHECK(tail == Approx(lead_end).margin(0.01));

    spec.q0 = from_euler_zyx(-2.0, 0.4, -0.3);
    spec.gyro_noise = sg;
    spec.accel_noise = sa;
    spec.mag_noise = sm;
    spec.seed = 7;
    const Recording r = synthesize(spec);
    const Linear ln = linear_model(r, kPaperGains, sg, sa, sm);
    const double bound = ln.lead + 5 * ln.sigma + 0.01;
    FilterInstance mn = make_filter("martin");
    const att_init_info init = init_exact(r.truth[0]);
    const double en = max_error(run_filter(mn, r, &init), r);
    INFO(name << ", noisy, paper: max error " << en << " deg; bound " << bound << " (lead " << ln.lead
              << ", noise sigma " << ln.sigma << ")");
    CHECK(en < bound);
  }
}

// The benchmark's variant from a correct start on noise-free static data: every E_R stays parallel to its
// unit reference while â_s and ĉ_s grow from 1 towards g and |a x m|, so L = 0 and the attitude does not move.
TEST_CASE("martin's benchmark variant holds a correct attitude while its scales grow", "[martin][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.3, -0.2, 0.4);
  spec.duration_s = 60;
  const Recording r = synthesize(spec);
  FilterInstance m = make_filter("martin", kBenchmark);
  const auto est = run_filter(m, r);
  CHECK(max_error(est, r) < 1e-6);
}

// The output frame: NED is the exact rotation of the ENU estimate (the observer runs in ENU).
TEST_CASE("martin's NED output is the ENU output rotated", "[martin][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.3, -0.2);
  spec.segments = {{2, Vec3::Zero()}, {5, Vec3(0.2, 0.4, -0.3)}};
  spec.gyro_noise = 0.01;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  spec.gyro_bias = Vec3(0.01, 0.02, -0.01);
  const Recording r = synthesize(spec);
  FilterInstance enu = make_filter("martin");
  FilterInstance ned = make_filter("martin", {}, ATT_FRAME_NED);
  std::vector<att_output> oe, on;
  const auto qe = run_filter(enu, r, nullptr, &oe);
  const auto qn = run_filter(ned, r, nullptr, &on);
  const Quat ned_from_enu(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
  double worst = 0, worst_bias = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Quat a = ned_from_enu * qe[i];  // component difference up to sign (acos loses precision near 0)
    worst = std::max(worst, std::min((a.coeffs() - qn[i].coeffs()).norm(), (a.coeffs() + qn[i].coeffs()).norm()));
    worst_bias = std::max(worst_bias, (to_vec(oe[i].gyro_bias) - to_vec(on[i].gyro_bias)).norm());
  }
  CHECK(worst < 1e-12);
  CHECK(worst_bias < 1e-12);
}

// Unusable vectors skip their correction and say so (the magnetometer's too when the accelerometer is
// missing: c = a x m needs both); the state stays finite and unit whatever arrives.
TEST_CASE("martin skips unusable sensors and stays finite", "[martin][filter]") {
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
  r.samples[15].mag = r.samples[15].accel;  // parallel to a: c = 0
  FilterInstance m = make_filter("martin");
  std::vector<att_output> outs;
  const auto est = run_filter(m, r, nullptr, &outs);
  CHECK((outs[10].status & ATT_ST_ACCEL_SKIPPED));
  CHECK((outs[10].status & ATT_ST_MAG_SKIPPED));
  CHECK((outs[11].status & ATT_ST_MAG_SKIPPED));
  CHECK((outs[12].status & ATT_ST_GYRO_SKIPPED));
  CHECK((outs[13].status & ATT_ST_MAG_SKIPPED));
  CHECK((outs[15].status & ATT_ST_MAG_SKIPPED));
  for (std::size_t i = 0; i < est.size(); ++i) {
    REQUIRE(is_unit(est[i]));
    REQUIRE(std::isfinite(to_vec(outs[i].gyro_bias).norm()));
  }
  CHECK(max_error(est, r) < 0.01);
}
