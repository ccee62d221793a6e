// Choukroun's quaternion Kalman filter through the ABI on synthetic data with exactly known attitude.
//
// The bounds come from the filter's linear-Gaussian structure. In earth-frame error coordinates δφ
// (q_true = [1, δφ/2] ⊗ q) the pseudo-measurement of a vector pair (b, r) is [r]× δφ with noise σ² + 4λ per
// axis (R = ¼ σ² Ξ Ξᵀ + λ I; plugin header), the gyro adds dt² σ_g² per axis and step, and the propagation
// leaves δφ unchanged. So each eigen-axis e_i of the per-step information J = Σ (I − r rᵀ)/(σ² + 4λ) is a
// scalar Kalman filter with steady gain k_i (Riccati below), the same in every attitude of the device.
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
// variance qw_true and vector noise sigma_true, and a filter with process noise qw_f, pseudo-measurement
// noise sigma_filter² + 4λ and, for the stacked form, the spurious information J_sp of the component along
// q (plugin header): per step
//     P⁻ = P⁺ + qw_f I,   P⁺ = (P⁻⁻¹ + J_f + J_sp)⁻¹,   J_f = Σ (I − r rᵀ)/(σ² + 4λ),   J_sp = Σ (I − r rᵀ) s²/(16 λ),
// the correction is δ⁺ = A (δ⁺_prev + g) + B n with B = P⁺ J_f (the spurious row has no innovation),
// A = I − B, n the filter's combined measurement error, cov(n) = J_f⁻¹ (Σ (I − r rᵀ) s²/(σ² + 4λ)²) J_f⁻¹,
// and the error covariance solves V = A (V + qw_true I) Aᵀ + B cov(n) Bᵀ. For the spread of an N-sample
// mean of |δ|² (Gaussian, autocovariance A^l V): var = (2/N) Σ_l (2 − [l = 0]) tr((A^l V)(A^l V)ᵀ).
struct Prediction {
  double mse;     // rad², E|δ|²
  double mse_sd;  // rad², of an N-sample mean
  Mat3 post;      // the filter's own steady posterior covariance P⁺
};
Prediction predict(double qw_f, double qw_true, const std::vector<VectorNoise> &v, double lambda, bool stacked,
                   double n_samples) {
  Mat3 Jf = Mat3::Zero(), Jsp = Mat3::Zero(), M = Mat3::Zero();
  for (const auto &x : v) {
    const Mat3 T = Mat3::Identity() - x.ref * x.ref.transpose();
    const double sf2 = x.sigma_filter * x.sigma_filter + 4.0 * lambda, st2 = x.sigma_true * x.sigma_true;
    Jf += T / sf2;
    if (stacked && lambda > 0) Jsp += T * st2 / (16.0 * lambda);
    M += T * st2 / (sf2 * sf2);
  }
  const Mat3 Jinv = Jf.inverse(), C = Jinv * M * Jinv, I = Mat3::Identity();
  Mat3 P = I;
  for (int i = 0; i < 100000; ++i) P = ((P + qw_f * I).inverse() + Jf + Jsp).inverse();
  const Mat3 B = P * Jf, A = I - B;
  Mat3 V = Mat3::Zero();
  for (int i = 0; i < 100000; ++i) V = A * (V + qw_true * I) * A.transpose() + B * C * B.transpose();
  double var = 0;
  Mat3 L = V;  // A^l V
  for (int l = 0; l < 100000 && L.norm() > 1e-9 * V.norm(); ++l, L = A * L) var += (l == 0 ? 1.0 : 2.0) * (L * L.transpose()).trace();
  return {V.trace(), std::sqrt(2.0 * var / n_samples), P};
}

// The benchmark's defaults (and the plugin's).
constexpr double kSigmaA = 0.3, kSigmaM = 0.3, kSigmaG = 0.5, kLambda = 1e-6;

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

