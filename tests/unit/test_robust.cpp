// The robust MEKF (plugins/robust) through the ABI on synthetic data with exactly known attitude.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <attitude/core/synthetic.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "../../plugins/robust/mag_latency.hpp"
#include "support.hpp"

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;

Quat axis_angle(double deg, const Vec3 &axis) {
  return Quat(Eigen::AngleAxisd(deg * kPi / 180.0, axis.normalized()));
}

Mat3 cov_of(const att_output &o) {
  Mat3 c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c(i, j) = o.cov[3 * i + j];
  return c;
}

double inclination_deg(const Quat &est, const Quat &truth) {
  return broad_error(est, truth).inclination * kDeg;
}
double heading_deg(const Quat &est, const Quat &truth) {
  return broad_error(est, truth).heading * kDeg;
}

Recording static_recording(double duration_s, double gyro_noise = 0, double acc_noise = 0, double mag_noise = 0) {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
  spec.duration_s = duration_s;
  spec.gyro_noise = gyro_noise;
  spec.accel_noise = acc_noise;
  spec.mag_noise = mag_noise;
  return synthesize(spec);
}

}  // namespace

// Tilt convergence from a 20° wrong start (6-axis, no low-pass, no process noise on a static noise-free
// device): the tilt axis is then a scalar Kalman filter with prior P₀ = σ₀² and measurement noise r per
// sample, whose error after n updates is exactly θ₀ r / (r + n P₀) (information adds up: 1/Pₙ = 1/P₀ + n/r,
// and the error is Pₙ/P₀ θ₀ because the residual is exact). r = (σ_a/g)² with σ_a = acc_noise (the
// inflation term is exp(0) = 1 at |a| = g). Asserted at 1, 5 and 20 s to 2% of the prediction (the
// tilt-bias coupling of a static device is second order) and the defaults (low-pass, inflation, 9-axis)
// reach below 0.5° within 30 s.
TEST_CASE("robust: tilt converges from a 20 degree error as the scalar Kalman recursion says", "[robust][filter]") {
  const Recording r = static_recording(30);
  const Quat q_wrong = axis_angle(20, Vec3::UnitX()) * r.truth[0];
  const att_init_info init = init_with_attitude(q_wrong);
  const double sa = 3.0, s0 = 0.1;
  FilterInstance f = make_filter("robust", {{"mode", 1.0},
                                            {"acc_lowpass", 0.0},
                                            {"gyro_noise", 1e-7},
                                            {"gyro_bias_rw", 0.0},
                                            {"init_bias_sigma", 1e-9},
                                            {"zaru_noise", 0.0},
                                            {"acc_noise", sa},
                                            {"init_attitude_sigma", s0},
                                            {"lost_sigma", 0.0}});
  const auto est = run_filter(f, r, &init);
  const double rr = (sa / kG) * (sa / kG), p0 = s0 * s0;
  for (double t : {1.0, 5.0, 20.0}) {
    const auto k = static_cast<std::size_t>(t * 100);
    const double predicted = 20.0 * rr / (rr + static_cast<double>(k) * p0);
    INFO("t = " << t << " s: error " << inclination_deg(est[k], r.truth[k]) << " deg, predicted " << predicted);
    CHECK(inclination_deg(est[k], r.truth[k]) == Approx(predicted).epsilon(0.02));
  }
  FilterInstance d = make_filter("robust");
  const auto ed = run_filter(d, r, &init);
  CHECK(angle_deg(ed.back(), r.truth.back()) < 0.5);
}

// A constant gyro bias of 0.05 rad/s on a static noisy device (no rest is detected: |w| exceeds rest_rate):
// the tilt residual observes the two horizontal components, the heading residual the body-up one. After
// 60 s the estimate is within 10% of |b| and the attitude within 1°.
TEST_CASE("robust recovers a constant gyro bias", "[robust][filter][bias]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.2, 0.1, 0.3);
  spec.gyro_bias = 0.05 * Vec3(1, -1, 1).normalized();
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  spec.duration_s = 90;
  const Recording r = synthesize(spec);
  FilterInstance f = make_filter("robust", {{"init_bias_sigma", 0.1}});
  std::vector<att_output> outs;
  const auto est = run_filter(f, r, nullptr, &outs);
  const Vec3 b = to_vec(outs.back().gyro_bias);
  INFO("final bias " << b.transpose() << ", true " << spec.gyro_bias.transpose());
  CHECK((b - spec.gyro_bias).norm() < 0.1 * spec.gyro_bias.norm());
  CHECK(angle_deg(est.back(), r.truth.back()) < 1.0);
}

