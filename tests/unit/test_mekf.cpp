// The multiplicative EKF (plugins/mekf) through the ABI on synthetic data with exactly known attitude.
//
// Most tests switch the BROAD-tuned additions off (core(): no world-frame low-pass of the accelerometer, no
// zero-rate update, bias always updated, no magnetometer-norm inflation, no lost-state detection, no
// accelerometer inflation unless asked) so that the filter is the plain MEKF whose error recursion the tests
// can restate independently.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;  // the synthetic recordings' gravity
// The synthetic earth field (SyntheticSpec default): horizontal and vertical parts, uT.
constexpr double kMagNorth = 22.78236, kMagUp = -41.17301;

Quat axis_angle(double deg, const Vec3 &axis) {
  return Quat(Eigen::AngleAxisd(deg * kPi / 180.0, axis.normalized()));
}

Mat3 cov_of(const att_output &o) {
  Mat3 c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c(i, j) = o.cov[3 * i + j];
  return c;
}

// World-frame error rotation vector δθ with truth = exp(δθ) ⊗ est (the filter's error definition).
Vec3 world_error(const Quat &est, const Quat &truth) {
  const Eigen::AngleAxisd aa(truth * est.conjugate());
  return aa.angle() * aa.axis();
}

// The angle between two attitudes, deg, accurate near zero (2 atan2(|v|, |w|) of the error quaternion; the
// acos form of angle_deg cannot resolve less than ~1e-6°).
double angle_between_deg(const Quat &a, const Quat &b) {
  const Quat e = a * b.conjugate();
  return 2.0 * std::atan2(e.vec().norm(), std::fabs(e.w())) * kDeg;
}

double inclination_deg(const Quat &est, const Quat &truth) {
  return broad_error(est, truth).inclination * kDeg;
}
double heading_deg(const Quat &est, const Quat &truth) {
  return broad_error(est, truth).heading * kDeg;
}

// The plain MEKF: every BROAD-tuned extra off, the given values on top.
std::map<std::string, double> core(std::map<std::string, double> extra = {}) {
  std::map<std::string, double> p = {{"acc_lowpass", 0.0},   {"zaru_noise", 0.0},     {"bias_max_rate", 0.0},
                                     {"mag_inflation", 0.0}, {"mag_ref_window", 0.0}, {"acc_inflation_model", 2.0},
                                     {"mag_norm_tol", 0.0},  {"mag_dip_tol", 0.0},    {"lost_sigma", 0.0}};
  for (const auto &[k, v] : extra) p[k] = v;
  return p;
}

// The MEKF's error recursion about one world axis that a measurement observes directly, for a static device:
// x = (θ, β), θ the attitude error about the axis, β the bias error along the body axis that maps onto it.
// Prediction θ ← θ − β Δt with the Farrenkopf Q; update with H = [1 0], noise variance r; the errors after the
// correction are x − K θ (the filter adds K z with the noise-free residual z = θ).
struct AxisKf {
  double p00, p01, p11, th, be;
  void predict(double dt, double sv, double su) {
    const double n00 = p00 - 2.0 * dt * p01 + dt * dt * p11 + sv * sv * dt + su * su * dt * dt * dt / 3.0;
    const double n01 = p01 - dt * p11 - 0.5 * su * su * dt * dt;
    p11 += su * su * dt;
    p00 = n00;
    p01 = n01;
    th -= be * dt;
  }
  void update(double r) {
    const double s = p00 + r, k0 = p00 / s, k1 = p01 / s;
    const double z = th;
    th -= k0 * z;
    be -= k1 * z;
    p11 -= k1 * p01;
    p00 *= 1.0 - k0;
    p01 *= 1.0 - k0;
  }
};

// Time (s) after which the series stays below `deg`, INFINITY if it does not end below it.
double settle_time(const std::vector<double> &err_deg, double rate_hz, double deg) {
  std::size_t k = err_deg.size();
  while (k > 0 && err_deg[k - 1] < deg) --k;
  return k == err_deg.size() ? INFINITY : static_cast<double>(k) / rate_hz;
}

Recording static_recording(double duration_s, double rate_hz = 100.0) {
  SyntheticSpec spec;
  spec.rate_hz = rate_hz;
  spec.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
  spec.duration_s = duration_s;
  return synthesize(spec);
}

}  // namespace

