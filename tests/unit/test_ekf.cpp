// The quaternion EKF (Sabatini form, the benchmark's "Ekf") through the ABI on synthetic data with exactly
// known attitude.
//
// The bounds come from the filter's linearised structure. In earth-frame error coordinates δφ
// (q_true = [1, δφ/2] ⊗ q) the residual of a vector is dz ≈ [r]× δφ-type with noise σ² per axis, the gyro adds
// dt² σ_g² per axis and step ((dt/2)² σ_g² Ξ Ξᵀ in quaternion units), and the propagation leaves δφ
// unchanged. So each eigen-axis e_i of the per-step information J = Σ (I − r rᵀ)/σ² is a scalar Kalman
// filter with steady gain k_i (Riccati below), the same in every attitude of the device.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
const SyntheticSpec kDefaultSpec{};
const Vec3 kUp = Vec3::UnitZ();
const Vec3 kFieldDir = kDefaultSpec.mag_world.normalized();  // the synthetic field's direction (dip 61.04°)

Quat axis_angle(double deg, const Vec3 &axis) { return Quat(Eigen::AngleAxisd(deg * kPi / 180.0, axis.normalized())); }
double seconds(const att_sample &s) { return static_cast<double>(s.t_ns) * 1e-9; }
// The angle between two attitudes in degrees, accurate near zero (QAD's acos loses half the digits).
double fine_deg(const Quat &a, const Quat &b) {
  const Quat d = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(d.vec().norm(), std::fabs(d.w())) * kDeg;
}

// First time (s) after which the error stays below `deg` until the end; infinity if never.
double settle_time(const std::vector<Quat> &est, const Recording &r, double deg) {
  double t = 0.0;
  bool inside = false;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const bool ok = angle_deg(est[i], r.truth[i]) < deg;
    if (ok && !inside) t = seconds(r.samples[i]);
    inside = ok;
  }
  return inside ? t : INFINITY;
}

// Mean squared attitude error (rad²) over the samples at or after t0.
double mse_after(const std::vector<Quat> &est, const Recording &r, double t0) {
  double s = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    if (seconds(r.samples[i]) < t0) continue;
    const double e = qad(est[i], r.truth[i]);
    s += e * e;
    ++n;
  }
  return s / static_cast<double>(n);
}

Mat3 cov_of(const att_output &o) { return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(o.cov); }

// Steady state of the scalar Kalman filter x_k = x_(k-1) + w (variance qw per step), measurement
// information J per step: p⁻ = p⁺ + qw and 1/p⁺ = 1/p⁻ + J give J p⁻² − qw J p⁻ − qw = 0; gain k = p⁺ J.
struct Axis {
  double prior, post, gain;
};
Axis steady(double qw, double J) {
  const double pm = (qw * J + std::sqrt(qw * qw * J * J + 4.0 * J * qw)) / (2.0 * J);
  const double pp = pm / (1.0 + pm * J);
  return {pm, pp, pp * J};
}

struct VectorNoise {
  Vec3 ref;             // unit earth-frame reference
  double sigma_filter;  // what the filter assumes (normalised units)
  double sigma_true;    // what the data have (normalised units)
};

// The steady state of the filter in earth-frame error coordinates (3×3), for data with per-step gyro angle
// variance qw_true and vector noise sigma_true, and a filter with process noise qw_f and measurement noise
// sigma_filter: per step
//     P⁻ = P⁺ + qw_f I,   P⁺ = (P⁻⁻¹ + J)⁻¹,   J = Σ (I − r rᵀ)/σ²,
// the correction is δ⁺ = A (δ⁺_prev + g) + B n with B = P⁺ J, A = I − B, n the filter's combined
// measurement error, cov(n) = J⁻¹ (Σ (I − r rᵀ) s²/σ⁴) J⁻¹, and the error covariance solves
// V = A (V + qw_true I) Aᵀ + B cov(n) Bᵀ. For the spread of an N-sample mean of |δ|² (Gaussian,
// autocovariance A^l V): var = (2/N) Σ_l (2 − [l = 0]) tr((A^l V)(A^l V)ᵀ).
struct Prediction {
  double mse;     // rad², E|δ|²
  double mse_sd;  // rad², of an N-sample mean
  Mat3 post;      // the filter's own steady posterior covariance P⁺
};
Prediction predict(double qw_f, double qw_true, const std::vector<VectorNoise> &v, double n_samples) {
  Mat3 J = Mat3::Zero(), M = Mat3::Zero();
  for (const auto &x : v) {
    const Mat3 T = Mat3::Identity() - x.ref * x.ref.transpose();
    const double sf2 = x.sigma_filter * x.sigma_filter, st2 = x.sigma_true * x.sigma_true;
    J += T / sf2;
    M += T * st2 / (sf2 * sf2);
  }
  const Mat3 Jinv = J.inverse(), C = Jinv * M * Jinv, I = Mat3::Identity();
  Mat3 P = I;
  for (int i = 0; i < 100000; ++i) P = ((P + qw_f * I).inverse() + J).inverse();
  const Mat3 B = P * J, A = I - B;
  Mat3 V = Mat3::Zero();
  for (int i = 0; i < 100000; ++i) V = A * (V + qw_true * I) * A.transpose() + B * C * B.transpose();
  double var = 0;
  Mat3 L = V;  // A^l V
  for (int l = 0; l < 100000 && L.norm() > 1e-9 * V.norm(); ++l, L = A * L) var += (l == 0 ? 1.0 : 2.0) * (L * L.transpose()).trace();
  return {V.trace(), std::sqrt(2.0 * var / n_samples), P};
}

