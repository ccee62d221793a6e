// VQF through the ABI on synthetic data with exactly known attitude (attitude::synthesize).
//
// Notation: Ts sample time; tau_acc = 3 s, tau_mag = 9 s and the other defaults of the paper's VQFParams.
// The accelerometer filter is a 2nd-order Butterworth with f_c = sqrt(2)/(2 pi tau): its continuous step
// response is s(t) = 1 - exp(-t/tau) (cos(t/tau) + sin(t/tau)), the heading filter a first-order one with
// gain k = 1 - exp(-Ts/tau_mag) per magnetometer sample.
#include <attitude/core/synthetic.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>

#include "support.hpp"

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;
constexpr uint32_t kStRest = 1u << 8;  // the plugin's proposed ATT_ST_REST bit

// The paper's defaults, SI.
constexpr double kTauAcc = 3.0, kTauMag = 9.0;
constexpr double kSigmaInit = 0.5 * kRad, kSigmaMotion = 0.1 * kRad, kSigmaRest = 0.03 * kRad;
constexpr double kForgetting = 100.0, kBiasClip = 2.0 * kRad, kRestMinT = 1.5, kRestTau = 0.5;
constexpr double kRestThGyr = 2.0 * kRad;

Quat axis_angle(double deg, const Vec3 &axis) {
  return Quat(Eigen::AngleAxisd(deg * kRad, axis.normalized()));
}

const std::map<std::string, double> kBasic = {
    {"motion_bias_estimation", 0.0}, {"rest_bias_estimation", 0.0}, {"mag_disturbance_rejection", 0.0}};

std::vector<att_output> run(const Recording &r, const std::map<std::string, double> &params = {},
                            const att_init_info *init = nullptr) {
  FilterInstance f = make_filter("vqf", params);
  std::vector<att_output> outs;
  run_filter(f, r, init, &outs);
  return outs;
}
double tsec(const Recording &r, std::size_t i) {
  return static_cast<double>(r.samples[i].t_ns) * 1e-9;
}
Quat q_of(const att_output &o) {
  return to_quat(o.q);
}