// A 90° error about the world east axis on static, noise-free data. The accelerometer residual is the exact
// rotation vector between the estimated and the measured up direction, so it equals the error θ itself at
// any size, and the field's horizontal direction in the estimated frame stays north (the rotation sign is
// chosen so), so the magnetometer residual is zero: the filter's error follows exactly the two-state
// recursion AxisKf from the covariance it starts from (θ₀ = −90°, β₀ = 0, r = (σ_a/g)², Q from σ_v, σ_u).
// Asserted: the filter's error equals that recursion's at every sample (1e-6°), hence the time below 1° is
// the one the recursion predicts, for a start covariance from init_attitude_sigma (large: one step) and for
// small ones given with ATT_I_COVARIANCE (slow, seconds), in both modes.
TEST_CASE("mekf converges from a 90 degree wrong start exactly as its Kalman recursion predicts", "[mekf][filter]") {
  const Recording r = static_recording(30);
  struct Case {
    double sv, su, sa, sigma0;
    bool given;
    int mode;
  };
  const Case cases[] = {{1e-3, 1e-4, 0.05, 0.1, false, 0},
                        {1e-3, 1e-4, 0.5, 0.01, true, 0},
                        {1e-2, 1e-3, 0.5, 0.01, true, 0},
                        {3e-3, 1e-4, 0.2, 0.01, true, 1}};
  for (const Case &c : cases) {
    const double sb0 = 0.01;
    FilterInstance f = make_filter("mekf", core({{"gyro_noise", c.sv},
                                                 {"gyro_bias_rw", c.su},
                                                 {"acc_noise", c.sa},
                                                 {"init_attitude_sigma", c.given ? 0.5 : c.sigma0},
                                                 {"init_bias_sigma", sb0},
                                                 {"mode", c.mode}}));
    att_init_info init = init_with_attitude(axis_angle(90, Vec3::UnitX()) * r.truth[0]);
    if (c.given) {
      init.valid |= ATT_I_COVARIANCE;
      for (int i = 0; i < 9; ++i) init.cov0[i] = (i % 4 == 0) ? c.sigma0 * c.sigma0 : 0.0;
    }
    std::vector<att_output> outs;
    const auto est = run_filter(f, r, &init, &outs);
    AxisKf kf{c.sigma0 * c.sigma0, 0.0, sb0 * sb0, -kPi / 2, 0.0};
    const double rr = (c.sa / kG) * (c.sa / kG), dt = 1.0 / r.rate_hz;
    std::vector<double> pred, got;
    double worst = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      if (k > 0) kf.predict(dt, c.sv, c.su);
      kf.update(rr);
      pred.push_back(std::fabs(kf.th) * kDeg);
      got.push_back(angle_between_deg(est[k], r.truth[k]));
      worst = std::max(worst, std::fabs(pred.back() - got.back()));
    }
    const double t_pred = settle_time(pred, r.rate_hz, 1.0), t_got = settle_time(got, r.rate_hz, 1.0);
    INFO("sigma_a " << c.sa << ", sigma0 " << c.sigma0 << ", mode " << c.mode << ": below 1 degree after " << t_got
                    << " s, recursion " << t_pred << " s; largest difference " << worst << " deg");
    CHECK(worst < 1e-6);
    CHECK(t_got == t_pred);
    CHECK(std::isfinite(t_got));
  }
}

// Consistency (NEES). With its noise parameters matched to the data (σ_v = σ_gyro/√rate per sample, σ_a,
// σ_m, a constant bias inside the initial bias spread and no bias walk), the filter's world-frame error δθ
// should be a draw from the covariance it reports: NEES = δθᵀ C⁻¹ δθ ~ χ²(3), mean 3, and above
// χ²₃(0.99) = 11.345 in 1% of samples. 40 independent recordings of a 60 s tumble; statistics over t ≥ 10 s
// (after the conservative start). The tolerances are 3 standard errors computed from the spread of the 40
// per-recording values (which accounts for the correlation of the samples within a recording).
TEST_CASE("mekf's error is consistent with the covariance it reports (NEES)", "[mekf][filter]") {
  const double rate = 100, sg = 0.005, sa = 0.05, sm = 0.5;
  const Vec3 bias = 0.05 * Vec3(1, -1, 1).normalized();
  std::vector<double> means, fracs;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    SyntheticSpec spec;
    spec.rate_hz = rate;
    spec.q0 = from_euler_zyx(0.4, -0.2, 0.3);
    spec.segments = {{5, Vec3(0.3, -0.2, 0.1)}, {10, Vec3(-0.5, 0.4, 0.8)}, {10, Vec3(0.2, 0.6, -0.3)},
                     {10, Vec3(0.0, 0.0, 1.0)}, {10, Vec3(0.7, -0.3, 0.0)}, {15, Vec3(-0.2, -0.2, 0.4)}};
    spec.gyro_noise = sg;
    spec.accel_noise = sa;
    spec.mag_noise = sm;
    spec.gyro_bias = bias;
    spec.seed = seed;
    const Recording r = synthesize(spec);
    FilterInstance f = make_filter("mekf", core({{"gyro_noise", sg / std::sqrt(rate)},
                                                 {"gyro_bias_rw", 0.0},
                                                 {"acc_noise", sa},
                                                 {"mag_noise", sm},
                                                 {"init_attitude_sigma", 0.05},
                                                 {"init_bias_sigma", 0.05}}));
    std::vector<att_output> outs;
    const auto est = run_filter(f, r, nullptr, &outs);
    double sum = 0;
    std::size_t n = 0, above = 0;
    for (std::size_t k = static_cast<std::size_t>(10 * rate); k < r.size(); ++k) {
      REQUIRE((outs[k].valid & ATT_O_COVARIANCE));
      const Vec3 e = world_error(est[k], r.truth[k]);
      const double nees = e.dot(cov_of(outs[k]).ldlt().solve(e));
      sum += nees;
      above += nees > 11.345 ? 1 : 0;
      ++n;
    }
    means.push_back(sum / static_cast<double>(n));
    fracs.push_back(static_cast<double>(above) / static_cast<double>(n));
  }
  auto mean_se = [](const std::vector<double> &v) {
    double m = 0, s2 = 0;
    for (double x : v) m += x / static_cast<double>(v.size());
    for (double x : v) s2 += (x - m) * (x - m) / static_cast<double>(v.size() - 1);
    return std::pair<double, double>{m, std::sqrt(s2 / static_cast<double>(v.size()))};
  };
  const auto [nees, nees_se] = mean_se(means);
  const auto [frac, frac_se] = mean_se(fracs);
  INFO("mean NEES " << nees << " +- " << nees_se << " (chi2(3): 3); beyond the 99% ellipsoid " << 100 * frac << "% +- "
                    << 100 * frac_se << "%");
  CHECK(std::fabs(nees - 3.0) < 3.0 * nees_se);
  CHECK(frac < 0.01 + 3.0 * frac_se);
}