// Bias learnt in motion, and not from the tilt update above tilt_bias_max_rate: a 6-axis device (no heading
// update) turning at 1.5 rad/s about its x axis for 80 s with a 0.02 rad/s bias on y, which the tilt error
// reveals as the turn carries it round (acc_noise 0.5 m/s², no low-pass: a clean tilt measurement). Above
// tilt_bias_max_rate (1 rad/s, the default) no update may touch the bias: its output stays exactly the initial
// zero. With the limit off the tilt update learns it (to 20 %; measured 9 %); with the limit at 2 rad/s, above
// the rate, the outputs are bitwise those of the limit off.
TEST_CASE("robust: the tilt update learns the bias in motion only below tilt_bias_max_rate", "[robust][filter][bias]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.2, 0.1, 0.3);
  spec.segments = {{80.0, Vec3(1.5, 0.0, 0.0)}};
  spec.gyro_bias = Vec3(0.0, 0.02, 0.0);
  spec.gyro_noise = 0.002;
  spec.accel_noise = 0.05;
  const Recording r = synthesize(spec);
  auto run_with = [&](double limit) {
    FilterInstance f =
        make_filter("robust", {{"mode", 1.0}, {"acc_noise", 0.5}, {"acc_lowpass", 0.0}, {"tilt_bias_max_rate", limit}});
    std::vector<att_output> outs;
    run_filter(f, r, nullptr, &outs);
    return outs;
  };
  const auto frozen = run_with(1.0), off = run_with(0.0), above = run_with(2.0);
  REQUIRE(frozen.size() == r.size());
  std::size_t moved = 0;
  for (const att_output &o : frozen) moved += o.gyro_bias.x != 0.0 || o.gyro_bias.y != 0.0 || o.gyro_bias.z != 0.0;
  CHECK(moved == 0);
  const Vec3 b = to_vec(off.back().gyro_bias);
  INFO("bias learnt with the limit off " << b.transpose() << ", true " << spec.gyro_bias.transpose());
  CHECK((b - spec.gyro_bias).norm() < 0.2 * spec.gyro_bias.norm());
  REQUIRE(above.size() == off.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < off.size(); ++k)
    differ += off[k].q.w != above[k].q.w || off[k].q.x != above[k].q.x || off[k].q.y != above[k].q.y ||
              off[k].q.z != above[k].q.z || off[k].gyro_bias.y != above[k].gyro_bias.y;
  CHECK(differ == 0);
}

