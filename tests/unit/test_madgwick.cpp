// Madgwick through the ABI on synthetic data with exactly known attitude.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;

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

double max_error_after(const std::vector<Quat> &est, const Recording &r, double t0) {
  double m = 0;
  for (std::size_t i = 0; i < est.size(); ++i)
    if (static_cast<double>(r.samples[i].t_ns) * 1e-9 >= t0) m = std::max(m, angle_deg(est[i], r.truth[i]));
  return m;
}

}  // namespace

// The synthetic field of SyntheticSpec (Grenoble): dip = atan(41.173 / 22.782) = 61.04°.
const double kDip = std::atan2(41.17301, 22.78236);

// With a normalised gradient, Madgwick moves the attitude at a constant quaternion rate beta, an angular
// rate of 2 beta rad/s (report section 3.4). A tilt is corrected along that full rate; a heading error only
// through the magnetometer, whose gradient rotates about m x m_hat, an axis whose vertical part is at least
// cos(dip) of it. So from a 90° error the filter is within 1° after at most (pi/2) / (2 beta cos(dip))
// = 20.3 s at beta = 0.08; once there it chatters by at most one step, 2 beta dt rad.
TEST_CASE("madgwick converges from a 90 degree wrong start on static data", "[madgwick][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.1, -0.2);
  spec.duration_s = 40;
  const Recording r = synthesize(spec);
  const double beta = 0.08, dt = 1.0 / spec.rate_hz;
  const double bound = (kPi / 2) / (2 * beta * std::cos(kDip));
  for (const Vec3 &axis : std::vector<Vec3>{Vec3::UnitX(), Vec3::UnitZ(), Vec3(1, 1, 1)}) {
    INFO("initial error: 90 degrees about body axis " << axis.transpose());
    FilterInstance f = make_filter("madgwick", {{"beta", beta}, {"zeta", 0.0}});
    const att_init_info init = init_with_attitude(r.truth[0] * axis_angle(90, axis));
    const auto est = run_filter(f, r, &init);
    const double t = settle_time(est, r, 1.0);
    INFO("settled below 1 degree after " << t << " s (bound " << bound << " s)");
    CHECK(t < bound);
    CHECK(max_error_after(est, r, bound + 5.0) <= 2 * beta * dt * 180 / kPi + 1e-6);
  }
}

// Noise-free constant-rate rotation. Like the report's filter, the plugin compares the sample at t_k with
// the estimate at t_(k-1) and then integrates, so at high gain it runs one sample ahead: the error is at
// most |w| dt (plus the chatter bound 2 beta dt). At 200 Hz and |w| = 0.99 rad/s that is 0.30°, below the
// 0.5° the test asks for.
TEST_CASE("madgwick tracks a constant-rate rotation of noise-free data", "[madgwick][filter]") {
  SyntheticSpec spec;
  spec.rate_hz = 200;
  spec.q0 = from_euler_zyx(1.0, 0.3, 0.2);
  const Vec3 w(0.3, -0.5, 0.8);
  spec.segments = {{5, Vec3::Zero()}, {40, w}};
  const Recording r = synthesize(spec);
  const double beta = 0.08, dt = 1.0 / spec.rate_hz;
  FilterInstance f = make_filter("madgwick", {{"beta", beta}, {"zeta", 0.0}});
  const auto est = run_filter(f, r);  // self-initialised from the first sample (TRIAD: exact here)
  const double e = max_error_after(est, r, 0.0);
  INFO("max error " << e << " deg");
  CHECK(e <= (w.norm() * dt + 2 * beta * dt) * 180 / kPi);
  CHECK(e < 0.5);
}