// Gyro bias recovery on a static device (9-axis, so every axis is observed: tilt by the accelerometer,
// heading by the magnetometer). A constant bias of 0.05 rad/s. For a measured angle θ(t) = θ₀ − b t + noise the
// least-squares slope over T seconds (f samples/s, white angle noise σ_θ, angle random walk σ_v) has variance
// 12 σ_θ²/(f T³) + 1.2 σ_v²/T, an upper bound on the Kalman filter's (optimal) one. σ_θ = σ_a/g for the two
// tilt axes and σ_m/|m_h| for the heading. The stated time T is where three times the summed standard
// deviation falls to 10% of |b|; from then on the estimate must stay within 10% of the true bias.
TEST_CASE("mekf recovers a constant gyro bias within the time its noise allows", "[mekf][filter][bias]") {
  const double rate = 100, sg = 0.005, sa = 0.01, sm = 1.0;
  const Vec3 bias = 0.05 * Vec3(1, -1, 1).normalized();
  SyntheticSpec spec;
  spec.rate_hz = rate;
  spec.q0 = from_euler_zyx(0.2, 0.1, 0.3);
  spec.gyro_bias = bias;
  spec.gyro_noise = sg;
  spec.accel_noise = sa;
  spec.mag_noise = sm;
  spec.duration_s = 60;
  const Recording r = synthesize(spec);
  const double sv = sg / std::sqrt(rate);
  FilterInstance f = make_filter(
      "mekf",
      core(
          {{"gyro_noise", sv}, {"gyro_bias_rw", 0.0}, {"acc_noise", sa}, {"mag_noise", sm}, {"init_bias_sigma", 0.1}}));
  std::vector<att_output> outs;
  run_filter(f, r, nullptr, &outs);
  const double st = sa / kG, sh = sm / kMagNorth;
  auto var = [&](double s, double T) { return 12 * s * s / (rate * T * T * T) + 1.2 * sv * sv / T; };
  double T = 0.1;
  while (3 * std::sqrt(2 * var(st, T) + var(sh, T)) > 0.1 * bias.norm()) T += 0.01;
  double worst_after = 0, t_reached = INFINITY;
  for (std::size_t k = 0; k < outs.size(); ++k) {
    REQUIRE((outs[k].valid & ATT_O_GYRO_BIAS));
    const double t = static_cast<double>(r.samples[k].t_ns) * 1e-9;
    const double e = (to_vec(outs[k].gyro_bias) - bias).norm();
    if (t >= T) worst_after = std::max(worst_after, e);
    if (e < 0.1 * bias.norm() && !std::isfinite(t_reached)) t_reached = t;
  }
  INFO("stated time " << T << " s; first within 10% at " << t_reached << " s; largest error after the stated time "
                      << worst_after / bias.norm() * 100 << "% of |b|; final estimate "
                      << to_vec(outs.back().gyro_bias).transpose());
  CHECK(worst_after < 0.1 * bias.norm());
}