// Readings held across a gap (held_after): a noisy device at rest turns 90° about the vertical (1.5708 rad/s
// for 1 s, from 5 to 6 s) while the input holds every sensor's reading of 4.5 s until 6.5 s and flags them
// held (ATT_S_*_HELD), as the host's resampler does across a recording gap. (1) Exactly the samples held for
// held_after = 0.2 s or more (4.7-6.5 s) are flagged accelerometer- and magnetometer-rejected, and none
// before. (1b) The same repeated readings without the flags are measurements: the outputs are bitwise those of
// held_after 0 (a reading that repeats is not taken as held on its own). (2) Without the
// feature the held gyro shows no turn and the held heading measurements say "no turn" too: the heading is
// still more than 45° off 1 s after the gap (the clipped magnetometer corrects at a bounded rate). With it,
// the attitude covariance grows by held_gyro_noise² × 1.8 s = 7.2 rad², against a heading noise variance of
// (mag_noise / |m_h|)² = (20 / 22.8)² = 0.77 rad²: the first real magnetometer sample removes about
// 7.2 / (7.2 + 0.77) = 90% of the turn, the rest goes at the filter's usual heading rate: within 15° 1 s after
// the gap (measured 10.9°; 84.8° without).
TEST_CASE("robust: a held gyro widens the attitude, held accelerometer and magnetometer readings are skipped",
          "[robust][filter][held]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.3, 0.1, -0.1);
  spec.segments = {{5.0, Vec3::Zero()}, {1.0, Vec3(0, 0, 1.5708)}, {10.0, Vec3::Zero()}};
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  Recording r = synthesize(spec);
  const std::size_t k0 = 450, k1 = 650;  // the held samples: k0 + 1 .. k1 repeat sample k0
  for (std::size_t k = k0 + 1; k <= k1; ++k) {
    r.samples[k].gyro = r.samples[k0].gyro;
    r.samples[k].accel = r.samples[k0].accel;
    r.samples[k].mag = r.samples[k0].mag;
  }
  const Recording unflagged = r;
  for (std::size_t k = k0 + 1; k <= k1; ++k) r.samples[k].valid |= ATT_S_GYRO_HELD | ATT_S_ACCEL_HELD | ATT_S_MAG_HELD;
  const att_init_info init = init_with_attitude(r.truth[0]);
  FilterInstance on = make_filter("robust"), off = make_filter("robust", {{"held_after", 0.0}});
  FilterInstance plain = make_filter("robust");
  std::vector<att_output> outs;
  const auto e_on = run_filter(on, r, &init, &outs);
  const auto e_off = run_filter(off, r, &init);
  const auto e_plain = run_filter(plain, unflagged, &init);
  REQUIRE(e_plain.size() == e_off.size());
  for (std::size_t k = 0; k < e_off.size(); ++k) {
    INFO("sample " << k);
    REQUIRE(std::memcmp(e_plain[k].coeffs().data(), e_off[k].coeffs().data(), 4 * sizeof(double)) == 0);
  }
  const uint32_t both = ATT_ST_ACCEL_REJECTED | ATT_ST_MAG_REJECTED;
  for (std::size_t k = 1; k < r.size(); ++k) {
    INFO("sample " << k);
    const bool held = k >= k0 + 20 && k <= k1;
    if (held) CHECK((outs[k].status & both) == both);
    if (k < k0 + 20) CHECK((outs[k].status & both) == 0);
  }
  const std::size_t after = k1 + 100;
  INFO("heading error 1 s after the gap: on " << heading_deg(e_on[after], r.truth[after]) << " deg, off "
                                              << heading_deg(e_off[after], r.truth[after]) << " deg");
  CHECK(heading_deg(e_off[after], r.truth[after]) > 45.0);
  CHECK(heading_deg(e_on[after], r.truth[after]) < 15.0);
}

// A 20 uT field step towards east inside every gate (10-30 s) on a static device. (a) The magnetometer moves
// the heading only: pitch and roll within 0.05° of the undisturbed run. (b) Without the norm inflation (so
// that the innovations are large against their σ), the clipped heading update moves the heading less than
// the unclipped one, and never by more than the disturbance's own heading change, atan(20 / 22.78) = 41.3°.
// (c) With the disturbance gate (the step takes |m| from 47.06 to 51.13 uT and the dip from 61.0° to 53.6°:
// mag_norm_tol 2 uT, mag_dip_tol 0.05 rad), a confirmation delay and no acceptance of a new field
// (mag_new_time 0), the step is rejected and the heading stays within 1° of the undisturbed run. (d) With
// the default acceptance of a steady new field after mag_new_time = 5 s, the 20 s step becomes the
// reference: the heading follows it by more than half of its heading change.
TEST_CASE("robust: a magnetic disturbance moves only the heading, bounded by the clip, rejected by the gate",
          "[robust][filter][disturbance]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-1.0, 0.2, -0.1);
  spec.duration_s = 40;
  spec.gyro_noise = 0.002;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.3;
  const Recording clean = synthesize(spec);
  spec.mag_disturbance = [](double t) { return (t >= 10 && t < 30) ? Vec3(20, 0, 0) : Vec3::Zero(); };
  const Recording dist = synthesize(spec);
  auto worst = [&](const std::map<std::string, double> &p, double &dyaw, double &dtilt) {
    FilterInstance a = make_filter("robust", p), b = make_filter("robust", p);
    const auto ec = run_filter(a, clean), ed = run_filter(b, dist);
    dyaw = dtilt = 0;
    for (std::size_t k = 0; k < ec.size(); ++k) {
      const Euler x = euler_zyx(ec[k]), y = euler_zyx(ed[k]);
      dtilt = std::max({dtilt, std::fabs(x.pitch - y.pitch) * kDeg, std::fabs(wrap_pi(x.roll - y.roll)) * kDeg});
      dyaw = std::max(dyaw, std::fabs(wrap_pi(x.yaw - y.yaw)) * kDeg);
    }
  };
  double yaw_clip, tilt_clip, yaw_free, tilt_free, yaw_gate, tilt_gate;
  worst({{"mag_inflation", 0.0}}, yaw_clip, tilt_clip);
  worst({{"mag_inflation", 0.0}, {"mag_clip", 0.0}}, yaw_free, tilt_free);
  worst({{"mag_norm_tol", 2.0}, {"mag_dip_tol", 0.05}, {"mag_confirm", 0.5}, {"mag_new_time", 0.0}}, yaw_gate,
        tilt_gate);
  double yaw_new, tilt_new;
  worst({{"mag_norm_tol", 2.0}, {"mag_dip_tol", 0.05}, {"mag_inflation", 0.0}}, yaw_new, tilt_new);
  INFO("heading moved: clipped " << yaw_clip << ", unclipped " << yaw_free << ", gated " << yaw_gate
                                 << " deg; tilt moved " << tilt_clip << " / " << tilt_free << " / " << tilt_gate);
  CHECK(tilt_clip < 0.05);
  CHECK(tilt_free < 0.05);
  CHECK(tilt_gate < 0.05);
  CHECK(yaw_clip < yaw_free);
  CHECK(yaw_free < std::atan(20.0 / 22.78236) * kDeg + 0.5);
  CHECK(yaw_gate < 1.0);
  INFO("new field accepted: heading moved " << yaw_new << " deg");
  CHECK(yaw_new > 0.5 * std::atan(20.0 / 22.78236) * kDeg);
  CHECK(tilt_new < 0.05);
}