namespace {

// An independent statement of the report's filter (eqs. 25, 29, 42-46) with the magnetic reference at
// full size: the short-form objective F(q) = [R_s(q)^T d - a; R_s(q)^T b - m] (R_s: R(q) with the unit-norm
// identity on its diagonal), b = [0, |h_horizontal|, h_z] from h = R(q) m, and the gradient J^T F with J
// taken by central differences (exact here: F is quadratic in q).
Quat oracle_step(const Quat &q, const Vec3 &w, Vec3 a, Vec3 m, double beta, double dt) {
  a.normalize();
  m.normalize();
  const Vec3 h = q * m;
  const Vec3 b(0.0, std::hypot(h.x(), h.y()), h.z());
  auto rs = [](const Eigen::Vector4d &v) {
    const double qw = v[0], qx = v[1], qy = v[2], qz = v[3];
    Mat3 R;
    R << 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy), 2 * (qx * qy + qw * qz),
        1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx), 2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx),
        1 - 2 * (qx * qx + qy * qy);
    return R;
  };
  auto F = [&](const Eigen::Vector4d &v) {
    Eigen::Matrix<double, 6, 1> f;
    f << rs(v).transpose() * Vec3::UnitZ() - a, rs(v).transpose() * b - m;
    return f;
  };
  const Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
  Eigen::Matrix<double, 6, 4> J;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector4d e = Eigen::Vector4d::Zero();
    e[k] = 1e-3;
    J.col(k) = (F(v + e) - F(v - e)) / 2e-3;
  }
  const Eigen::Vector4d g = J.transpose() * F(v);
  const Quat qw = q * Quat(0, w.x(), w.y(), w.z());
  Eigen::Vector4d qdot = 0.5 * Eigen::Vector4d(qw.w(), qw.x(), qw.y(), qw.z());
  if (g.norm() > 0) qdot -= beta * g.normalized();
  const Eigen::Vector4d n = (v + dt * qdot).normalized();
  return Quat(n[0], n[1], n[2], n[3]);
}

}  // namespace

// The magnetic reference is built at full size (regression against the widely copied code that uses half
// of it): the plugin follows the independent full-size statement above to rounding on noisy, moving data,
// (the finite differences add about 1e-10 rad per step, which 2300 normalised steps accumulate to well
// under 1e-4°), while its half-size option (the copied code's form) departs from it by degrees.
TEST_CASE("madgwick uses the magnetic reference at full size", "[madgwick][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.3, -0.2, 0.4);
  spec.segments = {{3, Vec3::Zero()}, {10, Vec3(0.4, 0.2, -0.7)}, {10, Vec3(-0.5, 0.6, 0.3)}};
  spec.gyro_noise = 0.02;
  spec.accel_noise = 0.2;
  spec.mag_noise = 1.0;
  const Recording r = synthesize(spec);
  const double beta = 0.1, dt = 1.0 / spec.rate_hz;
  const att_init_info init = init_with_attitude(axis_angle(25, Vec3(1, 0, 1)) * r.truth[0]);
  FilterInstance full = make_filter("madgwick", {{"beta", beta}, {"zeta", 0.0}});
  const auto est = run_filter(full, r, &init);
  FilterInstance half = make_filter("madgwick", {{"beta", beta}, {"zeta", 0.0}});
  half.set_param("mag_reference_scale", {1.0});
  const auto est_half = run_filter(half, r, &init);
  Quat q = to_quat(init.q0);
  double worst = 0, worst_half = 0;
  for (std::size_t k = 1; k < r.size(); ++k) {
    const att_sample &s = r.samples[k];
    q = oracle_step(q, to_vec(s.gyro), to_vec(s.accel), to_vec(s.mag), beta, dt);
    worst = std::max(worst, angle_deg(q, est[k]));
    worst_half = std::max(worst_half, angle_deg(q, est_half[k]));
  }
  INFO("largest difference from the full-size statement: " << worst << " deg (half size: " << worst_half << " deg)");
  CHECK(worst < 1e-4);
  CHECK(worst_half > 1.0);
}

// Madgwick's gyro bias term: omega_b += zeta * 2 (q* (x) grad)_vec dt.
TEST_CASE("madgwick recovers a constant gyro bias with zeta", "[madgwick][filter][bias]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.2, 0.1, 0.3);
  spec.gyro_bias = Vec3(0.05, -0.05, 0.05);
  spec.duration_s = 120;
  const Recording r = synthesize(spec);
  FilterInstance f = make_filter("madgwick", {{"beta", 0.08}, {"zeta", 0.003}, {"zeta_start_s", 0.0}});
  std::vector<att_output> outs;
  run_filter(f, r, nullptr, &outs);
  const att_output &last = outs.back();
  REQUIRE((last.valid & ATT_O_GYRO_BIAS));
  const Vec3 b = to_vec(last.gyro_bias);
  INFO("bias estimate " << b.transpose());
  CHECK((b - spec.gyro_bias).norm() < 0.1 * spec.gyro_bias.norm());
}