// Signed heading error (rad): the z rotation of the earth-frame error q_est (x) q_true*.
double heading_err(const Quat &est, const Quat &truth) {
  Quat e = est * truth.conjugate();
  if (e.w() < 0) e.coeffs() *= -1.0;
  return 2.0 * std::atan2(e.z(), e.w());
}
// Inclination error (rad): the angle between the estimated and the true up direction in the body frame
// (= BROAD's inclination error, computed without acos near 1).
double incl_err(const Quat &est, const Quat &truth) {
  const Vec3 a = est.conjugate() * Vec3::UnitZ(), b = truth.conjugate() * Vec3::UnitZ();
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double butter_step(double t, double tau) {
  const double x = t / tau;
  return 1.0 - std::exp(-x) * (std::cos(x) + std::sin(x));
}
// The filtered direction starts at the (wrong) up direction and moves along the chord to the true one as
// (1 - s) z + s g: its angle to g after a start error phi.
double predicted_tilt(double t, double phi) {
  const double s = butter_step(t, kTauAcc);
  return std::fabs(std::atan2((1 - s) * std::sin(phi), s + (1 - s) * std::cos(phi)));
}

// Kalman filter coefficients per accelerometer step (the paper's parametrisation).
double bias_v(double ts) {
  return std::pow(0.1 * kRad, 2) * ts / kForgetting;
}
double bias_w(double sigma, double ts) {
  return std::pow(sigma, 4) / bias_v(ts) + sigma * sigma;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Static convergence.

// Basic filter (no bias estimation), static, started 30 deg off in inclination: at rest Ii does not move,
// so the filtered accelerometer direction follows the Butterworth step response from the wrong up to the
// true up, and the inclination error is exactly predicted_tilt(t). The discrete filter (bilinear) lags the
// continuous one by at most one sample, and the first sample has no time step: the deviation is below one
// sample period of the largest error rate, Ts max|dtheta/dt| <= Ts max|s'| sin(phi)/((1 + cos phi)/2) with
// max s' = sqrt(2)/tau exp(-pi/4). This also gives the time to reach 1 deg: the last crossing of 1 deg by
// predicted_tilt (11.0 s, after the 4.3% overshoot).
TEST_CASE("vqf: inclination converges from a wrong start along the Butterworth step response", "[vqf][filter]") {
  SyntheticSpec spec;
  spec.rate_hz = 100;
  spec.q0 = from_euler_zyx(0.4, 0.2, -0.3);
  spec.duration_s = 30;
  const Recording r = synthesize(spec);
  const double phi = 30.0 * kRad, ts = 1.0 / spec.rate_hz;
  const att_init_info init = init_with_attitude(axis_angle(30, Vec3::UnitX()) * r.truth[0]);
  const auto outs = run(r, kBasic, &init);
  const double rate_max = std::sqrt(2.0) / kTauAcc * std::exp(-kPi / 4) * std::sin(phi) / ((1 + std::cos(phi)) / 2);
  const double tol = ts * rate_max;
  double worst = 0, last_above_1deg = 0, pred_last_above = 0;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    const double t = tsec(r, i), e = incl_err(q_of(outs[i]), r.truth[i]), p = predicted_tilt(t, phi);
    worst = std::max(worst, std::fabs(e - p));
    if (e > kRad) last_above_1deg = t;
    if (p > kRad) pred_last_above = t;
  }
  INFO("largest deviation from the predicted curve " << worst / kRad << " deg (bound " << tol / kRad << ")");
  CHECK(worst <= tol);
  INFO("below 1 deg from " << last_above_1deg << " s, predicted " << pred_last_above << " s");
  CHECK(std::fabs(last_above_1deg - pred_last_above) <= 0.1);
}

// The full filter on the same start: before rest is detected (rest_min_t) the motion bias update treats the
// large inclination correction as bias. Each step moves the estimate by at most |K| |e| <= (P0/w_motion)
// sqrt(3) bias_clip (K = P C^T (W + C P C^T)^-1, |C| <= 1, W >= w_motion), so after n = rest_min_t/Ts steps
// |b_hat| <= b_max = n (P0/w_motion) sqrt(3) bias_clip; at rest it is pulled back to the true (zero) bias,
// by the rest update's recursive-least-squares fraction w_rest/(w_rest + m P). The extra rotation of Ii is
// at most b_max (rest_min_t/2 + Ts sum_m w_rest/(w_rest + m P)), and the inclination deviates from the basic
// filter's curve by at most that (times 1.043, the step response overshoot) plus the discretisation term.
TEST_CASE("vqf: with bias estimation the inclination converges within the bias estimate's drift", "[vqf][filter]") {
  SyntheticSpec spec;
  spec.rate_hz = 100;
  spec.q0 = from_euler_zyx(0.4, 0.2, -0.3);
  spec.duration_s = 30;
  const Recording r = synthesize(spec);
  const double phi = 30.0 * kRad, ts = 1.0 / spec.rate_hz;
  const att_init_info init = init_with_attitude(axis_angle(30, Vec3::UnitX()) * r.truth[0]);
  const auto outs = run(r, {}, &init);
  const double p0 = kSigmaInit * kSigmaInit, wm = bias_w(kSigmaMotion, ts), wr = bias_w(kSigmaRest, ts);
  const double n = kRestMinT / ts;
  const double b_max = n * (p0 / wm) * std::sqrt(3.0) * kBiasClip;
  const double p_rest = p0 / (1 + n * p0 / wm);
  double tail = 0;
  for (int m = 0; m < 3000; ++m) tail += ts * wr / (wr + m * p_rest);
  const double drift = b_max * (kRestMinT / 2 + tail);
  const double rate_max = std::sqrt(2.0) / kTauAcc * std::exp(-kPi / 4) * std::sin(phi) / ((1 + std::cos(phi)) / 2);
  const double tol = 1.043 * drift + ts * rate_max;
  double worst = 0;
  for (std::size_t i = 0; i < outs.size(); ++i)
    worst = std::max(worst, std::fabs(incl_err(q_of(outs[i]), r.truth[i]) - predicted_tilt(tsec(r, i), phi)));
  INFO("largest deviation from the basic filter's curve " << worst / kRad << " deg (bound " << tol / kRad << ")");
  CHECK(worst <= tol);
  CHECK(incl_err(q_of(outs.back()), r.truth.back()) < 0.01 * kRad);  // predicted_tilt(30 s) = 0.0018 deg
}

// Static, started with a pure heading error psi0 = 60 deg (inclination exact, so no correction, no bias
// update). Without a field reference the field is "disturbed" (none accepted yet: at rest no new field is
// accepted, that needs mag_new_min_gyr of motion): the rejection timer starts at its limit, so the first two
// samples are rejected (the first one has no time step) and every later one corrects at k/2
// (mag_rejection_factor 2): psi_n = psi0 (1 - k/2)^(n-1). With the reference given at initialize() the field
// is undisturbed after mag_min_undisturbed_time and the gain is k: psi_n = psi_60 (1 - k)^(n-60) from sample
// 60 on. Time to 1 deg: 2 tau_mag ln(60) = 74 s, resp. tau_mag ln(60) = 37 s.
TEST_CASE("vqf: heading converges from a wrong start at the rate tau_mag gives", "[vqf][filter]") {
  SyntheticSpec spec;
  spec.rate_hz = 100;
  spec.q0 = from_euler_zyx(0.4, 0.2, -0.3);
  spec.duration_s = 40;
  const Recording r = synthesize(spec);
  const double psi0 = 60.0 * kRad, k = 1.0 - std::exp(-0.01 / kTauMag);
  att_init_info init = init_with_attitude(rot_z(psi0) * r.truth[0]);
  {
    const auto outs = run(r, {}, &init);
    double worst = 0;
    for (std::size_t i = 1; i < outs.size(); ++i) {
      const double pred = psi0 * std::pow(1 - k / 2, static_cast<double>(i) - 1);
      worst = std::max(worst, std::fabs(heading_err(q_of(outs[i]), r.truth[i]) - pred));
    }
    INFO("no reference: largest deviation from psi0 (1 - k/2)^(n-1): " << worst << " rad");
    CHECK(worst < 1e-9);
    CHECK(incl_err(q_of(outs.back()), r.truth.back()) < 1e-9);
  }
  init.valid |= ATT_I_MAG_REF;
  init.mag_ref = to_att(spec.mag_world);
  {
    const auto outs = run(r, {}, &init);
    const double psi60 = heading_err(q_of(outs[60]), r.truth[60]);
    double worst = 0;
    for (std::size_t i = 60; i < outs.size(); ++i) {
      const double pred = psi60 * std::pow(1 - k, static_cast<double>(i) - 60);
      worst = std::max(worst, std::fabs(heading_err(q_of(outs[i]), r.truth[i]) - pred));
    }
    INFO("reference given: largest deviation from psi_60 (1 - k)^(n-60): " << worst << " rad");
    CHECK(worst < 1e-9);
    CHECK(std::fabs(heading_err(q_of(outs.back()), r.truth.back())) < psi0 * std::exp(-39.0 / kTauMag) * 1.01);
  }
}

// VQF's own start (no initial attitude): the accelerometer filter outputs the mean of its first samples for
// tau_acc and the heading gain is 1, 1/2, 1/3, ... (the running mean) for about tau_mag, so on noisy static
// data the error after the start is that of a mean: per axis sigma_a / (g sqrt(N)), N = tau_acc rate, for
// the inclination (Rayleigh-distributed over two axes: below 4 sigma with probability 1 - 3e-4), and
// sigma_m / (|B_h| sqrt(M)), M = tau_mag rate, for the heading (plus the inclination's effect on the
// field's horizontal direction, at most tan(dip) times the tilt).
TEST_CASE("vqf: self-initialises from the first samples with the accuracy of their mean", "[vqf][filter]") {
  SyntheticSpec spec;
  spec.rate_hz = 100;
  spec.q0 = from_euler_zyx(-2.0, 0.3, 0.5);
  spec.duration_s = 12;
  spec.accel_noise = 0.1;
  spec.mag_noise = 1.0;
  const Recording r = synthesize(spec);
  const auto outs = run(r);
  REQUIRE((outs[0].valid & ATT_O_ATTITUDE));
  CHECK((outs[0].status & ATT_ST_CONVERGING));
  const std::size_t n_acc = static_cast<std::size_t>(kTauAcc * spec.rate_hz) + 1;
  const std::size_t n_mag = static_cast<std::size_t>(kTauMag * spec.rate_hz) + 1;
  const double g = spec.gravity_world.norm();
  const double bh = std::hypot(spec.mag_world.x(), spec.mag_world.y());
  const double tan_dip = std::fabs(spec.mag_world.z()) / bh;
  const double s_incl = spec.accel_noise / (g * std::sqrt(static_cast<double>(n_acc)));
  const double s_head = spec.mag_noise / (bh * std::sqrt(static_cast<double>(n_mag)));
  const double e_incl = incl_err(q_of(outs[n_acc]), r.truth[n_acc]);
  INFO("inclination after tau_acc " << e_incl / kRad << " deg, 1 sigma " << s_incl / kRad);
  CHECK(e_incl < 4 * s_incl);
  const double e_head = std::fabs(heading_err(q_of(outs[n_mag]), r.truth[n_mag]));
  INFO("heading after tau_mag " << e_head / kRad << " deg, 1 sigma " << s_head / kRad);
  CHECK(e_head < 4 * s_head + tan_dip * 4 * s_incl);
  CHECK_FALSE((outs[n_mag + 1].status & ATT_ST_CONVERGING));  // both start-ups are over
}

// ---------------------------------------------------------------------------------------------------------
// Tracking with noise.

// Rotation without translation: the accelerometer reads gravity and the strapdown integration of the
// (piecewise constant) rates is exact, so the error is the noise's alone. Per axis, for the basic filter:
//  - gyro noise sigma_g: Ii is a random walk of diffusion D = sigma_g^2 Ts; the inclination sees it through
//    1 - H_butterworth: variance (D/pi) int (w^2 + 2 w_c^2)/(w^4 + w_c^4) dw = 3 D / (2 sqrt2 w_c) = 3 D tau/4;
//    the heading through 1 - H_first-order: D tau_mag / 2;
//  - accelerometer noise sigma_a: the Butterworth's noise gain sum h^2 = 2 ENBW / f_s = 1 / (2 tau f_s),
//    angle variance (sigma_a/g)^2 / (2 tau_acc f_s);
//  - magnetometer noise sigma_m: heading noise sigma_m/|B_h| per sample, variance times k/(2 - k);
//  - a tilt error moves the field's horizontal direction by up to tan(dip) times itself.
// RMS inclination sqrt(2) sigma_axis, RMS heading sigma_h. The RMS over 40 s (about 13 independent
// stretches of tau_acc) is within 1.5 of its expectation, the largest error within 4.5 sigma.
// The full filter adds the bias estimate's error db (rad/s): a rate error that the inclination filter
// follows with the ramp lag tau_acc |db| (and the heading with tau_mag |db_z|): added in quadrature with
// the RMS db the run shows.
TEST_CASE("vqf: tracks a rotation with noise within the noise's predicted error", "[vqf][filter]") {
  SyntheticSpec spec;
  spec.rate_hz = 200;
  spec.q0 = from_euler_zyx(1.0, 0.3, 0.2);
  spec.segments = {{5, Vec3::Zero()}, {20, Vec3(0.3, -0.5, 0.8)}, {20, Vec3(-0.6, 0.2, -0.4)}};
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  const Recording r = synthesize(spec);
  const double ts = 1.0 / spec.rate_hz, g = spec.gravity_world.norm();
  const double bh = std::hypot(spec.mag_world.x(), spec.mag_world.y());
  const double tan_dip = std::fabs(spec.mag_world.z()) / bh;
  const double d = spec.gyro_noise * spec.gyro_noise * ts;
  const double var_axis = 0.75 * d * kTauAcc + std::pow(spec.accel_noise / g, 2) / (2 * kTauAcc * spec.rate_hz);
  const double k = 1 - std::exp(-ts / kTauMag);
  const double var_head =
      d * kTauMag / 2 + std::pow(spec.mag_noise / bh, 2) * k / (2 - k) + tan_dip * tan_dip * var_axis;
  for (int full = 0; full < 2; ++full) {
    const auto outs = run(r, full ? std::map<std::string, double>{} : kBasic);
    double si = 0, sh = 0, sb = 0, sbz = 0, n = 0, mi = 0, mh = 0;
    for (std::size_t i = 0; i < outs.size(); ++i) {
      if (tsec(r, i) < 5) continue;  // scored from the start of the rotation (after the start-up at rest)
      const double ei = incl_err(q_of(outs[i]), r.truth[i]), eh = std::fabs(heading_err(q_of(outs[i]), r.truth[i]));
      const Vec3 db = to_vec(outs[i].gyro_bias);  // the true bias is zero
      si += ei * ei;
      sh += eh * eh;
      sb += db.squaredNorm();
      sbz += std::pow(db.dot(r.truth[i].conjugate() * Vec3::UnitZ()), 2);
      n += 1;
      mi = std::max(mi, ei);
      mh = std::max(mh, eh);
    }
    const double rms_i = std::sqrt(si / n), rms_h = std::sqrt(sh / n), rms_b = std::sqrt(sb / n);
    const double pred_i = std::sqrt(2 * var_axis + std::pow(kTauAcc * rms_b, 2));
    const double pred_h =
        std::sqrt(var_head + std::pow(kTauMag * std::sqrt(sbz / n), 2) + std::pow(tan_dip * kTauAcc * rms_b, 2));
    INFO((full ? "full" : "basic") << ": RMS inclination " << rms_i / kRad << " deg (expected " << pred_i / kRad
                                   << "), heading " << rms_h / kRad << " (expected " << pred_h / kRad << "), largest "
                                   << mi / kRad << " / " << mh / kRad << ", RMS bias error " << rms_b / kRad
                                   << " deg/s");
    CHECK(rms_i < 1.5 * pred_i);
    CHECK(rms_h < 1.5 * pred_h);
    CHECK(mi < 4.5 * pred_i);
    CHECK(mh < 4.5 * pred_h);
  }
}

// ---------------------------------------------------------------------------------------------------------
// Gyro bias.

// At rest a bias of norm 0.05 rad/s: rest is detected after rest_min_t (the low-passed gyro starts as the
// mean of the first samples, so it is the bias at once). Before that the motion updates gather at most
// n = rest_min_t/Ts measurements of weight 1/w_motion per axis, so the variance at rest is at least
// P_rest = P0/(1 + n P0/w_motion). From there each rest update is a recursive-least-squares step with
// measurement variance w_rest: the remaining error fraction after m steps is at most w_rest/(w_rest + m
// P_rest) (the process noise only makes P, hence the gain, larger), so 10% takes m <= 9 w_rest/P_rest
// steps: the bias is within 10% at rest_min_t + (m + 1) Ts = 1.92 s at 100 Hz.
// The paper's bias_clip (2 deg/s) limits the estimate per axis and rest requires the low-passed gyro below
// it, so a 0.05 rad/s bias along one axis (above the clip) needs bias_clip raised: with 0.1 rad/s the same
// bound holds.
TEST_CASE("vqf: recovers a gyro bias at rest to 10% in the time its Kalman filter gives", "[vqf][filter][bias]") {
  struct Case {
    Vec3 bias;
    std::map<std::string, double> params;
  };
  const Case cases[] = {{Vec3(0.05, -0.05, 0.05) / std::sqrt(3.0), {}}, {Vec3(0.05, 0.0, 0.0), {{"bias_clip", 0.1}}}};
  for (const auto &c : cases) {
    SyntheticSpec spec;
    spec.rate_hz = 100;
    spec.q0 = from_euler_zyx(0.2, 0.1, 0.3);
    spec.gyro_bias = c.bias;
    spec.gyro_noise = 0.002;
    spec.duration_s = 20;
    const Recording r = synthesize(spec);
    const auto outs = run(r, c.params);
    const double ts = 1.0 / spec.rate_hz, p0 = kSigmaInit * kSigmaInit;
    const double wm = bias_w(kSigmaMotion, ts), wr = bias_w(kSigmaRest, ts);
    const double p_rest = p0 / (1 + (kRestMinT / ts) * p0 / wm);
    const double bound = kRestMinT + (std::ceil(9 * wr / p_rest) + 1) * ts;
    double t10 = INFINITY, t_rest = INFINITY;
    bool inside = false;
    for (std::size_t i = 0; i < outs.size(); ++i) {
      REQUIRE((outs[i].valid & ATT_O_GYRO_BIAS));
      const bool ok = (to_vec(outs[i].gyro_bias) - c.bias).norm() < 0.1 * c.bias.norm();
      if (ok && !inside) t10 = tsec(r, i);
      if (!ok) t10 = INFINITY;
      inside = ok;
      if (std::isinf(t_rest) && (outs[i].status & kStRest)) t_rest = tsec(r, i);
    }
    INFO("bias " << c.bias.transpose() << ": rest from " << t_rest << " s, within 10% from " << t10 << " s (bound "
                 << bound << " s), final error " << (to_vec(outs.back().gyro_bias) - c.bias).norm() << " rad/s");
    CHECK(t_rest == Approx(kRestMinT).margin(ts + 1e-9));
    CHECK(t10 <= bound);
    CHECK((to_vec(outs.back().gyro_bias) - c.bias).norm() < 0.01 * c.bias.norm());
  }
}

// In motion (a rotation about a horizontal world axis, never at rest) the bias is observed through the
// inclination correction: the horizontal part of R b. Once the Kalman variance has settled at its design
// value sigma_motion^2 the gain per step is V/sigma_motion^2 = Ts/bias_forgetting_time, and before that
// larger, so an axis observed at every step loses at least the fraction Ts/T_f of its error per step, and
// an axis observed half the time (the two body axes turning through the vertical) half that: the error
// norm is at most |b| exp(-(t - t_lag)/(2 T_f)), with t_lag = 2 tau_acc for the low-passed measurement.
// Without motion bias estimation the estimate stays at zero.
TEST_CASE("vqf: estimates the gyro bias in motion", "[vqf][filter][bias]") {
  SyntheticSpec spec;
  spec.rate_hz = 100;
  spec.q0 = from_euler_zyx(0.2, 0.1, 0.3);
  spec.gyro_bias = Vec3(0.05, -0.05, 0.05) / std::sqrt(3.0);
  spec.segments = {{300, spec.q0.conjugate() * Vec3(0.5, 0, 0)}};
  spec.gyro_noise = 0.002;
  const Recording r = synthesize(spec);
  const auto outs = run(r);
  const double b = spec.gyro_bias.norm(), t_lag = 2 * kTauAcc;
  double worst_ratio = 0;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    CHECK_FALSE((outs[i].status & kStRest));
    const double t = tsec(r, i);
    if (t < t_lag) continue;
    const double err = (to_vec(outs[i].gyro_bias) - spec.gyro_bias).norm();
    worst_ratio = std::max(worst_ratio, err / (b * std::exp(-(t - t_lag) / (2 * kForgetting))));
  }
  const double final_err = (to_vec(outs.back().gyro_bias) - spec.gyro_bias).norm();
  INFO("largest error / bound " << worst_ratio << ", final error " << final_err / b << " of |b|");
  CHECK(worst_ratio <= 1.0);
  const auto off = run(r, {{"motion_bias_estimation", 0.0}});
  CHECK(to_vec(off.back().gyro_bias).norm() == 0.0);
}