// The magnetometer corrects the heading only: its gain's tilt rows are zero and its bias rows act along the
// body up axis, so on a static device a disturbed magnetometer cannot change the inclination. (a) A magnet
// near the phone (world-frame field of up to ~245 uT plus fluctuations, |m| up to ~250 uT): the norm gate
// rejects it above 100 uT, and what passes while the magnet comes and goes moves the heading only.
// Compared with the same recording without the magnet: pitch and roll differ by less than 0.1°.
TEST_CASE("mekf: a magnet near a static device moves the heading, never pitch or roll", "[mekf][filter][disturbance]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.5, -0.1, 0.15);
  spec.duration_s = 46;
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  const Recording clean = synthesize(spec);
  const Vec3 dir = Vec3(1.0, -0.4, 0.5).normalized();
  spec.mag_disturbance = [dir](double t) -> Vec3 {
    const double t0 = 20, len = 6;
    if (t < t0 || t > t0 + len) return Vec3::Zero();
    const double u = t - t0;
    const double env = u < 1         ? 0.5 - 0.5 * std::cos(kPi * u)
                       : u > len - 1 ? 0.5 - 0.5 * std::cos(kPi * (len - u))
                                     : 1.0;
    return env * (245.0 * dir + Vec3(25 * std::sin(2 * kPi * 1.7 * t), 20 * std::sin(2 * kPi * 3.1 * t + 1),
                                     15 * std::sin(2 * kPi * 0.9 * t)));
  };
  const Recording dist = synthesize(spec);
  double peak = 0;
  for (const auto &s : dist.samples) peak = std::max(peak, to_vec(s.mag).norm());
  const auto params = core({{"gyro_noise", 0.005 / 10.0}, {"acc_noise", 0.05}, {"mag_noise", 0.5}});
  FilterInstance a = make_filter("mekf", params), b = make_filter("mekf", params);
  std::vector<att_output> outs;
  const auto ec = run_filter(a, clean);
  const auto ed = run_filter(b, dist, nullptr, &outs);
  double dpitch = 0, droll = 0, dyaw = 0;
  std::size_t rejected = 0;
  for (std::size_t k = 0; k < ec.size(); ++k) {
    const Euler x = euler_zyx(ec[k]), y = euler_zyx(ed[k]);
    dpitch = std::max(dpitch, std::fabs(x.pitch - y.pitch) * kDeg);
    droll = std::max(droll, std::fabs(wrap_pi(x.roll - y.roll)) * kDeg);
    dyaw = std::max(dyaw, std::fabs(wrap_pi(x.yaw - y.yaw)) * kDeg);
    rejected += (outs[k].status & ATT_ST_MAG_REJECTED) ? 1 : 0;
  }
  INFO("peak |m| " << peak << " uT; magnetometer rejected in " << rejected << " samples; largest difference to "
                   << "the clean run: yaw " << dyaw << ", pitch " << dpitch << ", roll " << droll << " deg");
  CHECK(peak > 240);
  CHECK(rejected > 400);  // |m| > 100 uT for at least 4 of the 6 s
  CHECK(dpitch < 0.1);
  CHECK(droll < 0.1);
}

// (b) A disturbance inside the norm gate: a constant 20 uT added towards east from 10 s to 30 s turns the
// horizontal field by atan(20 / |m_h|) and leaves |m| well inside 10-100 uT. Pitch and roll stay within 0.1°
// of the undisturbed run (same noise). The optimal gain (mag_heading_only off) also tilts the estimate (the
// heading row's tilt terms tan(dip) couple them): that run must move pitch/roll by more than 0.1°, or this
// test could not tell the two apart. The heading follows the step as the filter's own recursion says: with a
// horizontal earth field (dip 0) the heading row has no tilt terms, so for the difference between the two
// runs the heading axis is exactly the two-state filter AxisKf (r = (σ_m/|m_h|)², |m_h| = 30 uT, 36.06 uT
// while disturbed) driven by the step; the predicted heading change at 30 s must hold to 0.2° (the runs'
// gains differ while disturbed, so their noise responses differ by a fraction of the heading's own
// standard deviation, 0.06°).
TEST_CASE("mekf: a magnetometer disturbance inside the gate moves only the heading", "[mekf][filter][disturbance]") {
  const double rate = 100, sv = 0.005 / 10.0, sm = 0.5, s0 = 0.1, sb0 = 0.005, su = 2e-6;
  for (const Vec3 &field : {Vec3(0.0, kMagNorth, kMagUp), Vec3(0.0, 30.0, 0.0)}) {
    SyntheticSpec spec;
    spec.rate_hz = rate;
    spec.q0 = from_euler_zyx(-1.0, 0.2, -0.1);
    spec.duration_s = 40;
    spec.gyro_noise = 0.005;
    spec.accel_noise = 0.05;
    spec.mag_noise = sm;
    spec.mag_world = field;
    const Recording clean = synthesize(spec);
    spec.mag_disturbance = [](double t) -> Vec3 { return (t >= 10 && t < 30) ? Vec3(20, 0, 0) : Vec3::Zero(); };
    const Recording dist = synthesize(spec);
    const double mh = field.head<2>().norm(), turn = std::atan2(20.0, mh);
    // The step response of the heading recursion (offset of the disturbed run's estimate: heading, bias).
    AxisKf kf{s0 * s0, 0.0, sb0 * sb0, 0.0, 0.0};
    double psi = 0, bias = 0, predicted = 0;
    for (std::size_t k = 1; k < dist.size(); ++k) {
      const double t = static_cast<double>(dist.samples[k].t_ns) * 1e-9;
      if (t >= 30) break;
      kf.predict(1.0 / rate, sv, su);
      psi -= bias / rate;
      const bool on = t >= 10;
      const double h = on ? std::hypot(20.0, mh) : mh, r = (sm / h) * (sm / h);
      const double s = kf.p00 + r, k0 = kf.p00 / s, k1 = kf.p01 / s, nu = (on ? turn : 0.0) - psi;
      psi += k0 * nu;
      bias += k1 * nu;
      kf.update(r);
      predicted = psi * kDeg;
    }
    const bool dipped = field.z() != 0.0;
    for (int heading_only : {1, 0}) {
      if (!dipped && !heading_only) continue;
      const auto params = core({{"gyro_noise", sv},
                                {"acc_noise", 0.05},
                                {"mag_noise", sm},
                                {"init_attitude_sigma", s0},
                                {"init_bias_sigma", sb0},
                                {"gyro_bias_rw", su},
                                {"mag_heading_only", static_cast<double>(heading_only)}});
      FilterInstance a = make_filter("mekf", params), b = make_filter("mekf", params);
      const auto ec = run_filter(a, clean), ed = run_filter(b, dist);
      double tilt = 0, yaw_end = 0;
      for (std::size_t k = 0; k < ec.size(); ++k) {
        const Euler x = euler_zyx(ec[k]), y = euler_zyx(ed[k]);
        tilt = std::max({tilt, std::fabs(x.pitch - y.pitch) * kDeg, std::fabs(wrap_pi(x.roll - y.roll)) * kDeg});
        if (static_cast<double>(dist.samples[k].t_ns) * 1e-9 < 30) yaw_end = std::fabs(wrap_pi(y.yaw - x.yaw)) * kDeg;
      }
      INFO("field " << field.transpose() << " uT, mag_heading_only " << heading_only << ": heading moved " << yaw_end
                    << " deg (recursion " << predicted << ", the field turned " << turn * kDeg
                    << "); largest pitch/roll difference " << tilt << " deg");
      if (heading_only) {
        CHECK(tilt < 0.1);
        CHECK(yaw_end > 0.5 * turn * kDeg);
        if (!dipped) CHECK(std::fabs(yaw_end - predicted) < 0.2);
      } else {
        CHECK(tilt > 0.1);
      }
    }
  }
}