// mag_reject_noise: while the field is not used, the heading variance grows as a random walk. A static noisy
// device whose field is disturbed far outside the norm gate from 10 to 20 s (60 uT added; mag_new_time 0, so
// that it is never taken as a new field): before 10 s the runs with and without it are bitwise the same; at
// 19.5 s the output's heading variance (world up, cov[8]) exceeds the run without it by mag_reject_noise² × 9.5 s
// (to 2%: on a static device the tilt updates barely couple into the heading); and the rejected samples are
// flagged in both.
TEST_CASE("robust: the heading variance grows by mag_reject_noise while the field is rejected",
          "[robust][filter][disturbance]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.7, -0.1, 0.2);
  spec.duration_s = 30;
  spec.gyro_noise = 0.002;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.3;
  spec.mag_disturbance = [](double t) { return (t >= 10 && t < 20) ? Vec3(60, 0, 0) : Vec3::Zero(); };
  const Recording r = synthesize(spec);
  const double q = 0.03;
  for (const double every : {0.0, 0.02}) {  // every sample, and the default update_every
    INFO("update_every " << every);
    FilterInstance on = make_filter("robust", {{"mag_new_time", 0.0}, {"mag_reject_noise", q}, {"update_every", every}});
    FilterInstance off = make_filter("robust", {{"mag_new_time", 0.0}, {"mag_reject_noise", 0.0}, {"update_every", every}});
    std::vector<att_output> o_on, o_off;
    run_filter(on, r, nullptr, &o_on);
    run_filter(off, r, nullptr, &o_off);
    REQUIRE(o_on.size() == r.size());
    const std::size_t k10 = 1000, k195 = 1950;
    for (std::size_t k = 0; k < k10; ++k) {
      INFO("sample " << k);
      REQUIRE(std::memcmp(o_on[k].cov, o_off[k].cov, sizeof o_on[k].cov) == 0);
    }
    std::size_t rejected = 0;
    for (std::size_t k = k10 + 1; k <= k195; ++k) {
      const bool on_rejected = (o_on[k].status & ATT_ST_MAG_REJECTED) != 0;
      REQUIRE(on_rejected == ((o_off[k].status & ATT_ST_MAG_REJECTED) != 0));
      rejected += on_rejected ? 1 : 0;
    }
    // Every sample is rejected at update_every 0; at 0.02 s the updates that run (one in two at 100 Hz).
    CHECK(rejected == (every > 0.0 ? 475u : 950u));
    // The variance grown over the rejected updates' durations: 9.5 s (at 0.02 s to within one interval).
    const double grown = o_on[k195].cov[8] - o_off[k195].cov[8], expected = q * q * 9.5;
    INFO("heading variance grown by " << grown << " rad^2, expected " << expected);
    CHECK(grown == Approx(expected).epsilon(0.02));
  }
}