// Static, noise-free, 90° wrong start. The pseudo-measurement is linear in q and its null space (for two
// non-parallel vectors) is the true q, so the tangent part of the estimate error decays by (1 − k) per
// step on every axis while the normalised angle satisfies tan(θ/2) ∝ |tangent part|: from 90° to 1° takes
// at most ln(tan 45° / tan 0.5°) / −ln(1 − k_min) steps, k_min the steady gain of the least-informed axis
// (the in-plane axis between up and the field: J = (1 − sin δ)/(σ² + 4λ) = 1.39 per step, k_min =
// 0.0059 at 100 Hz with σ_g = 0.5: 8.1 s). P starts at 0.01 I₄ (0.04 rad² per axis), above its steady state,
// so the gain starts larger and falls to k_min. In the stacked form the spurious row along q (plugin
// header) is −½ (Ξ (b × δθ))ᵀ here, proportional to the error itself: it books information about the error
// direction and lowers the gain there while the error is large, so the bound is checked on both forms.
// Noise-free, the error then keeps decaying: 3 bounds later it is below 1° × (tan 0.5°)² < 1e-3°. Finally the
// reported covariance must be the steady-state posterior of those scalar filters, axis by axis (J_sp = 0
// once the error is gone).
TEST_CASE("choukroun converges from a 90 degree wrong start within the steady-gain bound", "[choukroun][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.1, -0.2);
  spec.duration_s = 30;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz;
  const double qw = dt * dt * kSigmaG * kSigmaG;
  const double sin_dip = -kUp.dot(kFieldDir);
  const double Jmin = (1.0 - sin_dip) / (kSigmaA * kSigmaA + 4 * kLambda);  // σ_a = σ_m: eigenvalues 2, 1 ± sin δ over σ²
  const double k_min = steady(qw, Jmin).gain;
  const double bound = std::ceil(std::log(1.0 / std::tan(0.5 * kPi / 180)) / -std::log(1.0 - k_min)) * dt;
  REQUIRE(3 * bound < spec.duration_s);
  Vec3 post(steady(qw, 2.0 / (kSigmaA * kSigmaA + 4 * kLambda)).post, steady(qw, (1.0 + sin_dip) / (kSigmaA * kSigmaA + 4 * kLambda)).post,
            steady(qw, Jmin).post);  // ascending: more information, less variance
  for (double form : {0.0, 1.0}) {
    for (const Vec3 &axis : std::vector<Vec3>{Vec3::UnitX(), Vec3::UnitZ(), Vec3(1, 1, 1), Vec3(0, 1, -1)}) {
      INFO((form == 0 ? "stacked" : "projected") << "; initial error: 90 degrees about body axis " << axis.transpose());
      FilterInstance f = make_filter("choukroun", {{"pseudo_measurement", form}});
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
      CHECK(ev.isApprox(post, 1e-6));
    }
  }
}