// Accelerometer noise inflation. A static device shaken by an external acceleration of 3 m/s² amplitude at
// 2 Hz along a direction with a vertical part, for 10 s: the specific force then deviates from g in norm and
// direction (up to ~17°). Inflating the accelerometer noise as |a| departs from g (Android's form, and the
// additive form) lowers its weight exactly then, so the tilt error is smaller than with the plain noise.
TEST_CASE("mekf: accelerometer noise inflation reduces the tilt error under external acceleration", "[mekf][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.3, 0.2, -0.1);
  spec.duration_s = 30;
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  const Vec3 dir = Vec3(1.0, 0.3, 0.8).normalized();
  spec.external_accel = [dir](double t) -> Vec3 {
    return (t >= 10 && t < 20) ? Vec3(3.0 * std::sin(2 * kPi * 2.0 * t) * dir) : Vec3::Zero();
  };
  const Recording r = synthesize(spec);
  auto tilt_rmse = [&](double model, double coeff) {
    FilterInstance f = make_filter("mekf", core({{"gyro_noise", 0.005 / 10.0},
                                                 {"acc_noise", 0.05},
                                                 {"mag_noise", 0.5},
                                                 {"acc_inflation_model", model},
                                                 {"acc_inflation", coeff}}));
    const auto est = run_filter(f, r);
    double s = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < est.size(); ++k) {
      const double t = static_cast<double>(r.samples[k].t_ns) * 1e-9;
      if (t < 10 || t >= 22) continue;
      s += std::pow(inclination_deg(est[k], r.truth[k]), 2);
      ++n;
    }
    return std::sqrt(s / static_cast<double>(n));
  };
  const double none = tilt_rmse(2, 0), android = tilt_rmse(0, 1.0), additive = tilt_rmse(1, 1.0);
  INFO("tilt RMSE during the shaking: none " << none << ", android " << android << ", additive " << additive << " deg");
  CHECK(android < none);
  CHECK(additive < none);
}