// ---------------------------------------------------------------------------------------------------------
// Rest detection.

// Static 10 s, yawing at 0.5 rad/s for 5 s, static 10 s, yawing at -1 rad/s for 3 s, static 10 s; the yaw is
// about the vertical, so the accelerometer stays constant and only the gyro criterion acts. After a stop from rate w
// the low-passed gyro decays as w (1 - s(t)) (with the 4.3% undershoot of the Butterworth), and rest needs both |w -
// lp| = |lp| and |lp| below rest_th_gyr: rest is detected rest_min_t after the last time w |1 - s(t)| >= rest_th_gyr
// (0.99 s after a stop from 0.5 rad/s; 1.84 s after one from 1 rad/s, whose undershoot exceeds the threshold). At the
// first moving sample the deviation is w > threshold: rest ends at once. At the start rest comes after rest_min_t. The
// discrete filter and the first sample's unknown time step shift these by at most two samples.
TEST_CASE("vqf: detects rest in the windows its filter and thresholds give", "[vqf][filter][rest]") {
  SyntheticSpec spec;
  spec.rate_hz = 100;
  const Quat q0 = from_euler_zyx(0.7, 0.2, -0.1);
  spec.q0 = q0;
  const Vec3 up_body = q0.conjugate() * Vec3::UnitZ();
  const double w1 = 0.5, w2 = 1.0;
  spec.segments = {{10, Vec3::Zero()}, {5, w1 * up_body}, {10, Vec3::Zero()}, {3, -w2 * up_body}, {10, Vec3::Zero()}};
  const Recording r = synthesize(spec);
  const auto outs = run(r);
  auto settle = [](double w) {  // last t with w |1 - s(t)| >= threshold
    double last = 0;
    for (double t = 0; t < 10 * kRestTau; t += 1e-4)
      if (w * std::fabs(1 - butter_step(t, kRestTau)) >= kRestThGyr) last = t;
    return last;
  };
  struct Window {
    double from, to;  // rest expected from `from` to the last static sample at `to`
  };
  const Window expected[] = {
      {kRestMinT, 10.0}, {15.0 + settle(w1) + kRestMinT, 25.0}, {28.0 + settle(w2) + kRestMinT, 38.0}};
  const double slack = 2.0 / spec.rate_hz + 1e-9;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    const double t = tsec(r, i);
    const bool rest = outs[i].status & kStRest;
    bool must = false, may = false;
    for (const auto &w : expected) {
      must = must || (t >= w.from + slack && t < w.to + 0.5 / spec.rate_hz);
      may = may || (t >= w.from - slack && t < w.to + 0.5 / spec.rate_hz);
    }
    INFO("t = " << t << " s");
    if (must) CHECK(rest);
    if (!may) CHECK_FALSE(rest);
  }
}