// The benchmark's defaults (and the plugin's).
constexpr double kSigmaA = 0.5, kSigmaM = 0.8, kSigmaG = 0.3;

// A rotation that visits many attitudes: 10 s at rest, then 10 s segments at changing body rates.
SyntheticSpec moving_spec(double duration_s) {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.7, -0.2, 0.3);
  spec.segments = {{10, Vec3::Zero()}};
  const Vec3 rates[] = {{0.3, -0.5, 0.8}, {-0.9, 0.2, 0.1}, {0.1, 0.7, -0.6}, {0.0, 0.0, 1.2}, {0.6, 0.6, 0.0}};
  for (int i = 0; 10.0 * (i + 1) < duration_s; ++i) spec.segments.push_back({10, rates[i % 5]});
  return spec;
}

}  // namespace

// Static, noise-free, 90° wrong start. Linearised, the error on eigen-axis i of J decays by (1 − k_i) per
// step, k_i ≥ k_min, the steady gain of the least-informed axis (the in-plane axis between up and the
// field: J_min = 0.277 per step with σ_a = 0.5, σ_m = 0.8, k_min = 0.00158 at 100 Hz with σ_g = 0.3). P starts
// at 0.01 I₄ (0.04 rad² per axis), above its steady state, so the gain starts larger and falls to k_min. At
// a large error θ the part of the residual a rotation can explain (the chord 2 sin(θ/2), projected on the
// linearised direction at the estimate) is sin θ, so each step removes k sin θ: dθ/dn = −k sin θ, i.e.
// tan(θ/2) falls by e^(−k) per step (as in Mahony's test), and 90° -> 1° takes at most
// ln(tan 45° / tan 0.5°) / k_min steps (30.0 s). Noise-free,
// the error then keeps decaying geometrically: at the end (100 s) below 1e-3°. Finally the reported
// covariance: with the long-form Jacobian it is the steady-state posterior of those scalar filters, axis by
// axis (its radial column 2 r is orthogonal to the attitude signal [r]× δφ, so the quaternion's norm
// direction decouples). The short form's radial column 2 (r − b) is not, so the norm direction, still being
// learnt (its variance falls like 1/t), shares the information: the attitude marginal can then only be
// larger than the decoupled posterior.
TEST_CASE("ekf converges from a 90 degree wrong start within the steady-gain bound", "[ekf][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.1, -0.2);
  spec.duration_s = 100;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz;
  const double qw = dt * dt * kSigmaG * kSigmaG;
  Mat3 J = (Mat3::Identity() - kUp * kUp.transpose()) / (kSigmaA * kSigmaA) +
           (Mat3::Identity() - kFieldDir * kFieldDir.transpose()) / (kSigmaM * kSigmaM);
  const Vec3 Jev = Eigen::SelfAdjointEigenSolver<Mat3>(J).eigenvalues();  // ascending
  const double k_min = steady(qw, Jev[0]).gain;
  const double bound = std::ceil(std::log(1.0 / std::tan(0.5 * kPi / 180)) / k_min) * dt;
  REQUIRE(3 * bound < spec.duration_s);
  const Vec3 post(steady(qw, Jev[2]).post, steady(qw, Jev[1]).post, steady(qw, Jev[0]).post);  // ascending
  for (double jac : {0.0, 1.0}) {
    for (double res : {0.0, 1.0}) {
      for (const Vec3 &axis : std::vector<Vec3>{Vec3::UnitX(), Vec3::UnitZ(), Vec3(1, 1, 1), Vec3(0, 1, -1)}) {
        INFO("jacobian " << (jac == 0 ? "short" : "long") << ", residual " << (res == 0 ? "se" : "es")
                         << "; initial error: 90 degrees about body axis " << axis.transpose());
        FilterInstance f = make_filter("ekf", {{"jacobian", jac}, {"residual", res}});
        const att_init_info init = init_with_attitude(r.truth[0] * axis_angle(90, axis));
        std::vector<att_output> outs;
        const auto est = run_filter(f, r, &init, &outs);
        const double t = settle_time(est, r, 1.0);
        INFO("below 1 degree after " << t << " s (bound " << bound << " s, k_min " << k_min << ")");
        CHECK(t <= bound);
        CHECK(angle_deg(est.back(), r.truth.back()) < 1e-3);
        REQUIRE((outs.back().valid & ATT_O_COVARIANCE));
        const Vec3 ev = Eigen::SelfAdjointEigenSolver<Mat3>(cov_of(outs.back())).eigenvalues();  // ascending
        INFO("covariance eigenvalues " << ev.transpose() << ", steady-state posteriors " << post.transpose());
        if (jac == 1.0) {
          CHECK(ev.isApprox(post, 1e-6));
        } else {
          CHECK(((ev - post).array() > -1e-9 * post.array()).all());
        }
      }
    }
  }
}