// External acceleration: a horizontal 3 m/s² oscillation at 1 Hz (walking-like). The world-frame low-pass
// averages it out, so the tilt error stays below the raw accelerometer's tilt deviation atan(3/g) = 17°
// divided by 10.
TEST_CASE("robust: periodic external acceleration barely tilts the estimate", "[robust][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.3, 0.1, -0.2);
  spec.duration_s = 60;
  spec.gyro_noise = 0.002;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.3;
  spec.external_accel = [](double t) { return Vec3(3.0 * std::sin(2 * kPi * t), 0, 0); };
  const Recording r = synthesize(spec);
  FilterInstance f = make_filter("robust");
  const auto est = run_filter(f, r);
  double worst = 0;
  for (std::size_t k = 500; k < est.size(); ++k) worst = std::max(worst, inclination_deg(est[k], r.truth[k]));
  INFO("largest inclination error after 5 s " << worst << " deg");
  CHECK(worst < std::atan(3.0 / kG) * kDeg / 10.0);
}

// Saving mid-run (with heading measurements pending in the confirmation bins and a propagation history) and
// restoring replays bitwise.
TEST_CASE("robust: state save/restore replays bitwise", "[robust][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.5, -0.2, 0.1);
  spec.segments = {{3, Vec3::Zero()}, {10, Vec3(0.4, 0.5, -0.6)}};
  spec.gyro_noise = 0.01;
  spec.mag_noise = 0.5;
  const Recording r = synthesize(spec);
  FilterInstance f = make_filter("robust", {{"mag_confirm", 0.5}, {"mag_delay", 0.02}, {"mag_norm_tol", 10.0}});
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
    REQUIRE(std::memcmp(o.cov, first[i - 600].cov, sizeof o.cov) == 0);
  }
}

// Garbage of every kind: the output stays a finite unit quaternion with a finite SPD covariance, and the
// filter ends within 1° of the truth.
TEST_CASE("robust keeps a finite unit state on hostile input", "[robust][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.7, 0.2, -0.3);
  spec.duration_s = 40;
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  Recording r = synthesize(spec);
  const double nan = std::nan(""), inf = INFINITY;
  auto &s = r.samples;
  s[200].gyro = {nan, 0, 0};
  s[210].accel = {0, nan, 9.8};
  s[220].mag = {0, 0, 0};
  s[230].accel = {s[230].accel.x * 1e150, s[230].accel.y * 1e150, s[230].accel.z * 1e150};
  s[240].accel = {1e300, -1e300, 1e300};
  s[250].gyro = {1e300, 1e300, -1e300};
  s[262].gyro = {40, 0, 0};
  s[265].mag = {500, 0, 0};
  s[270].valid = 0;
  s[500].mag = {inf, 0, 0}, s[500].accel = {-nan, 0, 0}, s[500].gyro = {0, -inf, 0};
  s[510].accel = {0, 0, 0}, s[510].mag = {1e-320, 0, 0};
  for (std::size_t k = 520; k < 560; ++k) s[k].mag = {1e4 * static_cast<double>(k % 3), -3e3, 7e2};
  for (std::size_t k = 600; k < s.size(); ++k) s[k].t_ns += 1000000000000LL;  // a 1000 s gap
  for (const auto &params :
       {std::map<std::string, double>{},
        std::map<std::string, double>{
            {"mag_confirm", 1.0}, {"mag_norm_tol", 5.0}, {"mag_new_time", 1.0}, {"mag_delay", 0.05}}}) {
    FilterInstance f = make_filter("robust", params);
    f.initialize();
    for (std::size_t k = 0; k < r.size(); ++k) {
      att_output o = make_output();
      f.update(r.samples[k], o);
      INFO("sample " << k);
      REQUIRE((o.valid & ATT_O_ATTITUDE));
      REQUIRE(is_unit(to_quat(o.q), 1e-9));
      REQUIRE(std::isfinite(to_vec(o.gyro_bias).norm()));
      const Mat3 C = cov_of(o);
      REQUIRE(C.allFinite());
      CHECK(Eigen::SelfAdjointEigenSolver<Mat3>(C).eigenvalues().minCoeff() > 0.0);
      if (k + 1 == r.size()) CHECK(angle_deg(to_quat(o.q), r.truth[k]) < 1.0);
    }
  }
}