// ---------------------------------------------------------------------------------------------------------
// Magnetic disturbances.

// A field accepted while moving (mag_new_first_time of motion above mag_new_min_gyr), then static; a
// magnet-like field (+(25, -10, 20) uT: norm 47 -> 35 uT, dip 61 -> 37 deg, horizontal direction 63 deg
// off) for 6 s. The current norm is low-passed (mag_current_tau): the disturbance is detected once
// s(t) |dn| >= mag_norm_th n_ref, i.e. after x* tau_current with s(x*) = mag_norm_th n_ref/|dn|, n_lat
// samples; until then each sample moves the heading by at most k |dpsi_field|. So the heading moves by at
// most n_lat k |dpsi_field| (0.42 deg here; the limit asked is 1 deg) while the field is rejected, and the
// rejection ends within mag_min_undisturbed_time (plus the same filter delay) after the magnet is gone.
// A disturbance longer than mag_max_rejection_time is then corrected at k/mag_rejection_factor: 20 s later
// the heading has moved at least (1 - exp(-20 s/(2 tau_mag))) of the way (checked: at least half of that).
TEST_CASE("vqf: rejects a magnetic disturbance and holds the heading", "[vqf][filter][mag]") {
  SyntheticSpec spec;
  spec.rate_hz = 100;
  spec.q0 = from_euler_zyx(0.7, 0.1, -0.2);
  spec.segments = {{2, Vec3::Zero()}, {10, Vec3(0.4, -0.6, 0.8)}, {80, Vec3::Zero()}, {100, Vec3::Zero()}};
  const Vec3 magnet(25, -10, 20);
  const double t_on = 30, t_off = 36, t_long = 100, t_long_off = 190;
  spec.mag_disturbance = [&](double t) {
    return ((t >= t_on && t < t_off) || (t >= t_long && t < t_long_off)) ? magnet : Vec3::Zero();
  };
  const Recording r = synthesize(spec);
  const auto outs = run(r);
  const double ts = 1.0 / spec.rate_hz, k = 1 - std::exp(-ts / kTauMag);
  const Vec3 m0 = spec.mag_world, m1 = spec.mag_world + magnet;
  const double dn = std::fabs(m1.norm() - m0.norm());
  const double dpsi = std::fabs(wrap_pi(std::atan2(m1.x(), m1.y()) - std::atan2(m0.x(), m0.y())));
  double x_star = 0;
  while (butter_step(x_star * 0.05, 0.05) < 0.1 * m0.norm() / dn) x_star += 1e-4;
  const double n_lat = std::ceil(x_star * 0.05 / ts) + 1;
  const double bound = n_lat * k * dpsi;
  auto index_at = [&](double t) { return static_cast<std::size_t>(std::llround(t * spec.rate_hz)); };

  // Accepted before the magnet comes (first field after mag_new_first_time of motion), not rejected at rest.
  for (std::size_t i = index_at(20); i < index_at(t_on); ++i) REQUIRE_FALSE((outs[i].status & ATT_ST_MAG_REJECTED));
  const double psi_on = heading_err(q_of(outs[index_at(t_on)]), r.truth[index_at(t_on)]);
  double moved = 0, t_clear = INFINITY;
  for (std::size_t i = index_at(t_on); i < index_at(t_off + 2); ++i) {
    moved = std::max(moved, std::fabs(heading_err(q_of(outs[i]), r.truth[i]) - psi_on));
    if (tsec(r, i) >= t_off && std::isinf(t_clear) && !(outs[i].status & ATT_ST_MAG_REJECTED)) t_clear = tsec(r, i);
  }
  CHECK((outs[index_at(t_on + n_lat * ts)].status & ATT_ST_MAG_REJECTED));
  for (std::size_t i = index_at(t_on + n_lat * ts); i < index_at(t_off); ++i)
    REQUIRE((outs[i].status & ATT_ST_MAG_REJECTED));
  INFO("heading moved " << moved / kRad << " deg (bound " << bound / kRad << " deg), rejection ended "
                        << t_clear - t_off << " s after the magnet");
  CHECK(moved <= bound);
  CHECK(moved < 1.0 * kRad);
  CHECK(t_clear - t_off <= 0.5 + n_lat * ts + 1e-9);

  // Long disturbance: held for mag_max_rejection_time, then corrected at half gain towards the magnet's
  // field direction.
  const double psi_long = heading_err(q_of(outs[index_at(t_long)]), r.truth[index_at(t_long)]);
  const double at_limit = heading_err(q_of(outs[index_at(t_long + 59)]), r.truth[index_at(t_long + 59)]);
  const double later = heading_err(q_of(outs[index_at(t_long + 80)]), r.truth[index_at(t_long + 80)]);
  INFO("long disturbance: heading moved " << (at_limit - psi_long) / kRad << " deg in 59 s, "
                                          << (later - at_limit) / kRad << " deg in the next 21 s");
  CHECK(std::fabs(at_limit - psi_long) <= bound);
  CHECK(std::fabs(later - at_limit) >= 0.5 * (1 - std::exp(-20.0 / (2 * kTauMag))) * dpsi);
}