// Garbage in: non-finite, zero, overflowing and missing vectors, a reading beyond any gyro's range, a
// physically possible 40 rad/s spike for one sample (integrated: the attitude jumps by 23°) and a 1000 s gap.
// Every output is finite and unit with a finite symmetric positive-definite covariance and a finite bias, and
// each unusable vector is reported; for the plain MEKF as well as for the defaults. With the defaults the
// filter also recovers: after the gap P has grown by σ_v²·1000 s + σ_b²·(1000 s)², far beyond any error, so
// the first samples after it reset the attitude with gains ≈ 1 to the accuracy of one accelerometer and
// magnetometer sample (σ_a/g = 0.3°, σ_m/|m_h| = 1.3° per axis), which 34 s of clean data then average:
// the final error is below 1° and inside the 99% ellipsoid of the reported covariance.
TEST_CASE("mekf keeps a finite unit state and an SPD covariance on garbage input", "[mekf][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.7, 0.2, -0.3);
  spec.duration_s = 40;
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  Recording r = synthesize(spec);
  std::vector<uint32_t> expect(r.size(), 0u);
  std::vector<att_result> expect_rc(r.size(), ATT_OK);
  const double nan = std::nan(""), inf = INFINITY;
  auto &s = r.samples;
  s[200].gyro = {nan, 0, 0}, expect[200] = ATT_ST_GYRO_SKIPPED;
  s[210].accel = {0, nan, 9.8}, expect[210] = ATT_ST_ACCEL_SKIPPED;
  s[220].mag = {0, 0, 0}, expect[220] = ATT_ST_MAG_SKIPPED;
  s[230].accel = {s[230].accel.x * 1e150, s[230].accel.y * 1e150, s[230].accel.z * 1e150};  // huge, usable
  expect[230] = ATT_ST_ACCEL_REJECTED;                                        // | |a| - g | beyond acc_norm_gate
  s[240].accel = {1e300, -1e300, 1e300}, expect[240] = ATT_ST_ACCEL_SKIPPED;  // |a| overflows
  s[250].gyro = {1e300, 1e300, -1e300}, expect[250] = ATT_ST_GYRO_SKIPPED;    // |w| overflows
  s[260].gyro = {1e100, -3e100, 2e100}, expect[260] = ATT_ST_GYRO_SKIPPED;    // beyond gyro_max
  s[262].gyro = {40, 0, 0};  // finite and possible: integrated, the attitude jumps by 0.4 rad
  s[265].mag = {500, 0, 0}, expect[265] = ATT_ST_MAG_REJECTED;  // outside the norm gate
  s[270].valid = 0, expect[270] = ATT_ST_GYRO_SKIPPED | ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED;
  expect_rc[270] = ATT_W_SAMPLE_IGNORED;
  for (std::size_t k = 280; k < 380; ++k) s[k].valid &= ~uint32_t{ATT_S_MAG}, expect[k] = ATT_ST_MAG_SKIPPED;
  for (std::size_t k = 400; k < 500; ++k) s[k].valid &= ~uint32_t{ATT_S_ACCEL}, expect[k] = ATT_ST_ACCEL_SKIPPED;
  s[500].mag = {inf, 0, 0}, s[500].accel = {-nan, 0, 0}, s[500].gyro = {0, -inf, 0};
  expect[500] = ATT_ST_GYRO_SKIPPED | ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED;
  expect_rc[500] = ATT_W_SAMPLE_IGNORED;
  s[510].accel = {0, 0, 0}, s[510].mag = {1e-320, 0, 0}, expect[510] = ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED;
  for (std::size_t k = 600; k < s.size(); ++k) s[k].t_ns += 1000000000000LL;  // a 1000 s gap
  for (const auto &params : {std::map<std::string, double>{}, core()}) {
    FilterInstance f = make_filter("mekf", params);
    f.initialize();
    for (std::size_t k = 0; k < r.size(); ++k) {
      att_output o = make_output();
      const att_result rc = f.update(r.samples[k], o);
      INFO("sample " << k << (params.empty() ? " (defaults)" : " (core)"));
      REQUIRE(rc == expect_rc[k]);
      REQUIRE((o.valid & ATT_O_ATTITUDE));
      REQUIRE(is_unit(to_quat(o.q), 1e-9));
      CHECK((o.status & expect[k]) == expect[k]);
      REQUIRE((o.valid & ATT_O_COVARIANCE));
      REQUIRE((o.valid & ATT_O_GYRO_BIAS));
      REQUIRE(std::isfinite(to_vec(o.gyro_bias).norm()));
      const Mat3 C = cov_of(o);
      REQUIRE(C.allFinite());
      CHECK((C - C.transpose()).norm() <= 1e-12 * C.norm());
      CHECK(Eigen::SelfAdjointEigenSolver<Mat3>(C).eigenvalues().minCoeff() > 0.0);
      if (k + 1 == r.size() && params.empty()) {
        const Vec3 e = world_error(to_quat(o.q), r.truth[k]);
        INFO("final error " << e.norm() * kDeg << " deg, NEES " << e.dot(C.ldlt().solve(e)));
        CHECK(e.norm() * kDeg < 1.0);
        CHECK(e.dot(C.ldlt().solve(e)) < 11.345);
      }
    }
  }
}

// The reset of P when it stops being positive definite. No input drives this filter's P there (the Joseph
// form keeps it PSD, gates keep the noise finite and positive), so the test makes one: it saves the state
// (extension attitude.state/1), turns P's (0,0) element, the reported cov[0], negative and loads it back.
// The next update resets P to P₀ (ATT_ST_RECOVERED) and the reported covariance is P₀'s again.
TEST_CASE("mekf resets P when it stops being positive definite", "[mekf][filter]") {
  const Recording r = static_recording(3);
  FilterInstance f = make_filter("mekf", core());
  f.initialize();
  att_output o = make_output();
  for (std::size_t k = 0; k < 100; ++k) REQUIRE(f.update(r.samples[k], o) == ATT_OK);
  const auto *ext = static_cast<const att_ext_state *>(f.raw()->get_extension(f.raw(), ATT_EXT_STATE));
  REQUIRE(ext);
  std::vector<unsigned char> blob(static_cast<std::size_t>(ext->state_size(f.raw())));
  uint64_t written = 0;
  REQUIRE(ext->save(f.raw(), blob.data(), blob.size(), &written) == ATT_OK);
  std::size_t hits = 0;
  for (std::size_t i = 0; i + sizeof(double) <= blob.size(); ++i) {
    double v;
    std::memcpy(&v, &blob[i], sizeof v);
    if (v == o.cov[0]) {
      const double bad = -1.0;
      std::memcpy(&blob[i], &bad, sizeof bad);
      ++hits;
    }
  }
  REQUIRE(hits >= 1);
  REQUIRE(ext->load(f.raw(), blob.data(), blob.size()) == ATT_OK);
  REQUIRE(f.update(r.samples[100], o) >= ATT_OK);
  CHECK((o.status & ATT_ST_RECOVERED));
  const Mat3 C = cov_of(o);
  const double s0 = 0.1;  // init_attitude_sigma's default: P₀
  CHECK((C - s0 * s0 * Mat3::Identity()).norm() < 1e-15);
  for (std::size_t k = 101; k < r.size(); ++k) {
    REQUIRE(f.update(r.samples[k], o) == ATT_OK);
    REQUIRE(!(o.status & ATT_ST_RECOVERED));
    REQUIRE(Eigen::SelfAdjointEigenSolver<Mat3>(cov_of(o)).eigenvalues().minCoeff() > 0.0);
  }
}