// Moving, noisy data (σ 0.02 rad/s, 0.1 m/s², 1 uT) with the benchmark's noise parameters (mismatched): the
// steady-state error follows predict(). The empirical mean squared error over 180 s must match it within
// 4 standard deviations of its sampling spread, and the reported covariance is the predicted P⁺ (to 2%: the
// Jacobians are taken at the estimate and use the measured vectors). The reference field is given (a field
// taken from one noisy sample would be off by its noise and bias the estimate for good). Every variant
// (Jacobian form, residual frame, propagation) has the same linearisation, hence the same prediction.
TEST_CASE("ekf with the benchmark's parameters tracks piecewise rotations at the predicted error", "[ekf][filter]") {
  SyntheticSpec spec = moving_spec(200);
  spec.gyro_noise = 0.02;
  spec.accel_noise = 0.1;
  spec.mag_noise = 1.0;
  spec.seed = 7;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz, t0 = 20;
  const double n = (seconds(r.samples.back()) - t0) / dt;
  const double sa = spec.accel_noise / spec.gravity_world.norm(), sm = spec.mag_noise / spec.mag_world.norm();
  const Prediction pr = predict(dt * dt * kSigmaG * kSigmaG, dt * dt * spec.gyro_noise * spec.gyro_noise,
                                {{kUp, kSigmaA, sa}, {kFieldDir, kSigmaM, sm}}, n);
  att_init_info init = make_init_info();
  init.valid = ATT_I_MAG_REF;
  init.mag_ref = to_att(spec.mag_world);
  for (int variant = 0; variant < 8; ++variant) {
    const double jac = variant & 1, res = (variant >> 1) & 1, prop = (variant >> 2) & 1;
    INFO("jacobian " << jac << ", residual " << res << ", propagation " << prop);
    FilterInstance f = make_filter("ekf", {{"jacobian", jac}, {"residual", res}, {"propagation", prop}});
    std::vector<att_output> outs;
    const auto est = run_filter(f, r, &init, &outs);
    const double mse = mse_after(est, r, t0);
    double trace = 0;
    std::size_t m = 0;
    for (std::size_t i = 0; i < outs.size(); ++i)
      if (seconds(r.samples[i]) >= t0) trace += cov_of(outs[i]).trace(), ++m;
    trace /= static_cast<double>(m);
    INFO("RMS error " << std::sqrt(mse) * kDeg << " deg, predicted " << std::sqrt(pr.mse) * kDeg << " deg (mse "
                      << mse << " vs " << pr.mse << " +- " << pr.mse_sd << "); covariance trace " << trace
                      << ", predicted " << pr.post.trace());
    CHECK(std::fabs(mse - pr.mse) < 4 * pr.mse_sd);
    CHECK(trace == Approx(pr.post.trace()).epsilon(0.02));
  }
}