// A permanent change to a different homogeneous field (norm x1.3, same direction, as in another room)
// while moving: it is a disturbance at first, and becomes the new reference once it has been homogeneous
// for mag_new_time of motion (here continuous, |w| = 1.08 rad/s > mag_new_min_gyr). The candidate timer
// restarts while the low-passed norm still moves by more than mag_norm_th, which it stops doing within
// 5 mag_current_tau. The heading, held by the gyro meanwhile, stays exact (noise-free data).
TEST_CASE("vqf: accepts a new homogeneous field after mag_new_time", "[vqf][filter][mag]") {
  SyntheticSpec spec;
  spec.rate_hz = 100;
  spec.q0 = from_euler_zyx(0.7, 0.1, -0.2);
  spec.segments = {{2, Vec3::Zero()}, {70, Vec3(0.4, -0.6, 0.8)}};
  const Vec3 mw = spec.mag_world;
  const double t_change = 30;
  spec.mag_disturbance = [mw, t_change](double t) { return t >= t_change ? Vec3(0.3 * mw) : Vec3::Zero(); };
  const Recording r = synthesize(spec);
  const auto outs = run(r);
  double t_rejected = INFINITY, t_accepted = INFINITY, worst_heading = 0;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    const double t = tsec(r, i);
    const bool rej = outs[i].status & ATT_ST_MAG_REJECTED;
    if (t >= t_change && rej && std::isinf(t_rejected)) t_rejected = t;
    if (t > t_rejected && !rej && std::isinf(t_accepted)) t_accepted = t;
    if (t > 10) worst_heading = std::max(worst_heading, std::fabs(heading_err(q_of(outs[i]), r.truth[i])));
  }
  INFO("rejected from " << t_rejected << " s, accepted at " << t_accepted << " s");
  CHECK(t_rejected - t_change <= 0.05);
  CHECK(t_accepted >= t_change + 20.0);
  CHECK(t_accepted <= t_change + 20.0 + 5 * 0.05);
  for (std::size_t i = static_cast<std::size_t>(std::llround(t_accepted * 100)); i < outs.size(); ++i)
    REQUIRE_FALSE((outs[i].status & ATT_ST_MAG_REJECTED));
  CHECK(worst_heading < 1e-3 * kRad);
}