// Moving, noisy data (σ 0.02 rad/s, 0.1 m/s², 1 uT) with the benchmark's noise parameters (mismatched:
// σ = 0.3): the steady-state error follows predict(), including the stacked form's spurious information.
// The empirical mean squared error over 180 s must match it within 4 standard deviations of its sampling
// spread, and the reported covariance is the predicted P⁺ (to 2%: the spurious information is booked from
// the actual noise, whose square fluctuates). The reference field is given (a field taken from one noisy
// sample would be off by its noise and bias the estimate for good).
TEST_CASE("choukroun with the benchmark's parameters tracks piecewise rotations at the predicted error",
          "[choukroun][filter]") {
  SyntheticSpec spec = moving_spec(200);
  spec.gyro_noise = 0.02;
  spec.accel_noise = 0.1;
  spec.mag_noise = 1.0;
  spec.seed = 7;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz, t0 = 20;
  const double n = (seconds(r.samples.back()) - t0) / dt;
  const double sa = spec.accel_noise / spec.gravity_world.norm(), sm = spec.mag_noise / spec.mag_world.norm();
  att_init_info init = make_init_info();
  init.valid = ATT_I_MAG_REF;
  init.mag_ref = to_att(spec.mag_world);
  for (double form : {0.0, 1.0}) {
    INFO((form == 0 ? "stacked" : "projected"));
    const Prediction pr = predict(dt * dt * kSigmaG * kSigmaG, dt * dt * spec.gyro_noise * spec.gyro_noise,
                                  {{kUp, kSigmaA, sa}, {kFieldDir, kSigmaM, sm}}, kLambda, form == 0, n);
    FilterInstance f = make_filter("choukroun", {{"pseudo_measurement", form}});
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

// With the filter's noise parameters equal to the data's and the projected pseudo-measurement, the filter
// is the optimal one and reports the covariance of its own error: the mean reported covariance is the
// predicted P⁺ (to 2%) and the empirical mean squared error equals its trace within 4 standard deviations.
// (The stacked form gives the same here: with σ ≈ 0.01 its spurious information s²/(16 λ) = 6-28 per step is
// small against the real 1/σ² ≈ 2000-10000.)
TEST_CASE("choukroun with the data's noise reports the covariance of its error", "[choukroun][filter]") {
  SyntheticSpec spec = moving_spec(200);
  spec.gyro_noise = 0.02;
  spec.accel_noise = 0.1;
  spec.mag_noise = 1.0;
  spec.seed = 11;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz, t0 = 20;
  const double sa = spec.accel_noise / spec.gravity_world.norm(), sm = spec.mag_noise / spec.mag_world.norm();
  const double n = (seconds(r.samples.back()) - t0) / dt, qw = dt * dt * spec.gyro_noise * spec.gyro_noise;
  att_init_info init = make_init_info();
  init.valid = ATT_I_MAG_REF;
  init.mag_ref = to_att(spec.mag_world);
  for (double form : {1.0, 0.0}) {
    const Prediction pr = predict(qw, qw, {{kUp, sa, sa}, {kFieldDir, sm, sm}}, kLambda, form == 0, n);
    FilterInstance f = make_filter("choukroun", {{"sigma_acc", sa}, {"sigma_mag", sm}, {"sigma_gyro", spec.gyro_noise},
                                                 {"pseudo_measurement", form}});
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
    INFO((form == 0 ? "stacked" : "projected") << ": RMS error " << std::sqrt(mse) * kDeg << " deg, predicted "
                                               << std::sqrt(pr.mse) * kDeg << " deg; mean covariance trace "
                                               << mean_cov.trace() << ", predicted " << pr.post.trace());
    CHECK(std::fabs(mse - pr.mse) < 4 * pr.mse_sd);
    CHECK((mean_cov - pr.post).norm() < 0.02 * pr.post.norm());
    if (form == 1.0) CHECK(std::fabs(mean_cov.trace() - mse) < 4 * pr.mse_sd);
  }
}

namespace {

using V4 = Eigen::Vector4d;
using M4 = Eigen::Matrix4d;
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

// An independent statement of Algorithm 5 with Eigen's quaternion product: Φ is the map x -> x ⊗ exp(ω dt),
// H the map x -> −½ (r ⊗ x − x ⊗ b) (zero exactly when r = R(x) b), Ξ Σ Ξᵀ = σ² (I − x xᵀ) for unit x
// (the process noise's Ξ at the step's start, the measurement noise's at the prediction).
struct Oracle {
  V4 x;
  M4 P;
  void step(const Vec3 &w, const Vec3 &a, const Vec3 &m, const Vec3 &mref, double dt) {
    const double ang = w.norm() * dt;
    const Quat dq = ang > 0 ? Quat(Eigen::AngleAxisd(ang, w.normalized())) : Quat::Identity();
    const M4 Phi = matrix_of([&](const Quat &q) { return q * dq; });
    const V4 x0 = x;  // the gyro noise enters at the step's start: ½ dt x0 ⊗ [0, ε]
    x = (Phi * x).normalized();
    P = Phi * P * Phi.transpose() + 0.25 * dt * dt * kSigmaG * kSigmaG * (M4::Identity() - x0 * x0.transpose());
    Eigen::Matrix<double, 8, 4> H;
    Eigen::Matrix<double, 8, 8> R = Eigen::Matrix<double, 8, 8>::Zero();
    const std::pair<Vec3, Vec3> pairs[] = {{m.normalized(), mref}, {a.normalized(), kUp}};
    const double sig[] = {kSigmaM, kSigmaA};
    for (int i = 0; i < 2; ++i) {
      const Vec3 b = pairs[i].first, rr = pairs[i].second;
      H.block<4, 4>(4 * i, 0) = matrix_of([&](const Quat &q) { return qv(-0.5 * (vq(pure(rr) * q) - vq(q * pure(b)))); });
      R.block<4, 4>(4 * i, 4 * i) = 0.25 * sig[i] * sig[i] * (M4::Identity() - x * x.transpose()) + kLambda * M4::Identity();
    }
    const Eigen::Matrix<double, 4, 8> K = P * H.transpose() * (H * P * H.transpose() + R).inverse();
    x = x - K * H * x;
    const M4 A = M4::Identity() - K * H;
    P = A * P * A.transpose() + K * R * K.transpose();
    x.normalize();
  }
};

}  // namespace

// The plugin follows the independent statement above to rounding on noisy moving data (given the same start
// and reference field), attitude and earth-frame covariance 4 Ψᵀ P Ψ alike.
TEST_CASE("choukroun follows an independent statement of Algorithm 5", "[choukroun][filter]") {
  SyntheticSpec spec = moving_spec(40);
  spec.gyro_noise = 0.02;
  spec.accel_noise = 0.3;
  spec.mag_noise = 2.0;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz;
  att_init_info init = init_with_attitude(axis_angle(30, Vec3(1, -1, 2)) * r.truth[0]);
  init.valid |= ATT_I_MAG_REF;
  init.mag_ref = to_att(spec.mag_world);
  FilterInstance f = make_filter("choukroun");
  std::vector<att_output> outs;
  const auto est = run_filter(f, r, &init, &outs);
  Oracle o{vq(to_quat(init.q0)), 0.01 * M4::Identity()};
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
  CHECK(worst < 1e-8);
  CHECK(worst_cov < 1e-8);
}

// The seed paper's process noise (Q = ¼ Ξ Q_g Ξᵀ dt, Q_g a spectral density) equals the benchmark's
// ((dt/2)² Ξ Σ_g Ξᵀ) when ρ² = σ_g² dt: same outputs to rounding; a different ρ gives a different filter.
TEST_CASE("choukroun's continuous process noise is the discrete one with rho^2 = sigma_g^2 dt", "[choukroun][filter]") {
  SyntheticSpec spec = moving_spec(30);
  spec.gyro_noise = 0.02;
  spec.accel_noise = 0.2;
  spec.mag_noise = 1.0;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz;
  FilterInstance d = make_filter("choukroun", {{"sigma_gyro", 0.2}});
  FilterInstance c = make_filter("choukroun", {{"process_noise", 1.0}, {"gyro_noise_density", 0.2 * std::sqrt(dt)}});
  FilterInstance c2 = make_filter("choukroun", {{"process_noise", 1.0}, {"gyro_noise_density", 0.2}});
  const auto ed = run_filter(d, r), ec = run_filter(c, r), ec2 = run_filter(c2, r);
  double same = 0, other = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    same = std::max(same, fine_deg(ed[k], ec[k]));
    other = std::max(other, angle_deg(ed[k], ec2[k]));
  }
  INFO("discrete vs continuous: " << same << " deg (equivalent), " << other << " deg (rho = 0.2)");
  CHECK(same < 1e-9);
  CHECK(other > 0.01);
}

// NED is the exact rotation of the ENU filter: q_ned = q_ned_from_enu ⊗ q_enu, and the earth-frame
// covariance turns with it (x <-> y, z -> -z).
TEST_CASE("choukroun in NED is the rotated ENU filter", "[choukroun][filter]") {
  SyntheticSpec spec = moving_spec(20);
  spec.gyro_noise = 0.01;
  spec.accel_noise = 0.1;
  spec.mag_noise = 0.5;
  const Recording r = synthesize(spec);
  FilterInstance enu = make_filter("choukroun");
  FilterInstance ned = make_filter("choukroun", {}, ATT_FRAME_NED);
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

// A covariance that went non-finite or indefinite is reset, not propagated. The state is corrupted through
// the state extension: the blob is the SDK's 32-byte header followed by the plugin's State
// {Q q (4 doubles); std::array<double, 16> P; ...}, so P is the 16 doubles from byte 64. With P = NaN or −I
// the next update cannot correct (the innovation covariance is not positive definite: both corrections
// reported rejected), P is reset to P₀ (ATT_ST_RECOVERED: the reported covariance is 4 p0 I₃ = 0.04 I₃), and
// the attitude is kept.
TEST_CASE("choukroun resets a non-finite or indefinite covariance", "[choukroun][filter]") {
  SyntheticSpec spec;
  spec.duration_s = 2;
  const Recording r = synthesize(spec);
  for (double bad : {std::nan(""), -1.0}) {
    INFO("P = " << bad << " I");
    FilterInstance f = make_filter("choukroun");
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
// (a time gap), for 24 s more.
Recording garbage_recording(std::vector<uint32_t> &expect, std::vector<att_result> &expect_rc) {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-1.0, 0.2, 0.4);
  spec.duration_s = 30;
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

// Garbage in: every output is finite and unit with a finite PSD covariance, each unusable vector is
// reported, and the filter recovers: after the last injection it sees 24 s of clean data, at least
// 2400 steps at the least-informed axis' gain k_min = 0.0059 (first test), which shrink even a 180° error
// (tan(θ/2) at most ~1e2 from the normalised state) by (1 − k_min)^2400 < 1e-6: below 1° at the end.
TEST_CASE("choukroun keeps a finite unit state and reports skipped sensors on garbage input", "[choukroun][filter]") {
  std::vector<uint32_t> expect;
  std::vector<att_result> expect_rc;
  const Recording r = garbage_recording(expect, expect_rc);
  FilterInstance f = make_filter("choukroun");
  f.initialize();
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
    if (k + 1 == r.size()) {
      INFO("final error " << angle_deg(to_quat(o.q), r.truth[k]) << " deg");
      CHECK(angle_deg(to_quat(o.q), r.truth[k]) < 1.0);
    }
  }
}

// Measurement, not a bound: a magnet near a static phone. From 20 s for 6 s a world-frame field of up to
// 245 uT (norm of the total about 250 uT) fluctuating by tens of uT is added; Choukroun has no gating, so
// the magnetometer pulls the heading and, through the stacked H, the tilt as well. Printed: the largest
// yaw/pitch/roll errors during the disturbance and at its end. Asserted: finite output throughout, and
// recovery after it: at the steady gain k_min = 0.0059 the error left at its end (about 50°) is below 0.5°
// after ln(tan 25° / tan 0.25°) / k_min steps (8 s; the filter is linear in q, first test); the disturbed
// geometry leaves P off its steady state for a few Riccati time constants 1/(2 k_min) = 0.85 s, and the
// noise-driven error is 0.2° RMS, so after 20 s the error is below 1°.
TEST_CASE("choukroun under a magnet-like disturbance (measured)", "[choukroun][filter][disturbance]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.5, -0.1, 0.15);
  spec.duration_s = 46;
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
  FilterInstance f = make_filter("choukroun");
  const auto est = run_filter(f, r);
  double dyaw = 0, dpitch = 0, droll = 0, e_end = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    REQUIRE(is_unit(est[k], 1e-9));
    const double t = seconds(r.samples[k]);
    if (t < 20 || t > 26) continue;
    const Euler a = euler_zyx(est[k]), b = euler_zyx(r.truth[k]);
    dyaw = std::max(dyaw, std::fabs(wrap_pi(a.yaw - b.yaw)) * kDeg);
    dpitch = std::max(dpitch, std::fabs(wrap_pi(a.pitch - b.pitch)) * kDeg);
    droll = std::max(droll, std::fabs(wrap_pi(a.roll - b.roll)) * kDeg);
    e_end = angle_deg(est[k], r.truth[k]);
  }
  std::printf("choukroun, magnet (|m| up to %.0f uT for 6 s): max |dyaw| %.2f, |dpitch| %.2f, |droll| %.2f deg; "
              "%.2f deg at its end, %.3f deg 20 s later\n",
              peak_norm, dyaw, dpitch, droll, e_end, angle_deg(est.back(), r.truth.back()));
  CHECK(peak_norm > 240);
  CHECK(peak_norm < 300);
  CHECK(angle_deg(est.back(), r.truth.back()) < 1.0);
}