// 6-axis mode never reads the magnetometer: a recording with a wildly disturbed field gives bitwise the
// same output as the clean one, and its heading then only drifts with the gyro (heading_deg stays near its
// initial value from the start attitude given).
TEST_CASE("robust in 6-axis mode ignores the magnetometer", "[robust][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.1, 0.2);
  spec.duration_s = 20;
  spec.gyro_noise = 0.002;
  const Recording clean = synthesize(spec);
  spec.mag_disturbance = [](double t) { return Vec3(30 * std::sin(t), 50, -20 * std::cos(3 * t)); };
  const Recording dist = synthesize(spec);
  const att_init_info init = init_with_attitude(clean.truth[0]);
  FilterInstance a = make_filter("robust", {{"mode", 1.0}}), b = make_filter("robust", {{"mode", 1.0}});
  const auto ea = run_filter(a, clean, &init), eb = run_filter(b, dist, &init);
  for (std::size_t k = 0; k < ea.size(); ++k) REQUIRE(ea[k].coeffs() == eb[k].coeffs());
  CHECK(heading_deg(ea.back(), clean.truth.back()) < 1.0);
}

// gyro_delay: the output is the state extrapolated by the gyro's latency with the last rate, and the state is
// untouched by it. A noise-free device turns at 1 rad/s about z, then 0.8 rad/s about x, while its gyro
// stream is delayed by d = 20 ms (two samples at 100 Hz); 6-axis with the accelerometer all but ignored, so
// that the state is the gyro's integral. (1) The output with gyro_delay = d is the one with 0 rotated by
// |ω| d exactly (1e-9 rad): same state, pure extrapolation. (2) The delayed gyro leaves the plain output
// |ω| d (0.9-1.15°) behind the truth; gyro_delay = d removes that lag (mean error in the turns below a tenth
// of it).
TEST_CASE("robust: gyro_delay extrapolates the output by the gyro latency", "[robust][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.1, -0.1);
  spec.segments = {{2.0, Vec3::Zero()}, {6.0, Vec3(0, 0, 1.0)}, {6.0, Vec3(0.8, 0, 0)}, {2.0, Vec3::Zero()}};
  Recording r = synthesize(spec);
  const std::size_t lag = 2;  // samples: 20 ms
  for (std::size_t k = r.size() - 1; k >= lag; --k) r.samples[k].gyro = r.samples[k - lag].gyro;
  const att_init_info init = init_with_attitude(r.truth[0]);
  const double d = 0.02;
  // The bias frozen in the turns (above bias_max_rate 0.2 rad/s): the rate extrapolated is then the true one.
  const std::map<std::string, double> gyro_only = {
      {"mode", 1.0}, {"acc_noise", 100.0}, {"zaru_noise", 0.0}, {"bias_max_rate", 0.2}};
  auto with_delay = [&](double v) {
    auto p = gyro_only;
    p["gyro_delay"] = v;
    return p;
  };
  FilterInstance f0 = make_filter("robust", with_delay(0.0));
  FilterInstance fd = make_filter("robust", with_delay(d));
  const auto e0 = run_filter(f0, r, &init);
  const auto ed = run_filter(fd, r, &init);
  double worst_identity = 0, err0 = 0, errd = 0;
  int n = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double t = static_cast<double>(k) / spec.rate_hz;
    const bool turning_z = t > 3.0 && t<8.0, turning_x = t> 9.0 && t < 14.0;
    if (!turning_z && !turning_x) continue;
    const double w = turning_z ? 1.0 : 0.8;
    worst_identity = std::max(worst_identity, std::fabs(angle_deg(ed[k], e0[k]) / kDeg - w * d));
    err0 += angle_deg(e0[k], r.truth[k]);
    errd += angle_deg(ed[k], r.truth[k]);
    ++n;
  }
  err0 /= n;
  errd /= n;
  INFO("mean error in the turns: gyro_delay 0: " << err0 << " deg, gyro_delay 20 ms: " << errd << " deg");
  CHECK(worst_identity < 1e-9);
  CHECK(err0 > 0.8 * 0.02 * kDeg);
  CHECK(errd < err0 / 10.0);
}

