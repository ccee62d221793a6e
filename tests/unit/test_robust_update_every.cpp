// robust's update_every (plugins/robust/robust_filter.hpp, point 10): the tilt, zero-rate and heading updates
// at most every update_every seconds on the samples folded in since the last one, each with the variance of
// one sample's measurement divided by their number. The properties: folding one sample is the filter at every
// sample (bitwise); a folded update carries the information of its samples (the scalar Kalman recursion of
// the tilt, the bias learnt at rest, the heading's clipped correction rate all follow the per-sample filter).
#include <attitude/core/synthetic.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "support.hpp"

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;

Quat axis_angle(double deg, const Vec3 &axis) {
  return Quat(Eigen::AngleAxisd(deg * kPi / 180.0, axis.normalized()));
}

// Rotation about changing axes with rests, noise, a gyro bias, an external acceleration and a magnet near
// the device: every measurement update, the rest detection and the magnetometer's gates take part.
Recording busy_recording() {
  SyntheticSpec s;
  s.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
  s.segments = {{3.0, {0, 0, 0}}, {4.0, {0.3, -0.2, 0.8}}, {3.0, {-0.5, 0.4, -0.2}},
                {3.0, {0, 0, 0}}, {5.0, {0.1, 0.2, -0.9}}, {4.0, {0, 0, 0}}};
  s.gyro_noise = 0.003;
  s.accel_noise = 0.05;
  s.mag_noise = 0.5;
  s.gyro_bias = {0.004, -0.003, 0.006};
  s.external_accel = [](double t) { return t > 8 && t < 10 ? Vec3(1.5, -1.0, 0.5) : Vec3::Zero(); };
  s.mag_disturbance = [](double t) { return t > 14 && t < 16 ? Vec3(25.0, -10.0, 5.0) : Vec3::Zero(); };
  s.seed = 11;
  return synthesize(s);
}

std::vector<att_output> outputs_of(const std::map<std::string, double> &p, const Recording &r,
                                   const att_init_info *init = nullptr) {
  FilterInstance f = make_filter("robust", p);
  std::vector<att_output> out;
  run_filter(f, r, init, &out);
  return out;
}

bool same_bits(const att_output &a, const att_output &b) {
  return std::memcmp(&a.q, &b.q, sizeof a.q) == 0 && std::memcmp(a.cov, b.cov, sizeof a.cov) == 0 &&
         std::memcmp(&a.gyro_bias, &b.gyro_bias, sizeof a.gyro_bias) == 0 && a.status == b.status && a.valid == b.valid;
}

}  // namespace

// At 100 Hz an interval of 0.01 s or less is due at every sample with one sample folded in: the variance
// divided by 1, the mean of one reading, the magnetometer's steps over one sample's dt: the filter of
// update_every 0, bit for bit (quaternion, covariance, bias, status of every sample).
TEST_CASE("robust: update_every at or below the sample interval is the filter at every sample, bitwise",
          "[robust][filter][update_every]") {
  const Recording r = busy_recording();
  const auto every = outputs_of({{"update_every", 0.0}}, r);
  for (const double u : {0.004, 0.01}) {
    const auto folded = outputs_of({{"update_every", u}}, r);
    REQUIRE(folded.size() == every.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < every.size(); ++k) differ += !same_bits(every[k], folded[k]);
    INFO("update_every " << u);
    CHECK(differ == 0);
  }
  // And the default (0.02 s, every second sample here) does change them: the test above is not vacuous.
  const auto def = outputs_of({}, r);
  std::size_t differ = 0;
  for (std::size_t k = 0; k < every.size(); ++k) differ += !same_bits(every[k], def[k]);
  CHECK(differ > every.size() / 2);
}

// The scalar Kalman recursion of test_robust.cpp's tilt convergence (6-axis, no low-pass, no process noise,
// static noise-free device: the error after n samples' information is θ₀ r / (r + n P₀)) with the updates
// every 0.05 s (5 samples at 100 Hz, each update with r / 5): the information of every folded sample is
// there. At sample k the updates have folded in between k − 4 and k samples, so the error lies between the
// predictions for k − 5 and k (2% of slack, as there). Folding without dividing the variance would give
// the prediction for about k / 5 (at 1 s: 6.4 deg instead of 1.7).
TEST_CASE("robust: a folded tilt update carries the information of its samples", "[robust][filter][update_every]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
  spec.duration_s = 21;
  const Recording r = synthesize(spec);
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
                                            {"lost_sigma", 0.0},
                                            {"update_every", 0.05}});
  const auto est = run_filter(f, r, &init);
  const double rr = (sa / kG) * (sa / kG), p0 = s0 * s0;
  const auto predicted = [&](std::size_t n) { return 20.0 * rr / (rr + static_cast<double>(n) * p0); };
  for (double t : {1.0, 5.0, 20.0}) {
    const auto k = static_cast<std::size_t>(t * 100);
    const double e = broad_error(est[k], r.truth[k]).inclination * kDeg;
    INFO("t = " << t << " s: error " << e << " deg, predicted " << predicted(k - 5) << " .. " << predicted(k));
    CHECK(e >= 0.98 * predicted(k));
    CHECK(e <= 1.02 * predicted(k - 5));
  }
}