// With the filter's noise parameters equal to the data's the EKF is (to linearisation) the optimal filter
// and reports the covariance of its own error: the mean reported covariance is the predicted P⁺ (to 2%) and
// both it and the empirical mean squared error match the predicted error within 4 standard deviations.
TEST_CASE("ekf with the data's noise reports the covariance of its error", "[ekf][filter]") {
  SyntheticSpec spec = moving_spec(200);
  spec.gyro_noise = 0.02;
  spec.accel_noise = 0.1;
  spec.mag_noise = 1.0;
  spec.seed = 11;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz, t0 = 20;
  const double sa = spec.accel_noise / spec.gravity_world.norm(), sm = spec.mag_noise / spec.mag_world.norm();
  const double n = (seconds(r.samples.back()) - t0) / dt, qw = dt * dt * spec.gyro_noise * spec.gyro_noise;
  const Prediction pr = predict(qw, qw, {{kUp, sa, sa}, {kFieldDir, sm, sm}}, n);
  att_init_info init = make_init_info();
  init.valid = ATT_I_MAG_REF;
  init.mag_ref = to_att(spec.mag_world);
  FilterInstance f = make_filter("ekf", {{"sigma_acc", sa}, {"sigma_mag", sm}, {"sigma_gyro", spec.gyro_noise}});
  std::vector<att_output> outs;
  const auto est = run_filter(f, r, &init, &outs);
  const double mse = mse_after(est, r, t0);
  Mat3 mean_cov = Mat3::Zero();
  std::size_t m = 0;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    if (seconds(r.samples[i]) < t0) continue;
    REQUIRE((outs[i].valid & ATT_O_COVARIANCE));
    mean_cov += cov_of(outs[i]);
    ++m;
  }
  mean_cov /= static_cast<double>(m);
  INFO("RMS error " << std::sqrt(mse) * kDeg << " deg, predicted " << std::sqrt(pr.mse) * kDeg
                    << " deg; mean covariance trace " << mean_cov.trace() << ", predicted " << pr.post.trace());
  CHECK(std::fabs(mse - pr.mse) < 4 * pr.mse_sd);
  CHECK((mean_cov - pr.post).norm() < 0.02 * pr.post.norm());
  CHECK(std::fabs(mean_cov.trace() - mse) < 4 * pr.mse_sd);
}

namespace {

using V4 = Eigen::Vector4d;
using M4 = Eigen::Matrix4d;
using M34 = Eigen::Matrix<double, 3, 4>;
V4 vq(const Quat &q) { return V4(q.w(), q.x(), q.y(), q.z()); }
Quat qv(const V4 &v) { return Quat(v[0], v[1], v[2], v[3]); }
Quat pure(const Vec3 &v) { return Quat(0.0, v.x(), v.y(), v.z()); }
// The matrix of a linear map of quaternions, from its action on the basis.
template <class F>
M4 matrix_of(F f) {
  M4 m;
  for (int k = 0; k < 4; ++k) m.col(k) = vq(f(qv(V4::Unit(k))));
  return m;
}

// R(q) v for a not necessarily unit q: long form q ⊗ v ⊗ q* (homogeneous), short form with the unit-norm
// identity on the diagonal (1 − 2(y² + z²), ...); `transpose` gives R(q)ᵀ v.
Vec3 rotate_form(const V4 &v4, const Vec3 &v, bool long_form, bool transpose) {
  const Quat q = qv(v4);
  if (long_form) return (transpose ? q.conjugate() * pure(v) * q : q * pure(v) * q.conjugate()).vec();
  const double w = v4[0], x = v4[1], y = v4[2], z = v4[3];
  Mat3 R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), 2 * (x * y + w * z), 1 - 2 * (x * x + z * z),
      2 * (y * z - w * x), 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return transpose ? Vec3(R.transpose() * v) : Vec3(R * v);
}
// Its Jacobian by central differences (exact to rounding: the function is quadratic in q).
M34 jacobian_fd(const V4 &q, const Vec3 &v, bool long_form, bool transpose) {
  M34 J;
  for (int k = 0; k < 4; ++k) {
    const V4 e = 1e-3 * V4::Unit(k);
    J.col(k) = (rotate_form(q + e, v, long_form, transpose) - rotate_form(q - e, v, long_form, transpose)) / 2e-3;
  }
  return J;
}

// An independent statement of the EKF (plugin header; docs/benchmark-protocol.md §4 "Ekf") with Eigen's
// quaternion product and finite-difference Jacobians, in the plugin's documented choices: normalised
// first-order step (or the exponential), Q = (dt/2)² σ_g² (I − q qᵀ) at the previous estimate, Joseph update.
struct Oracle {
  V4 x;
  M4 P;
  bool long_form, es, exact;
  void step(const Vec3 &w, const Vec3 &a, const Vec3 &m, const Vec3 &mref, double dt) {
    Quat p = Quat::Identity();
    if (exact && w.norm() * dt > 0) p = Quat(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
    if (!exact) p = Quat(1.0, 0.5 * dt * w.x(), 0.5 * dt * w.y(), 0.5 * dt * w.z()).normalized();
    const M4 F = matrix_of([&](const Quat &q) { return q * p; });
    const M4 Qn = 0.25 * dt * dt * kSigmaG * kSigmaG * (M4::Identity() - x * x.transpose());
    x = F * x;
    P = F * P * F.transpose() + Qn;
    x.normalize();
    Eigen::Matrix<double, 6, 4> H;
    Eigen::Matrix<double, 6, 1> dz;
    Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Zero();
    const std::pair<Vec3, Vec3> pairs[] = {{m.normalized(), mref}, {a.normalized(), kUp}};
    const double sig[] = {kSigmaM, kSigmaA};
    const Quat q = qv(x);
    for (int i = 0; i < 2; ++i) {
      const Vec3 y = pairs[i].first, ref = pairs[i].second;
      if (!es) {
        dz.segment<3>(3 * i) = ref - q * y;
        H.block<3, 4>(3 * i, 0) = jacobian_fd(x, y, long_form, false);
      } else {
        dz.segment<3>(3 * i) = y - q.conjugate() * ref;
        H.block<3, 4>(3 * i, 0) = jacobian_fd(x, ref, long_form, true);
      }
      R.block<3, 3>(3 * i, 3 * i) = sig[i] * sig[i] * Mat3::Identity();
    }
    const Eigen::Matrix<double, 4, 6> K = P * H.transpose() * (H * P * H.transpose() + R).inverse();
    x = x + K * dz;
    const M4 A = M4::Identity() - K * H;
    P = A * P * A.transpose() + K * R * K.transpose();
    x.normalize();
  }
};

}  // namespace