// The magnetometer latency estimator (plugins/robust/mag_latency.hpp) on a synthetic rotation: a 100 Hz gyro
// (each sample the true rate at the middle of the step it propagates, the filter's clock) and a magnetometer
// that sees the body-frame field of a constant world field d seconds late, with 0.3 uT of noise. The
// kinematics dm/dt = -w x m hold only at the true d: the estimate settles within 2.5 ms of d = 30 ms and of
// d = 0 (the grid is 5 ms; the parabolic interpolation gives the rest).
namespace {

Vec3 latency_test_rate(double t) {
  return {1.5 * std::sin(2.0 * kPi * 0.7 * t), 1.2 * std::cos(2.0 * kPi * 0.45 * t + 0.4),
          2.0 * std::sin(2.0 * kPi * 0.3 * t + 1.1)};
}

double estimate_latency(double delay, double dt = 0.01, double every = 0.0) {
  const double fine = 1e-4, duration = 60.0;
  const Vec3 h(0.0, 20.0, -40.0);  // uT, world
  // R(t) on a fine grid (q̇ = ½ q ⊗ ω), kept for the delayed lookups.
  const auto n_fine = static_cast<std::size_t>(duration / fine) + 1;
  std::vector<Quat> q(n_fine);
  q[0] = Quat::Identity();
  for (std::size_t i = 1; i < n_fine; ++i) {
    const Vec3 w = latency_test_rate((static_cast<double>(i) - 0.5) * fine);
    q[i] = (q[i - 1] * Quat(Eigen::AngleAxisd(w.norm() * fine, w.normalized()))).normalized();
  }
  auto body_field = [&](double t) {
    const auto i = static_cast<std::size_t>(std::lround(std::max(t, 0.0) / fine));
    return Vec3(q[std::min(i, n_fine - 1)].conjugate() * h);
  };
  std::uint64_t seed = 12345;
  auto noise = [&seed]() {  // uniform with σ = 0.3 uT
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return 0.3 * std::sqrt(12.0) * (static_cast<double>(seed >> 11) / 9007199254740992.0 - 0.5);
  };
  robust_latency::Config c;
  c.norm_tol = 0.0;
  c.every = every;
  auto est = std::make_unique<robust_latency::Estimator>();
  est->reset();
  for (int k = 1; k * dt <= duration - 1e-9; ++k) {
    const double t = k * dt;
    const Vec3 w = latency_test_rate(t - 0.5 * dt);
    const Vec3 m = body_field(t - delay);
    const robust_latency::V wv{w.x(), w.y(), w.z()}, mv{m.x() + noise(), m.y() + noise(), m.z() + noise()};
    est->add(c, dt, wv, &mv, 0.0);
  }
  return est->estimate(c, -1.0);
}

}  // namespace

TEST_CASE("robust: the magnetometer latency estimate settles at the true latency", "[robust][latency]") {
  const double d30 = estimate_latency(0.030), d0 = estimate_latency(0.0);
  INFO("estimated " << 1e3 * d30 << " ms for 30 ms, " << 1e3 * d0 << " ms for 0");
  CHECK(d30 == Approx(0.030).margin(0.0025));
  CHECK(d0 == Approx(0.0).margin(0.0025));
}

// mag_delay_every: at 400 Hz with a window evaluated every 0.01 s (each weighted by the usable time since the
// last one, so the estimator's memory and min_info stay in seconds), the estimate settles as closely as with
// every window (a quarter of the windows' cost).
TEST_CASE("robust: the latency estimate with decimated windows settles at the true latency", "[robust][latency]") {
  const double all30 = estimate_latency(0.030, 0.0025), dec30 = estimate_latency(0.030, 0.0025, 0.01);
  const double dec0 = estimate_latency(0.0, 0.0025, 0.01);
  INFO("30 ms: every window " << 1e3 * all30 << " ms, every 0.01 s " << 1e3 * dec30 << " ms; 0: " << 1e3 * dec0);
  CHECK(all30 == Approx(0.030).margin(0.0025));
  CHECK(dec30 == Approx(0.030).margin(0.0025));
  CHECK(dec0 == Approx(0.0).margin(0.0025));
  CHECK(dec30 != all30);  // the decimation is in effect
}