// At rest the gyro reads its bias: the zero-rate updates every 0.05 s on the mean of the readings folded in
// learn it as the per-sample updates do (the same information: the mean of n readings with variance σ²/n).
// A 0.01 rad/s bias (below rest_rate, so the rest is detected), noise-free readings: the two
// estimates agree to 3% of the bias once the rest has been detected (1 s) and the bias is being learnt.
TEST_CASE("robust: folded zero-rate updates learn the bias at rest as the per-sample ones",
          "[robust][filter][update_every]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.3, -0.1, 0.15);
  spec.duration_s = 12;
  spec.gyro_bias = {0.01, -0.006, 0.008};
  const Recording r = synthesize(spec);
  const auto a = outputs_of({{"update_every", 0.0}}, r);
  const auto b = outputs_of({{"update_every", 0.05}}, r);
  const Vec3 truth = spec.gyro_bias;
  for (double t : {2.0, 4.0, 8.0, 11.9}) {
    const auto k = static_cast<std::size_t>(t * 100);
    const Vec3 ba(a[k].gyro_bias.x, a[k].gyro_bias.y, a[k].gyro_bias.z);
    const Vec3 bb(b[k].gyro_bias.x, b[k].gyro_bias.y, b[k].gyro_bias.z);
    INFO("t = " << t << " s: every sample " << ba.transpose() << ", folded " << bb.transpose() << ", truth "
                << truth.transpose());
    CHECK((ba - bb).norm() < 0.03 * truth.norm());
  }
  CHECK((Vec3(b.back().gyro_bias.x, b.back().gyro_bias.y, b.back().gyro_bias.z) - truth).norm() < 0.1 * truth.norm());
}

// A 30 deg heading error on a static device: the innovation is clipped (mag_clip, 0.4 sigma of one sample's
// measurement), so each sample corrects a bounded amount. A folded update clips at one sample's standard
// deviation and weighs n samples: it corrects as much per second as its n samples would have (clipped at the
// folded variance it would correct sqrt(n) times slower). The heading error with updates every 0.05 s
// follows the per-sample one to 5% of the correction made.
TEST_CASE("robust: a folded, clipped heading update corrects at the per-sample rate",
          "[robust][filter][update_every]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.05, -0.1);
  spec.duration_s = 12;
  spec.gyro_noise = 0.002;
  spec.accel_noise = 0.03;
  spec.mag_noise = 0.3;
  const Recording r = synthesize(spec);
  const Quat q_wrong = axis_angle(30, Vec3::UnitZ()) * r.truth[0];
  const att_init_info init = init_with_attitude(q_wrong);
  const auto a = outputs_of({{"update_every", 0.0}}, r, &init);
  const auto b = outputs_of({{"update_every", 0.05}}, r, &init);
  const auto heading = [&](const std::vector<att_output> &o, std::size_t k) {
    const Quat q(o[k].q.w, o[k].q.x, o[k].q.y, o[k].q.z);
    return broad_error(q, r.truth[k]).heading * kDeg;
  };
  for (double t : {0.5, 1.0, 2.0, 4.0}) {
    const auto k = static_cast<std::size_t>(t * 100);
    const double ea = heading(a, k), eb = heading(b, k);
    INFO("t = " << t << " s: heading error every sample " << ea << " deg, folded " << eb);
    CHECK(std::fabs(ea - eb) < 0.05 * (30.0 - ea));
  }
}

// A magnetometer slower than the gyro (every 4th sample at 100 Hz, at each of the four phases) with updates
// every 0.02 s (every 2nd sample): the field is used at its own samples whatever their phase against the
// accelerometer's updates, and a 30 deg heading error is corrected as with the updates at every sample (to
// 10% of the correction made at 4 s).
TEST_CASE("robust: a slower magnetometer is used at any phase of the updates", "[robust][filter][update_every]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.05, -0.1);
  spec.duration_s = 6;
  spec.gyro_noise = 0.002;
  spec.accel_noise = 0.03;
  spec.mag_noise = 0.3;
  const Recording full = synthesize(spec);
  const att_init_info init = init_with_attitude(axis_angle(30, Vec3::UnitZ()) * full.truth[0]);
  for (std::size_t phase = 0; phase < 4; ++phase) {
    Recording r = full;
    for (std::size_t k = 0; k < r.samples.size(); ++k)
      if (k % 4 != phase) r.samples[k].valid &= ~static_cast<uint32_t>(ATT_S_MAG);
    const auto a = outputs_of({{"update_every", 0.0}}, r, &init);
    const auto b = outputs_of({{"update_every", 0.02}}, r, &init);
    const std::size_t k = 400;
    const auto heading = [&](const std::vector<att_output> &o) {
      return broad_error(Quat(o[k].q.w, o[k].q.x, o[k].q.y, o[k].q.z), r.truth[k]).heading * kDeg;
    };
    const double ea = heading(a), eb = heading(b);
    INFO("phase " << phase << ": heading error at 4 s, every sample " << ea << " deg, updates every 0.02 s " << eb);
    CHECK(ea < 20.0);
    CHECK(std::fabs(ea - eb) < 0.1 * (30.0 - ea));
  }
}