// Without any observation of the heading (6-axis mode, static, noise-free so the bias estimate stays 0), the
// heading error variance follows the prediction alone: θ_z(t) = θ_z(0) − β t + ∫η_v + ∫∫η_u, so
// P_zz(t) = σ₀² + σ_b0² t² + σ_v² t + σ_u² t³/3 exactly (the Farrenkopf Q is exact at ω = 0). The reported
// covariance's heading entry must be that, which checks Φ, Q and the output together.
TEST_CASE("mekf's reported heading variance grows exactly as its prediction model says (6-axis)", "[mekf][filter]") {
  const Recording r = static_recording(20);
  const double sv = 2e-3, su = 1e-4, s0 = 0.1, sb = 0.01;
  FilterInstance f = make_filter("mekf", core({{"mode", 1},
                                               {"gyro_noise", sv},
                                               {"gyro_bias_rw", su},
                                               {"init_attitude_sigma", s0},
                                               {"init_bias_sigma", sb}}));
  std::vector<att_output> outs;
  run_filter(f, r, nullptr, &outs);
  double worst = 0;
  for (std::size_t k = 0; k < outs.size(); k += 50) {
    const double t = static_cast<double>(r.samples[k].t_ns) * 1e-9;
    const double expect = s0 * s0 + sb * sb * t * t + sv * sv * t + su * su * t * t * t / 3.0;
    worst = std::max(worst, std::fabs(outs[k].cov[8] / expect - 1.0));
    CHECK((outs[k].status & ATT_ST_MAG_SKIPPED));
  }
  INFO("largest relative difference " << worst);
  CHECK(worst < 1e-9);
}

// 6-axis mode (game rotation vector) never reads the magnetometer: the same recording with its
// magnetometer replaced by garbage gives bitwise the same outputs; and its inclination follows the truth.
TEST_CASE("mekf in 6-axis mode ignores the magnetometer entirely", "[mekf][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(1.0, 0.3, 0.2);
  spec.segments = {{5, Vec3::Zero()}, {20, Vec3(0.3, -0.5, 0.8)}};
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  const Recording r = synthesize(spec);
  Recording g = r;
  for (std::size_t k = 0; k < g.size(); ++k) g.samples[k].mag = {std::sin(0.1 * static_cast<double>(k)) * 300, 7, 1e-9};
  FilterInstance a = make_filter("mekf", {{"mode", 1}}), b = make_filter("mekf", {{"mode", 1}});
  std::vector<att_output> oa, ob;
  const auto ea = run_filter(a, r, nullptr, &oa);
  run_filter(b, g, nullptr, &ob);
  double worst_incl = 0;
  for (std::size_t k = 0; k < oa.size(); ++k) {
    INFO("sample " << k);
    REQUIRE(std::memcmp(&oa[k].q, &ob[k].q, sizeof(att_quat)) == 0);
    REQUIRE(std::memcmp(oa[k].cov, ob[k].cov, sizeof oa[k].cov) == 0);
    worst_incl = std::max(worst_incl, inclination_deg(ea[k], r.truth[k]));
  }
  INFO("largest inclination error " << worst_incl << " deg");
  CHECK(worst_incl < 1.0);
}

// Multi-rate input: gyro-only samples predict, accelerometer-only and magnetometer-only samples update. A
// 400 Hz noise-free constant-rate recording split into gyro-only (even) and accelerometer + magnetometer
// (odd) samples; the samples without gyro propagate with the last gyro reading (gyro_hold), which is exact at
// constant rate except at the one rate change (error |Δω| Δt there, corrected afterwards). So the error
// stays below |Δω| Δt plus rounding; and a stream with the gyro on every sample and the magnetometer on
// every fourth gives the same bound.
TEST_CASE("mekf takes gyro, accelerometer and magnetometer on separate samples", "[mekf][filter]") {
  SyntheticSpec spec;
  spec.rate_hz = 400;
  spec.q0 = from_euler_zyx(0.4, -0.3, 0.6);
  const Vec3 w(0.3, -0.5, 0.8);
  spec.segments = {{2, Vec3::Zero()}, {8, w}};
  const Recording r = synthesize(spec);
  Recording split = r, sparse = r;
  for (std::size_t k = 0; k < r.size(); ++k) {
    split.samples[k].valid = (k % 2 == 0 && k > 0) ? uint32_t{ATT_S_GYRO} : uint32_t{ATT_S_ACCEL | ATT_S_MAG};
    if (k % 4 != 0) sparse.samples[k].valid &= ~uint32_t{ATT_S_MAG};
  }
  const double bound = w.norm() / spec.rate_hz * kDeg + 1e-6;
  for (const Recording *rec : {&split, &sparse}) {
    FilterInstance f = make_filter("mekf", core());
    std::vector<att_output> outs;
    const auto est = run_filter(f, *rec, nullptr, &outs);
    double worst = 0;
    for (std::size_t k = 0; k < est.size(); ++k) worst = std::max(worst, angle_deg(est[k], rec->truth[k]));
    INFO((rec == &split ? "split" : "sparse") << " stream: largest error " << worst << " deg (bound " << bound << ")");
    CHECK(worst < bound);
    if (rec == &split) {
      CHECK((outs[2].status & (ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED)) ==
            (ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED));
      CHECK((outs[3].status & ATT_ST_GYRO_SKIPPED));
    }
  }
}