// The plugin follows the independent statement above to rounding on noisy moving data (same start and
// reference field), attitude and earth-frame covariance 4 Ψᵀ P Ψ alike, in all eight variants: this checks
// the hand-derived Jacobians (short and long, SE and ES) against finite differences.
TEST_CASE("ekf follows an independent statement with numerical Jacobians", "[ekf][filter]") {
  SyntheticSpec spec = moving_spec(40);
  spec.gyro_noise = 0.02;
  spec.accel_noise = 0.3;
  spec.mag_noise = 2.0;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz;
  att_init_info init = init_with_attitude(axis_angle(30, Vec3(1, -1, 2)) * r.truth[0]);
  init.valid |= ATT_I_MAG_REF;
  init.mag_ref = to_att(spec.mag_world);
  for (int variant = 0; variant < 8; ++variant) {
    const bool long_form = variant & 1, es = (variant >> 1) & 1, exact = (variant >> 2) & 1;
    INFO("jacobian " << (long_form ? "long" : "short") << ", residual " << (es ? "es" : "se") << ", propagation "
                     << (exact ? "exact" : "first_order"));
    FilterInstance f = make_filter("ekf", {{"jacobian", long_form ? 1.0 : 0.0}, {"residual", es ? 1.0 : 0.0},
                                           {"propagation", exact ? 1.0 : 0.0}});
    std::vector<att_output> outs;
    const auto est = run_filter(f, r, &init, &outs);
    Oracle o{vq(to_quat(init.q0)), 0.01 * M4::Identity(), long_form, es, exact};
    double worst = 0, worst_cov = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      const att_sample &s = r.samples[k];
      o.step(to_vec(s.gyro), to_vec(s.accel), to_vec(s.mag), spec.mag_world.normalized(), k == 0 ? 0.0 : dt);
      const Quat q = qv(o.x);
      worst = std::max(worst, fine_deg(q, est[k]));
      Eigen::Matrix<double, 4, 3> psi;  // [0, v] ⊗ q = Ψ v
      for (int c = 0; c < 3; ++c) psi.col(c) = vq(pure(Vec3::Unit(c)) * q);
      const Mat3 C = 4.0 * psi.transpose() * o.P * psi;
      worst_cov = std::max(worst_cov, (C - cov_of(outs[k])).norm() / C.norm());
    }
    INFO("largest difference: attitude " << worst << " deg, covariance " << worst_cov << " (relative)");
    CHECK(worst < 1e-7);
    CHECK(worst_cov < 1e-7);
  }
}

// NED is the exact rotation of the ENU filter: q_ned = q_ned_from_enu ⊗ q_enu, and the earth-frame
// covariance turns with it (x <-> y, z -> -z).
TEST_CASE("ekf in NED is the rotated ENU filter", "[ekf][filter]") {
  SyntheticSpec spec = moving_spec(20);
  spec.gyro_noise = 0.01;
  spec.accel_noise = 0.1;
  spec.mag_noise = 0.5;
  const Recording r = synthesize(spec);
  FilterInstance enu = make_filter("ekf");
  FilterInstance ned = make_filter("ekf", {}, ATT_FRAME_NED);
  std::vector<att_output> oe, on;
  const auto qe = run_filter(enu, r, nullptr, &oe);
  const auto qn = run_filter(ned, r, nullptr, &on);
  const Quat ned_from_enu(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
  Mat3 M;
  M << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  double worst = 0, worst_cov = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    worst = std::max(worst, fine_deg(ned_from_enu * qe[k], qn[k]));
    worst_cov = std::max(worst_cov, (M * cov_of(oe[k]) * M.transpose() - cov_of(on[k])).norm());
  }
  INFO("largest difference " << worst << " deg, covariance " << worst_cov);
  CHECK(worst < 1e-9);
  CHECK(worst_cov < 1e-12);
}