// ---------------------------------------------------------------------------------------------------------
// Multi-rate.

// A tilted device yawing about the vertical at w = 0.5 rad/s, started 30 deg off in heading with the
// field reference given: the 6D part is exact (constant rate, constant accelerometer), so the heading error
// psi is the heading filter's alone, and after the start-up (t0 = 1 s) psi(t) = psi(t0) exp(-(t - t0)/tau_mag)
// at every magnetometer update, whatever the magnetometer's rate, if each update uses the magnetometer's own
// time step (k = 1 - exp(-dt_mag/tau_mag)). Four feeds of the same motion:
//   A  gyro+acc at 100 Hz, the magnetometer in every 5th sample (20 Hz);
//   B  the same resampled: the magnetometer in every sample, linearly interpolated between A's (the
//      interpolated direction is exact to O((w 50 ms)^3));
//   C  gyro+acc at 100 Hz, the magnetometer in its own samples 2.5 ms after A's;
//   D  every sensor alone: gyro-only at 200 Hz, acc-only at 100 Hz (+2.5 ms), mag-only at 20 Hz (+7.5 ms,
//      2.5 ms after a gyro sample).
// A mag-only sample is applied with the attitude of the last gyro sample, so C and D see the field turned by
// w dt_late: their heading error converges to off = w dt_late instead of 0. Checked: the inclination is the
// same in every feed (to rounding), psi follows off + (psi(t0) - off) exp(-(t - t0)/tau_mag) to 1e-7 rad, and
// A and B differ at most by their start-up difference (two magnetometer periods at gain 1/tau_mag, i.e.
// 2 (50 ms)/tau_mag psi0) decaying at the same rate.
TEST_CASE("vqf: multi-rate sensors, each with its own time step", "[vqf][filter][multirate]") {
  SyntheticSpec spec;
  spec.rate_hz = 400;  // the common grid: 2.5 ms
  const Quat q0 = from_euler_zyx(0.3, 0.25, -0.2);
  spec.q0 = q0;
  const double w = 0.5;
  spec.segments = {{40, q0.conjugate() * Vec3(0, 0, w)}};
  const Recording hi = synthesize(spec);
  Recording A, B, C, D;
  auto add = [&](Recording &x, std::size_t k, uint32_t valid, const Vec3 *mag = nullptr) {
    att_sample s = hi.samples[k];
    s.valid = valid;
    if (mag) s.mag = to_att(*mag);
    x.samples.push_back(s);
    x.truth.push_back(hi.truth[k]);
  };
  const uint32_t ga = ATT_S_GYRO | ATT_S_ACCEL;
  for (std::size_t k = 0; k + 20 < hi.size(); ++k) {
    if (k % 4 == 0) {
      add(A, k, ga | (k % 20 == 0 ? uint32_t{ATT_S_MAG} : 0u));
      const std::size_t k0 = k / 20 * 20;
      const double u = static_cast<double>(k - k0) / 20.0;
      const Vec3 m = (1 - u) * to_vec(hi.samples[k0].mag) + u * to_vec(hi.samples[k0 + 20].mag);
      add(B, k, ga | ATT_S_MAG, &m);
      add(C, k, ga);
    }
    if (k % 20 == 1) add(C, k, ATT_S_MAG);
    if (k % 2 == 0) add(D, k, ATT_S_GYRO);
    if (k % 4 == 1) add(D, k, ATT_S_ACCEL);
    if (k % 20 == 3) add(D, k, ATT_S_MAG);
  }
  for (Recording *x : {&A, &B, &C, &D}) x->score_mask.assign(x->samples.size(), 1);
  att_init_info init = init_with_attitude(rot_z(30 * kRad) * hi.truth[0]);
  init.valid |= ATT_I_MAG_REF;
  init.mag_ref = to_att(spec.mag_world);
  const double psi0 = 30 * kRad, t0 = 1.0;

  struct Feed {
    const Recording *r;
    double late;  // s: the magnetometer sample's delay after the gyro sample whose attitude it uses
    const char *name;
  };
  const Feed feeds[] = {{&A, 0.0, "A"}, {&B, 0.0, "B"}, {&C, 0.0025, "C"}, {&D, 0.0025, "D"}};
  // Per feed: at each 20 Hz magnetometer time t_j (of A) the heading error right after its update, and the
  // estimated up direction at each 100 Hz sample.
  std::vector<std::vector<double>> psi(4), up(4);
  std::vector<std::vector<Vec3>> ups(4);
  for (int f = 0; f < 4; ++f) {
    const Recording &r = *feeds[f].r;
    const auto outs = run(r, {}, &init);
    for (std::size_t i = 0; i < outs.size(); ++i) {
      const int64_t t = r.samples[i].t_ns;
      if (t % 10000000 == 0 && (r.samples[i].valid & ATT_S_GYRO))
        ups[f].push_back(q_of(outs[i]).conjugate() * Vec3::UnitZ());
      // A, B: the sample at t_j itself; C, D: the first gyro sample after their magnetometer sample.
      const int64_t phase = t % 50000000;
      const bool pick = feeds[f].late == 0.0 ? (phase == 0 && (r.samples[i].valid & ATT_S_MAG))
                                             : (phase == 10000000 && (r.samples[i].valid & ATT_S_GYRO));
      if (pick) psi[f].push_back(heading_err(q_of(outs[i]), r.truth[i]));
    }
  }
  for (int f = 1; f < 4; ++f) {
    REQUIRE(ups[f].size() == ups[0].size());
    double worst = 0;
    for (std::size_t i = 0; i < ups[0].size(); ++i)
      worst = std::max(worst, std::atan2(ups[f][i].cross(ups[0][i]).norm(), ups[f][i].dot(ups[0][i])));
    INFO("feed " << feeds[f].name << ": largest inclination difference to A " << worst << " rad");
    CHECK(worst < 1e-12);
  }
  const std::size_t j0 = static_cast<std::size_t>(t0 * 20);
  for (int f = 0; f < 4; ++f) {
    const double off = w * feeds[f].late;
    double worst = 0;
    for (std::size_t j = j0; j < psi[f].size(); ++j) {
      const double pred = off + (psi[f][j0] - off) * std::exp(-static_cast<double>(j - j0) * 0.05 / kTauMag);
      worst = std::max(worst, std::fabs(psi[f][j] - pred));
    }
    INFO("feed " << feeds[f].name << ": largest deviation from the exponential decay " << worst << " rad, final "
                 << psi[f].back() / kRad << " deg (offset " << off / kRad << " deg)");
    CHECK(worst < 1e-7);
  }
  REQUIRE(psi[0].size() == psi[1].size());
  const double start_diff = 2 * 0.05 / kTauMag * psi0;
  double worst_ab = 0;
  for (std::size_t j = j0; j < psi[0].size(); ++j)
    worst_ab =
        std::max(worst_ab, std::fabs(psi[0][j] - psi[1][j]) / std::exp(-static_cast<double>(j - j0) * 0.05 / kTauMag));
  INFO("A vs B (resampled), scaled back to t0: " << worst_ab / kRad << " deg (bound " << start_diff / kRad << ")");
  CHECK(worst_ab <= start_diff);
}