// initialize() options are honoured: the gyro bias and the covariance come back out unchanged after a
// gyro-only first sample (nothing to update with, Δt = 0); a covariance that is not positive definite is
// refused; init.mag_ref's declination sets true north (without it the filter's north is magnetic, off by the
// declination); init.gravity is the g of the free-fall gate.
TEST_CASE("mekf honours initialize()'s bias, covariance, reference field and gravity", "[mekf][filter]") {
  const Quat q0 = from_euler_zyx(0.3, 0.1, -0.2);
  {
    FilterInstance f = make_filter("mekf");
    att_init_info init = init_with_attitude(q0);
    init.valid |= ATT_I_GYRO_BIAS | ATT_I_COVARIANCE;
    init.gyro_bias0 = {0.01, -0.02, 0.03};
    const double c[9] = {4e-4, 1e-5, 0, 1e-5, 9e-4, 2e-5, 0, 2e-5, 1e-2};
    std::copy(c, c + 9, init.cov0);
    f.initialize(&init);
    att_sample s = make_sample(1000);
    s.valid = ATT_S_GYRO;
    s.gyro = {0.1, 0.2, 0.3};
    att_output o = make_output();
    REQUIRE(f.update(s, o) == ATT_OK);
    CHECK(angle_deg(to_quat(o.q), q0) < 1e-9);
    CHECK(to_vec(o.gyro_bias) == Vec3(0.01, -0.02, 0.03));
    for (int i = 0; i < 9; ++i) CHECK(o.cov[i] == c[i]);
    init.cov0[0] = -1e-4;
    CHECK_THROWS(f.initialize(&init));
  }
  {
    const double decl = 10.0 * kPi / 180.0;
    SyntheticSpec spec;
    spec.q0 = q0;
    spec.duration_s = 5;
    spec.mag_world = Vec3(kMagNorth * std::sin(decl), kMagNorth * std::cos(decl), kMagUp);
    const Recording r = synthesize(spec);
    FilterInstance a = make_filter("mekf"), b = make_filter("mekf");
    att_init_info init = make_init_info();
    init.valid = ATT_I_MAG_REF;
    init.mag_ref = to_att(spec.mag_world);
    const auto ea = run_filter(a, r), eb = run_filter(b, r, &init);
    INFO("heading error without / with mag_ref: " << heading_deg(ea.back(), r.truth.back()) << " / "
                                                  << heading_deg(eb.back(), r.truth.back()) << " deg");
    CHECK(std::fabs(heading_deg(ea.back(), r.truth.back()) - 10.0) < 0.5);
    CHECK(heading_deg(eb.back(), r.truth.back()) < 0.5);
  }
  {
    const Recording r = static_recording(1);
    FilterInstance a = make_filter("mekf", {{"acc_free_fall", 0.9}}), b = make_filter("mekf", {{"acc_free_fall", 0.9}});
    att_init_info init = make_init_info();
    init.valid = ATT_I_GRAVITY;
    init.gravity = 12.0;  // |a| = 9.81 < 0.9 * 12: "free fall"
    std::vector<att_output> oa, ob;
    run_filter(a, r, nullptr, &oa);
    run_filter(b, r, &init, &ob);
    CHECK(!(oa[10].status & ATT_ST_ACCEL_REJECTED));
    CHECK((ob[10].status & ATT_ST_ACCEL_REJECTED));
  }
}

// NED output is the exact rotation of the ENU filter's: q_ned = q_ned_from_enu ⊗ q_enu and the covariance
// turns with it (x <-> y, z -> -z).
TEST_CASE("mekf in NED is the ENU filter rotated", "[mekf][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.8, 0.2, 0.1);
  spec.segments = {{3, Vec3::Zero()}, {10, Vec3(0.2, 0.4, -0.6)}};
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  const Recording r = synthesize(spec);
  FilterInstance e = make_filter("mekf"), n = make_filter("mekf", {}, ATT_FRAME_NED);
  std::vector<att_output> oe, on;
  run_filter(e, r, nullptr, &oe);
  run_filter(n, r, nullptr, &on);
  const Quat ned_from_enu(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
  const Mat3 M = ned_from_enu.toRotationMatrix();
  double worst = 0, worst_cov = 0;
  for (std::size_t k = 0; k < oe.size(); ++k) {
    worst = std::max(worst, angle_between_deg(ned_from_enu * to_quat(oe[k].q), to_quat(on[k].q)));
    const Mat3 ce = M * cov_of(oe[k]) * M.transpose();
    worst_cov = std::max(worst_cov, (ce - cov_of(on[k])).norm() / ce.norm());
  }
  INFO("largest difference " << worst << " deg, covariance " << worst_cov);
  CHECK(worst < 1e-9);
  CHECK(worst_cov < 1e-9);
}
