// Mahony through the ABI on synthetic data with exactly known attitude.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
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

}  // namespace

// Proportional-only Mahony, one error about a horizontal axis: the accelerometer term alone gives
// theta_dot = -kp sin(theta), so tan(theta/2) = tan(theta0/2) exp(-kp t) and 90° -> 1° takes
// ln(tan 45° / tan 0.5°) / kp = 4.74 / kp s; the magnetometer term only adds correction, so that time is
// an upper bound.
TEST_CASE("mahony converges from a 90 degree wrong start on static data", "[mahony][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
  spec.duration_s = 20;
  const Recording r = synthesize(spec);
  for (double kp : {1.0, 2.0}) {
    FilterInstance f = make_filter("mahony", {{"kp", kp}, {"ki", 0.0}});
    const att_init_info init = init_with_attitude(axis_angle(90, Vec3::UnitX()) * r.truth[0]);
    const auto est = run_filter(f, r, &init);
    const double t = settle_time(est, r, 1.0);
    const double bound = std::log(1.0 / std::tan(0.5 * kPi / 180)) / kp;
    INFO("kp " << kp << ": below 1 degree after " << t << " s (bound " << bound << " s)");
    CHECK(t <= bound + 0.02);
  }
}

// With the integral term each error axis is a second-order loop e'' + k e' + ki e = 0 (small errors), whose
// envelope decays as exp(-k t / 2). A tilt is corrected by the accelerometer at k = kp = 1; the integrator
// also takes up part of the transient about the vertical, where only the field's horizontal part acts:
// k = kp cos^2(dip) = 0.235, the slowest mode. From at most 90° the error is therefore below 1° after
// ln(90) / (0.235 / 2) = 38 s.
TEST_CASE("mahony with the paper's gains converges and holds", "[mahony][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
  spec.duration_s = 60;
  const Recording r = synthesize(spec);
  FilterInstance f = make_filter("mahony");  // kp = 1, ki = 0.3
  const att_init_info init = init_with_attitude(r.truth[0] * axis_angle(90, Vec3::UnitX()));
  const auto est = run_filter(f, r, &init);
  const double t = settle_time(est, r, 1.0);
  const double dip = std::atan2(41.17301, 22.78236);
  const double bound = std::log(90.0) / (std::pow(std::cos(dip), 2) / 2);
  INFO("below 1 degree after " << t << " s (bound " << bound << " s)");
  CHECK(t < bound);
}

// Noise-free constant-rate rotation. The filter compares the sample at t_k with the estimate at t_(k-1)
// (seed paper Algorithm 1: q_hat_(t-1)) and then integrates, so its lag is bounded by one sample, |w| dt:
// 0.28° at 200 Hz and |w| = 0.99 rad/s, below the 0.5° asked.
TEST_CASE("mahony tracks a constant-rate rotation of noise-free data", "[mahony][filter]") {
  SyntheticSpec spec;
  spec.rate_hz = 200;
  spec.q0 = from_euler_zyx(1.0, 0.3, 0.2);
  const Vec3 w(0.3, -0.5, 0.8);
  spec.segments = {{5, Vec3::Zero()}, {40, w}};
  const Recording r = synthesize(spec);
  FilterInstance p = make_filter("mahony", {{"ki", 0.0}});  // the proportional filter: the lag bound holds
  const auto est = run_filter(p, r);
  double m = 0;
  for (std::size_t i = 0; i < est.size(); ++i) m = std::max(m, angle_deg(est[i], r.truth[i]));
  INFO("max error without the integral term " << m << " deg");
  CHECK(m <= w.norm() / spec.rate_hz * kDeg + 1e-6);
  FilterInstance pi = make_filter("mahony");  // kp = 1, ki = 0.3: the integral adds a small transient
  const auto est_pi = run_filter(pi, r);
  double m_pi = 0;
  for (std::size_t i = 0; i < est_pi.size(); ++i) m_pi = std::max(m_pi, angle_deg(est_pi[i], r.truth[i]));
  INFO("max error with the paper's gains " << m_pi << " deg");
  CHECK(m_pi < 0.5);
}

// The integral term estimates a constant gyro bias: b converges to the true bias with the loop's time
// constant (about 2 s at kp = 1, ki = 0.3); after 60 s it is within 10%.
TEST_CASE("mahony recovers a constant gyro bias with ki", "[mahony][filter][bias]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.2, 0.1, 0.3);
  spec.gyro_bias = Vec3(0.05, -0.05, 0.05);
  spec.duration_s = 60;
  const Recording r = synthesize(spec);
  FilterInstance f = make_filter("mahony");
  std::vector<att_output> outs;
  run_filter(f, r, nullptr, &outs);
  REQUIRE((outs.back().valid & ATT_O_GYRO_BIAS));
  const Vec3 b = to_vec(outs.back().gyro_bias);
  INFO("bias estimate " << b.transpose());
  CHECK((b - spec.gyro_bias).norm() < 0.1 * spec.gyro_bias.norm());
}