// ---------------------------------------------------------------------------------------------------------
// Interface.

TEST_CASE("vqf: parameters are the paper's defaults in SI units", "[vqf][filter]") {
  FilterInstance f = make_filter("vqf");
  const std::map<std::string, std::pair<double, std::string>> expected = {
      {"tau_acc", {3.0, "s"}},
      {"tau_mag", {9.0, "s"}},
      {"bias_sigma_init", {0.5 * kRad, "rad/s"}},
      {"bias_forgetting_time", {100.0, "s"}},
      {"bias_clip", {2.0 * kRad, "rad/s"}},
      {"bias_sigma_motion", {0.1 * kRad, "rad/s"}},
      {"bias_vertical_forgetting_factor", {1e-4, ""}},
      {"bias_sigma_rest", {0.03 * kRad, "rad/s"}},
      {"rest_min_t", {1.5, "s"}},
      {"rest_filter_tau", {0.5, "s"}},
      {"rest_th_gyr", {2.0 * kRad, "rad/s"}},
      {"rest_th_acc", {0.5, "m/s^2"}},
      {"mag_current_tau", {0.05, "s"}},
      {"mag_ref_tau", {20.0, "s"}},
      {"mag_norm_th", {0.1, ""}},
      {"mag_dip_th", {10.0 * kRad, "rad"}},
      {"mag_new_time", {20.0, "s"}},
      {"mag_new_first_time", {5.0, "s"}},
      {"mag_new_min_gyr", {20.0 * kRad, "rad/s"}},
      {"mag_min_undisturbed_time", {0.5, "s"}},
      {"mag_max_rejection_time", {60.0, "s"}},
      {"mag_rejection_factor", {2.0, ""}},
      {"motion_bias_estimation", {1.0, ""}},
      {"rest_bias_estimation", {1.0, ""}},
      {"mag_disturbance_rejection", {1.0, ""}}};
  CHECK(f.desc().param_count == expected.size());
  for (const auto &[key, v] : expected) {
    INFO(key);
    const att_param_desc *d = f.param(key);
    REQUIRE(d != nullptr);
    CHECK(d->default_value[0] == Approx(v.first).epsilon(1e-12));
    CHECK(std::string(d->unit) == v.second);
  }
  const uint64_t caps = f.desc().capabilities;
  CHECK((caps & ATT_CAP_REALTIME_SAFE));
  CHECK((caps & ATT_CAP_OUT_GYRO_BIAS));
}