// An initial covariance given at initialize() is the one reported before any sample changes it: with
// C₀ = 4 p0 I the quaternion covariance is p0 I₄ (the default), and an anisotropic C₀ comes back as given.
TEST_CASE("ekf starts from the covariance given at initialize", "[ekf][filter]") {
  SyntheticSpec spec;
  spec.duration_s = 1;
  const Recording r = synthesize(spec);
  FilterInstance f = make_filter("ekf");
  att_init_info init = init_with_attitude(from_euler_zyx(0.3, 0.2, -0.1));
  init.valid |= ATT_I_COVARIANCE | ATT_I_TIME;
  init.t_ns = r.samples[0].t_ns - 1;
  Mat3 c0;
  c0 << 0.02, 0.005, 0.0, 0.005, 0.03, -0.004, 0.0, -0.004, 0.05;
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(init.cov0) = c0;
  f.initialize(&init);
  att_sample s = r.samples[0];
  s.valid = 0;  // nothing to correct with, dt = 1 ns: the covariance is the initial one
  att_output o = make_output();
  REQUIRE(f.update(s, o) == ATT_W_SAMPLE_IGNORED);
  REQUIRE((o.valid & ATT_O_COVARIANCE));
  INFO("reported " << cov_of(o));
  CHECK((cov_of(o) - c0).norm() < 1e-12);
}

// A covariance that went non-finite or indefinite is reset, not propagated. The state is corrupted through
// the state extension: the blob is the SDK's 32-byte header followed by the plugin's State
// {Q q (4 doubles); std::array<double, 16> P; ...}, so P is the 16 doubles from byte 64. With P = NaN or −I
// the next update cannot correct (the innovation covariance is not positive definite: both corrections
// reported rejected), P is reset to P₀ (ATT_ST_RECOVERED: the reported covariance is 4 p0 I₃ = 0.04 I₃), and
// the attitude is kept.
TEST_CASE("ekf resets a non-finite or indefinite covariance", "[ekf][filter]") {
  SyntheticSpec spec;
  spec.duration_s = 2;
  const Recording r = synthesize(spec);
  for (double bad : {std::nan(""), -1.0}) {
    INFO("P = " << bad << " I");
    FilterInstance f = make_filter("ekf");
    f.initialize();
    att_output o = make_output();
    for (std::size_t k = 0; k < 100; ++k) REQUIRE(f.update(r.samples[k], o) == ATT_OK);
    const Quat before = to_quat(o.q);
    const auto *ext = static_cast<const att_ext_state *>(f.raw()->get_extension(f.raw(), ATT_EXT_STATE));
    REQUIRE(ext);
    std::vector<unsigned char> blob(ext->state_size(f.raw()));
    uint64_t written = 0;
    REQUIRE(ext->save(f.raw(), blob.data(), blob.size(), &written) == ATT_OK);
    REQUIRE(blob.size() >= 64 + 16 * sizeof(double));
    for (int i = 0; i < 16; ++i) {
      const double v = (i % 5 == 0 || std::isnan(bad)) ? bad : 0.0;  // NaN everywhere, or −I (diagonal: i % 5 == 0)
      std::memcpy(blob.data() + 64 + static_cast<std::size_t>(i) * sizeof(double), &v, sizeof v);
    }
    REQUIRE(ext->load(f.raw(), blob.data(), blob.size()) == ATT_OK);
    REQUIRE(f.update(r.samples[100], o) == ATT_OK);
    CHECK((o.status & ATT_ST_RECOVERED));
    CHECK((o.status & (ATT_ST_ACCEL_REJECTED | ATT_ST_MAG_REJECTED)) == uint32_t{ATT_ST_ACCEL_REJECTED | ATT_ST_MAG_REJECTED});
    REQUIRE((o.valid & ATT_O_COVARIANCE));
    CHECK((cov_of(o) - 0.04 * Mat3::Identity()).norm() < 1e-12);
    CHECK(fine_deg(to_quat(o.q), before) < 1e-9);  // static, noise-free: the propagation is the identity
    REQUIRE(f.update(r.samples[101], o) == ATT_OK);
    CHECK(!(o.status & ATT_ST_RECOVERED));
  }
}

namespace {

// A static recording with garbage injected at known samples; returns, per sample, the status bits the
// filter must report at least. After the last injection (at 6 s) the stream is clean, 1000 s later
// (a time gap), for 39 s more.
Recording garbage_recording(std::vector<uint32_t> &expect, std::vector<att_result> &expect_rc) {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-1.0, 0.2, 0.4);
  spec.duration_s = 45;
  spec.gyro_noise = 0.01;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  Recording r = synthesize(spec);
  expect.assign(r.size(), 0u);
  expect_rc.assign(r.size(), ATT_OK);
  const double nan = std::nan(""), inf = INFINITY;
  auto &s = r.samples;
  s[200].gyro = {nan, 0, 0}, expect[200] = ATT_ST_GYRO_SKIPPED;
  s[210].accel = {0, nan, 9.8}, expect[210] = ATT_ST_ACCEL_SKIPPED;
  s[220].mag = {0, 0, 0}, expect[220] = ATT_ST_MAG_SKIPPED;
  s[230].accel = {s[230].accel.x * 1e198, s[230].accel.y * 1e198, s[230].accel.z * 1e198};  // huge, usable
  s[240].accel = {1e300, -1e300, 1e300}, expect[240] = ATT_ST_ACCEL_SKIPPED;                 // |a| overflows
  s[250].gyro = {1e300, 1e300, -1e300}, expect[250] = ATT_ST_GYRO_SKIPPED;                   // |w| overflows
  s[260].gyro = {1e100, -3e100, 2e100};  // finite: integrated, throws the attitude anywhere
  s[270].valid = 0, expect[270] = ATT_ST_GYRO_SKIPPED | ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED;
  expect_rc[270] = ATT_W_SAMPLE_IGNORED;
  for (std::size_t k = 280; k < 380; ++k) s[k].valid &= ~uint32_t{ATT_S_MAG}, expect[k] = ATT_ST_MAG_SKIPPED;
  for (std::size_t k = 400; k < 500; ++k) s[k].valid &= ~uint32_t{ATT_S_ACCEL}, expect[k] = ATT_ST_ACCEL_SKIPPED;
  s[500].mag = {inf, 0, 0}, s[500].accel = {-nan, 0, 0}, s[500].gyro = {0, -inf, 0};
  expect[500] = ATT_ST_GYRO_SKIPPED | ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED;
  expect_rc[500] = ATT_W_SAMPLE_IGNORED;
  s[510].accel = {0, 0, 0}, s[510].mag = {1e-320, 0, 0}, expect[510] = ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED;
  for (std::size_t k = 600; k < s.size(); ++k) s[k].t_ns += 1000000000000LL;  // a 1000 s gap
  return r;
}

}  // namespace

// Garbage in: every output is finite and unit with a finite PSD covariance and each unusable vector is
// reported. Recovery: the finite 1e100 rad/s sample throws the attitude about 170° off, where a linearised
// filter has no guarantee; the test asks that the error falls below 90° within the clean data after the
// gap, and from then below 1° within the first test's 90° -> 1° bound (30.0 s: the gap leaves P at its cap,
// above the steady state, so the gain is at least k_min).
TEST_CASE("ekf keeps a finite unit state and reports skipped sensors on garbage input", "[ekf][filter]") {
  std::vector<uint32_t> expect;
  std::vector<att_result> expect_rc;
  const Recording r = garbage_recording(expect, expect_rc);
  FilterInstance f = make_filter("ekf");
  f.initialize();
  std::vector<double> err(r.size());
  for (std::size_t k = 0; k < r.size(); ++k) {
    att_output o = make_output();
    const att_result rc = f.update(r.samples[k], o);
    INFO("sample " << k);
    REQUIRE(rc == expect_rc[k]);
    REQUIRE((o.valid & ATT_O_ATTITUDE));
    REQUIRE(is_unit(to_quat(o.q), 1e-9));
    CHECK((o.status & expect[k]) == expect[k]);
    REQUIRE((o.valid & ATT_O_COVARIANCE));
    const Mat3 C = cov_of(o);
    REQUIRE(C.allFinite());
    CHECK(Eigen::SelfAdjointEigenSolver<Mat3>(C).eigenvalues().minCoeff() > -1e-12);
    err[k] = angle_deg(to_quat(o.q), r.truth[k]);
  }
  const double dt = 0.01, qw = dt * dt * kSigmaG * kSigmaG;
  const Mat3 J = (Mat3::Identity() - kUp * kUp.transpose()) / (kSigmaA * kSigmaA) +
                 (Mat3::Identity() - kFieldDir * kFieldDir.transpose()) / (kSigmaM * kSigmaM);
  const double k_min = steady(qw, Eigen::SelfAdjointEigenSolver<Mat3>(J).eigenvalues()[0]).gain;
  const double bound = std::ceil(std::log(1.0 / std::tan(0.5 * kPi / 180)) / k_min) * dt;
  auto last_above = [&](double deg) {  // the last sample (after the gap) with an error above `deg`
    std::size_t last = 600;
    for (std::size_t k = 600; k < r.size(); ++k)
      if (err[k] >= deg) last = k;
    return last;
  };
  const std::size_t k90 = last_above(90.0), k1 = last_above(1.0);
  INFO("error at the gap " << err[599] << " deg; below 90 deg from sample " << k90 + 1 << ", below 1 deg from sample "
                           << k1 + 1 << " (bound " << bound / dt << " samples later)");
  REQUIRE(k1 + 1 < r.size());
  CHECK(static_cast<double>(k1 - k90) * dt <= bound);
}