// Saving mid-run and restoring replays bitwise (the State is trivially copyable and holds every sensor's
// clock), and NED output is the ENU output rotated by the fixed ENU->NED quaternion.
TEST_CASE("vqf: state save/restore replays bitwise, and NED is ENU rotated", "[vqf][filter]") {
  SyntheticSpec spec;
  spec.rate_hz = 100;
  spec.q0 = from_euler_zyx(0.5, -0.2, 0.1);
  spec.segments = {{3, Vec3::Zero()}, {10, Vec3(0.4, 0.5, -0.6)}};
  spec.gyro_noise = 0.01;
  spec.mag_noise = 0.5;
  const Recording r = synthesize(spec);
  FilterInstance f = make_filter("vqf");
  f.initialize();
  att_output o = make_output();
  for (std::size_t i = 0; i < 600; ++i) REQUIRE(f.update(r.samples[i], o) >= 0);
  const auto *ext = static_cast<const att_ext_state *>(f.raw()->get_extension(f.raw(), ATT_EXT_STATE));
  REQUIRE(ext != nullptr);
  std::vector<unsigned char> blob(ext->state_size(f.raw()));
  uint64_t written = 0;
  REQUIRE(ext->save(f.raw(), blob.data(), blob.size(), &written) == ATT_OK);
  std::vector<att_output> first;
  for (std::size_t i = 600; i < r.size(); ++i) {
    REQUIRE(f.update(r.samples[i], o) >= 0);
    first.push_back(o);
  }
  REQUIRE(ext->load(f.raw(), blob.data(), blob.size()) == ATT_OK);
  for (std::size_t i = 600; i < r.size(); ++i) {
    REQUIRE(f.update(r.samples[i], o) >= 0);
    REQUIRE(std::memcmp(&o.q, &first[i - 600].q, sizeof o.q) == 0);
    REQUIRE(std::memcmp(&o.gyro_bias, &first[i - 600].gyro_bias, sizeof o.gyro_bias) == 0);
  }

  const auto enu = run(r);
  FilterInstance ned = make_filter("vqf", {}, ATT_FRAME_NED);
  std::vector<att_output> outs_ned;
  run_filter(ned, r, nullptr, &outs_ned);
  const Quat q_ned_from_enu(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
  double worst = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Quat a = q_of(outs_ned[i]), b = q_ned_from_enu * q_of(enu[i]);
    worst = std::max(worst, std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm()));
  }
  CHECK(worst < 1e-12);
}

// Whatever arrives, the output stays finite and unit; gyro-only samples before any accelerometer give no
// attitude (uninitialised), as does nothing usable.
TEST_CASE("vqf: stays finite on hostile input and reports skipped sensors", "[vqf][filter]") {
  FilterInstance f = make_filter("vqf");
  f.initialize();
  att_output o = make_output();
  att_sample s = make_sample(0);
  s.valid = ATT_S_GYRO;
  s.gyro = {0.1, 0.2, 0.3};
  REQUIRE(f.update(s, o) >= 0);
  CHECK((o.status & ATT_ST_UNINITIALIZED));
  CHECK_FALSE((o.valid & ATT_O_ATTITUDE));
  const double big = 1e300, nan = std::nan("");
  const att_vec3 bad[] = {{nan, 0, 0},    {big, big, big},        {0, 0, 0},
                          {1e-300, 0, 0}, {1e150, -1e150, 3e149}, {0, 0, 9.81}};
  int64_t t = 0;
  for (const auto &g : bad)
    for (const auto &a : bad)
      for (const auto &m : bad) {
        att_sample x = make_sample(t += 10000000);
        x.valid = ATT_S_GYRO | ATT_S_ACCEL | ATT_S_MAG;
        x.gyro = g;
        x.accel = a;
        x.mag = m;
        REQUIRE(f.update(x, o) >= 0);
        if (o.valid & ATT_O_ATTITUDE) REQUIRE(is_unit(to_quat(o.q), 1e-9));
        REQUIRE(std::isfinite(o.gyro_bias.x));
      }
  CHECK((o.valid & ATT_O_ATTITUDE));
}