// Measurement, not a bound: a magnet near a static phone. From 20 s for 6 s a world-frame field of up to
// 245 uT (norm of the total about 250 uT) fluctuating by tens of uT is added; the EKF has no gating, so the
// magnetometer pulls the heading and, through the joint update, the tilt as well. Printed: the largest
// yaw/pitch/roll errors during the disturbance and at its end. Asserted: finite output throughout, and the
// recovery after it: from the error θ_e left at its end the steady gain would bring it below 2° (above the
// noise-driven error, 0.2° RMS here) within ln(tan(θ_e/2) / tan 1°) / k_min steps (first test; 26 s from
// 92.5°); but the disturbed field also leaves the least-informed axis' variance at about 60% of its steady
// value, which relaxes back with the Riccati's time constant 1/(2 k_min) = 3.2 s, so the gain starts lower.
// The test allows twice the steady-gain time, which covers that transient.
TEST_CASE("ekf under a magnet-like disturbance (measured)", "[ekf][filter][disturbance]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.5, -0.1, 0.15);
  spec.duration_s = 80;
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  const Vec3 dir = Vec3(1.0, -0.4, 0.5).normalized();
  spec.mag_disturbance = [dir](double t) -> Vec3 {
    const double t0 = 20, len = 6;
    if (t < t0 || t > t0 + len) return Vec3::Zero();
    const double u = t - t0;
    const double env = u < 1 ? 0.5 - 0.5 * std::cos(kPi * u) : u > len - 1 ? 0.5 - 0.5 * std::cos(kPi * (len - u)) : 1.0;
    return env * (245.0 * dir + Vec3(25 * std::sin(2 * kPi * 1.7 * t), 20 * std::sin(2 * kPi * 3.1 * t + 1), 15 * std::sin(2 * kPi * 0.9 * t)));
  };
  const Recording r = synthesize(spec);
  double peak_norm = 0;
  for (const auto &s : r.samples) peak_norm = std::max(peak_norm, to_vec(s.mag).norm());
  FilterInstance f = make_filter("ekf");
  const auto est = run_filter(f, r);
  double dyaw = 0, dpitch = 0, droll = 0, e_end = 0;
  std::size_t k_end = 0, k_rec = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    REQUIRE(is_unit(est[k], 1e-9));
    const double t = seconds(r.samples[k]);
    if (t > 26 && angle_deg(est[k], r.truth[k]) >= 2.0) k_rec = k;
    if (t < 20 || t > 26) continue;
    const Euler a = euler_zyx(est[k]), b = euler_zyx(r.truth[k]);
    dyaw = std::max(dyaw, std::fabs(wrap_pi(a.yaw - b.yaw)) * kDeg);
    dpitch = std::max(dpitch, std::fabs(wrap_pi(a.pitch - b.pitch)) * kDeg);
    droll = std::max(droll, std::fabs(wrap_pi(a.roll - b.roll)) * kDeg);
    e_end = angle_deg(est[k], r.truth[k]);
    k_end = k;
  }
  const double dt = 1.0 / spec.rate_hz, qw = dt * dt * kSigmaG * kSigmaG;
  const Mat3 J = (Mat3::Identity() - kUp * kUp.transpose()) / (kSigmaA * kSigmaA) +
                 (Mat3::Identity() - kFieldDir * kFieldDir.transpose()) / (kSigmaM * kSigmaM);
  const double k_min = steady(qw, Eigen::SelfAdjointEigenSolver<Mat3>(J).eigenvalues()[0]).gain;
  const double bound = 2 * std::ceil(std::log(std::tan(e_end / kDeg / 2) / std::tan(1.0 / kDeg)) / k_min) * dt;
  const double t_rec = static_cast<double>(k_rec + 1 - k_end) * dt;
  std::printf("ekf, magnet (|m| up to %.0f uT for 6 s): max |dyaw| %.2f, |dpitch| %.2f, |droll| %.2f deg; "
              "%.2f deg at its end, below 2 deg %.1f s later (allowed %.1f s)\n",
              peak_norm, dyaw, dpitch, droll, e_end, t_rec, bound);
  CHECK(peak_norm > 240);
  CHECK(peak_norm < 300);
  REQUIRE(k_rec + 1 < r.size());
  CHECK(t_rec <= bound);
}
