// The error-state (multiplicative) Kalman filter shared by plugins/mekf and plugins/robust: attitude and gyro
// bias, 6 error states. Header-only, Eigen fixed-size (no allocation), every function free and acting on the
// plugin's own trivially copyable state. Read top to bottom: state, propagation, Kalman update with reset,
// zero-rate update, accelerometer (tilt) update.
//
// Sources:
//   [M03]  F. L. Markley, "Attitude error representations for Kalman filtering", J. Guidance, Control, and
//          Dynamics 26(2), 2003, 311-317: the global attitude is a unit quaternion, the filter estimates a
//          three-component attitude error about it, and after every measurement update the error estimate is
//          moved into the quaternion and reset to zero ("reset").
//   [MC14] F. L. Markley, J. L. Crassidis, "Fundamentals of Spacecraft Attitude Determination and Control",
//          Springer 2014, ch. 6: the MEKF with gyro bias, gyro model ω_m = ω + b + η_v, ḃ = η_u, the closed-form
//          propagation of the quaternion and of the transition matrix over one step at constant rate, and
//          Farrenkopf's discrete process noise of that gyro model.
//   Equation numbers of [M03] and [MC14] could not be checked against the texts, so none is quoted: each step
//   names the section it implements and writes its equation out (plugins/mekf/mekf.cpp derives them, with
//   the one departure from the book: the error is put on the world side).
//
// Conventions: Hamilton, scalar first, q = q_world_from_body (v_world = R(q) v_body). Error state
// δx = [δθ; δb] with the true attitude q = exp(δθ) ⊗ q̂ (δθ in the world frame) and the true bias b = b̂ + δb
// (body frame, rad/s). P is the 6×6 covariance of δx, column-major.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <attitude/plugin_math.hpp>
#include <cmath>

namespace attitude::esk {

using pm::Q;
using pm::V3;
using Vec2 = Eigen::Matrix<double, 2, 1>;
using Vec3 = Eigen::Matrix<double, 3, 1>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

constexpr double kPi = 3.14159265358979323846;

inline Vec3 ev(const V3 &v) {
  return Vec3(v.x, v.y, v.z);
}
inline V3 pv(const Vec3 &v) {
  return {v[0], v[1], v[2]};
}
inline Mat3 skew(const Vec3 &v) {
  Mat3 m;
  m << 0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0;
  return m;
}
// R(q), column by column.
inline Mat3 rotation(const Q &q) {
  Mat3 r;
  r.col(0) = ev(pm::rotate(q, V3{1.0, 0.0, 0.0}));
  r.col(1) = ev(pm::rotate(q, V3{0.0, 1.0, 0.0}));
  r.col(2) = ev(pm::rotate(q, V3{0.0, 0.0, 1.0}));
  return r;
}
inline double wrap_pi(double a) {
  return std::remainder(a, 2.0 * kPi);
}  // in [−π, π]

// ---------------------------------------------------------------------------------------------------------
// State: the estimate that the filters' own states start with (trivially copyable, saved bitwise).
struct Estimate {
  Q q;                       // q̂_world_from_body, unit
  V3 b;                      // b̂, rad/s, body frame
  std::array<double, 36> P;  // covariance of [δθ_world; δb_body], column-major
};

inline Eigen::Map<Mat6> cov(Estimate &x) {
  return Eigen::Map<Mat6>(x.P.data());
}
inline Eigen::Map<const Mat6> cov(const Estimate &x) {
  return Eigen::Map<const Mat6>(x.P.data());
}

// P₀ = diag(σ_θ² I, σ_b² I); the heading variance π²/3 (a uniform heading) when the heading is unknown.
inline Mat6 initial_covariance(double attitude_sigma, double bias_sigma, bool heading_unknown) {
  Mat6 P = Mat6::Zero();
  const double sa = attitude_sigma * attitude_sigma;
  const double sb = bias_sigma * bias_sigma;
  P.diagonal() << sa, sa, heading_unknown ? kPi * kPi / 3.0 : sa, sb, sb, sb;
  return P;
}

// P (symmetric, finite, positive diagonal) is positive definite with a margin that Eigen's Cholesky
// factorisation cannot miss: an LDLᵀ factorisation in plain loops gives the pivots d_k, and
// det(C) = Π d_k / P_kk is the determinant of the correlation matrix C = D^−½ P D^−½ (D = diag P). Since
// λ_max(C) ≤ tr C = 6, λ_min(C) ≥ det(C) / 6⁵; both factorisations are exact for P perturbed by E with
// |E_ij| ≤ 7 ε √(P_ii P_jj) (backward error of Cholesky), so det(C) > 1e-10 · 6⁵ means λ_min(C) > 1e-10,
// far above the perturbation (~1e-14), and Eigen's LLT succeeds. false says nothing (the caller asks Eigen).
inline bool clearly_positive_definite(const Mat6 &P) {
  double L[6][6] = {}, d[6];
  double det = 1.0;
  for (int k = 0; k < 6; ++k) {
    double x = P(k, k);
    for (int j = 0; j < k; ++j) x -= L[k][j] * L[k][j] * d[j];
    if (!(x > 0.0)) return false;
    d[k] = x;
    det *= x / P(k, k);
    for (int i = k + 1; i < 6; ++i) {
      double y = P(i, k);
      for (int j = 0; j < k; ++j) y -= L[i][j] * L[k][j] * d[j];
      L[i][k] = y / x;
    }
  }
  return det > 1e-10 * 7776.0;
}

// P is finite and symmetric positive definite (Cholesky test: Eigen's decision; the LDLᵀ margin test above
// first, which only answers when Eigen's answer is certainly the same).
inline bool spd(const Mat6 &P) {
  if (!P.allFinite()) return false;
  for (int i = 0; i < 6; ++i)
    if (!(P(i, i) > 0.0)) return false;
  if (clearly_positive_definite(P)) return true;
  const Eigen::LLT<Mat6> llt(P);
  return llt.info() == Eigen::Success;
}

// ---------------------------------------------------------------------------------------------------------
// Propagation over one step Δt at constant ω̂ = ω_m − b̂ ([MC14] ch. 6, the MEKF's propagation):
//   q̂⁺ = q̂ ⊗ exp(ω̂ Δt)                      (closed form: [cos(|ω̂|Δt/2), sin(|ω̂|Δt/2) ω̂/|ω̂|])
//   Φ = [ I  −R̂ Γ ]    Γ = ∫₀^Δt exp([ω̂]× s) ds = Δt I + (1 − cos θ)/|ω̂|² [ω̂]× + (θ − sin θ)/|ω̂|³ [ω̂]×²,
//       [ 0   I   ]    θ = |ω̂| Δt (series in θ below 1e-2)
//   Q: Farrenkopf's body-frame noise turned to the world side by R̂:
//       Q₁₁ = (σ_v² Δt + ⅓ σ_u² Δt³) I,  Q₁₂ = −½ σ_u² Δt R̂ Γ,  Q₂₂ = σ_u² Δt I
//   P⁺ = Φ P Φᵀ + Q, written blockwise with P = [A B; Bᵀ C].
inline Mat3 gamma_integral(const Vec3 &w, double dt) {
  const double n = w.norm();
  const double th = n * dt;
  const Mat3 W = skew(w);
  double a, b;  // Γ = dt I + a W + b W²
  if (th < 1e-2) {
    const double t2 = th * th;
    a = dt * dt * (0.5 - t2 / 24.0);
    b = dt * dt * dt * (1.0 / 6.0 - t2 / 120.0);
  } else {
    a = (1.0 - std::cos(th)) / (n * n);
    b = (th - std::sin(th)) / (n * n * n);
  }
  return dt * Mat3::Identity() + a * W + b * (W * W);
}

// The measured rate ω_m a step propagates with: this sample's reading when usable, else the last one for at
// most `hold` seconds (a rate sensor's reading holds until its next one: multi-rate streams), else b̂ (ω̂ = 0).
struct GyroHold {
  V3 last;     // rad/s: the last usable reading
  double age;  // s since it
  bool has;
};

inline void remember(GyroHold &g, const att_vec3 &w) {
  g.last = pm::v3(w);
  g.age = 0.0;
  g.has = true;
}

inline V3 measured_rate(GyroHold &g, const V3 &b, double dt, double hold, bool gyro_ok, const att_vec3 &gyro) {
  V3 wm = b;
  if (gyro_ok) {
    remember(g, gyro);
    wm = g.last;
  } else if (g.has) {
    g.age += dt;
    if (g.age <= hold) wm = g.last;
  }
  return wm;
}

// One step with the bias-corrected rate w (rad/s, body) over dt > 0 s; sv = σ_v (rad/s/√Hz), su = σ_u
// (rad/s²/√Hz). Returns the step's rotation vector w dt and its quaternion exp(w dt).
struct Step {
  V3 r;
  Q q;
};

inline Step propagate(Estimate &x, const Vec3 &w, double dt, double sv, double su) {
  const Mat3 Rk = rotation(x.q);
  const Mat3 Phi12 = -Rk * gamma_integral(w, dt);
  const V3 r = dt * pv(w);
  const Q dq = pm::exp_rotvec(r);
  x.q = pm::normalized(x.q * dq);

  Eigen::Map<Mat6> P = cov(x);
  const double sv2 = sv * sv, su2 = su * su;
  const Mat3 A = P.topLeftCorner<3, 3>(), B = P.topRightCorner<3, 3>(), C = P.bottomRightCorner<3, 3>();
  const Mat3 PhiC = Phi12 * C;
  const Mat3 A1 = A + Phi12 * B.transpose() + B * Phi12.transpose() + PhiC * Phi12.transpose() +
                  (sv2 * dt + su2 * dt * dt * dt / 3.0) * Mat3::Identity();
  const Mat3 B1 = B + PhiC + (0.5 * su2 * dt) * Phi12;
  P.topLeftCorner<3, 3>() = A1;
  P.topRightCorner<3, 3>() = B1;
  P.bottomLeftCorner<3, 3>() = B1.transpose();
  P.bottomRightCorner<3, 3>() = C + (su2 * dt) * Mat3::Identity();
  return {r, dq};
}

// ---------------------------------------------------------------------------------------------------------
// Kalman update with M scalar rows and the reset of [M03]:
//   S = H P Hᵀ + R,  K = P Hᵀ S⁻¹ (then masked: K ← mask K, and the bias rows zeroed when the bias is held as
//   a consider state), δx̂ = K z,
//   P = (I − K H) P (I − K H)ᵀ + K R Kᵀ   (Joseph form: valid for any gain, symmetric PSD under rounding),
//   reset: q̂ ← exp(δθ̂) ⊗ q̂, b̂ ← b̂ + δb̂, δx̂ ← 0 (the reset Jacobian I − ½[δθ̂]× taken as I, first order).
// With gate > 0, an innovation with zᵀ S⁻¹ z > gate² is rejected. Returns false (nothing changed) when S is
// not positive definite, the innovation is gated, or the correction is not finite; else the correction's
// rotation dq (to carry world-frame quantities of the caller into the corrected frame) and δx̂.
//
// Cost: the gain's two triangular solves are written out (the operations of Eigen's triangular_solve_matrix,
// in its order, without its blocking and packing: bitwise the plain expression's result, the hashes of
// tests/unit/test_error_state_pins.cpp). The Joseph products stay Eigen's: written as rank-one updates
// without H's zero columns they took fewer instructions but more time (mekf 918 -> 1030 ns per update).
struct Correction {
  Q dq;
  Vec6 dx;
};

// K = (S⁻¹ (P Hᵀ)ᵀ)ᵀ with S = L Lᵀ (L: the lower factor of Eigen's LLT), as Eigen computes
// llt.solve((P Hᵀ)ᵀ).transpose() into a 6 × M matrix (its destination seen row-major: the solves run on the
// right, K Lᵀ = P Hᵀ then K L = ·, by triangular_solve_matrix<OnTheRight>): per row of K, each entry has the
// earlier ones' terms subtracted in order and is then scaled by the pivot's reciprocal. The same operations
// in the same order, so the same bits (without Eigen's blocking and packing).
template <int M>
Eigen::Matrix<double, 6, M> llt_gain(const Eigen::Matrix<double, M, M> &L, const Eigen::Matrix<double, 6, M> &PHt) {
  std::array<double, M> inv;
  for (int i = 0; i < M; ++i) inv[static_cast<std::size_t>(i)] = 1.0 / L(i, i);
  Eigen::Matrix<double, 6, M> K;
  for (int j = 0; j < 6; ++j) {
    std::array<double, M> v;
    for (int i = 0; i < M; ++i) v[static_cast<std::size_t>(i)] = PHt(j, i);
    for (int i = 0; i < M; ++i) {  // L y = b
      const auto ii = static_cast<std::size_t>(i);
      v[ii] *= inv[ii];
      for (int r = i + 1; r < M; ++r) v[static_cast<std::size_t>(r)] -= v[ii] * L(r, i);
    }
    for (int i = M - 1; i >= 0; --i) {  // Lᵀ x = y
      const auto ii = static_cast<std::size_t>(i);
      for (int r = i + 1; r < M; ++r) v[ii] -= v[static_cast<std::size_t>(r)] * L(r, i);
      v[ii] *= inv[ii];
    }
    for (int i = 0; i < M; ++i) K(j, i) = v[static_cast<std::size_t>(i)];
  }
  return K;
}

template <int M>
bool kalman_update(Estimate &x, const Eigen::Matrix<double, M, 6> &H, const Eigen::Matrix<double, M, 1> &z,
                   const Eigen::Matrix<double, M, M> &R, const Mat6 *mask, bool freeze_bias, double gate,
                   Correction &out) {
  Eigen::Map<Mat6> P = cov(x);
  const Eigen::Matrix<double, 6, M> PHt = P * H.transpose();
  const Eigen::Matrix<double, M, M> S = H * PHt + R;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success) return false;
  if (gate > 0.0 && z.dot(llt.solve(z)) > gate * gate) return false;
  const Eigen::Matrix<double, M, M> L = llt.matrixLLT();
  Eigen::Matrix<double, 6, M> K = llt_gain<M>(L, PHt);
  if (mask) K = (*mask) * K;
  if (freeze_bias) K.template bottomRows<3>().setZero();
  const Vec6 dx = K * z;
  if (!dx.allFinite()) return false;
  const Mat6 IKH = Mat6::Identity() - K * H;
  const Mat6 Pn = IKH * P * IKH.transpose() + K * R * K.transpose();
  if (!Pn.allFinite()) return false;
  P = Pn;
  // Reset [M03]: the error estimate moves into the quaternion and the bias.
  out.dq = pm::exp_rotvec(pv(dx.template head<3>()));
  out.dx = dx;
  x.q = pm::normalized(out.dq * x.q);
  x.b = x.b + pv(dx.template tail<3>());
  return true;
}

// ---------------------------------------------------------------------------------------------------------
// Zero-angular-rate update ([MC14] ch. 6's gyro model at ω = 0): at rest the gyro reads its bias,
//   z = ω_m − b̂ = δb + η,  H = [0 I₃],  R = σ_z² I₃.
// Rest: the raw |ω_m| below rest_rate and | |a| − g | below rest_acc, both for rest_time (raw, so that a
// wrong bias estimate cannot hide the rest that would correct it). rest_for (s) counts the time they held.
struct RestTest {
  double rate, acc, time;  // rad/s, m/s², s
};

// The rest test of one sample: true when it has held for rest_time (rest_for counts the time it held).
inline bool at_rest(double &rest_for, const RestTest &rest, double g, double dt, bool gyro_ok, const att_vec3 &gyro,
                    bool acc_ok, const att_vec3 &acc) {
  if (!gyro_ok || !acc_ok) {
    rest_for = 0.0;
    return false;
  }
  const double da = std::fabs(pm::norm(pm::v3(acc)) - g);
  if (!(pm::norm(pm::v3(gyro)) < rest.rate) || !(da < rest.acc)) {
    rest_for = 0.0;
    return false;
  }
  rest_for += dt;
  return rest_for >= rest.time;
}

// The update itself: the measured rate wm (rad/s; one sample's, or the mean of n samples at rest) with the
// noise variance of that measurement (σ_z², or σ_z²/n for the mean of n independent samples).
inline bool zero_rate_correct(Estimate &x, const V3 &wm, double variance, bool freeze_bias, Correction &out) {
  const Vec3 z = ev(wm - x.b);
  Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
  H.rightCols<3>().setIdentity();
  const Mat3 R = variance * Mat3::Identity();
  return kalman_update<3>(x, H, z, R, nullptr, freeze_bias, 0.0, out);
}

inline bool zero_rate_update(Estimate &x, double &rest_for, const RestTest &rest, double noise, double g, double dt,
                             bool gyro_ok, const att_vec3 &gyro, bool acc_ok, const att_vec3 &acc, bool freeze_bias,
                             Correction &out) {
  if (!at_rest(rest_for, rest, g, dt, gyro_ok, gyro, acc_ok, acc)) return false;
  return zero_rate_correct(x, pm::v3(gyro), noise * noise, freeze_bias, out);
}

// ---------------------------------------------------------------------------------------------------------
// Accelerometer (tilt) update: the measured specific force, in the estimated world frame and unit, v = R̂ â,
// is the up direction: exp([δθ]×) v = e_z. The residual is the rotation vector taking v to e_z, tilt part
// only, exact at any size (a 90° error is one residual of 90°):
//   z = atan2(|v_xy|, v_z) (v_y, −v_x)/|v_xy|,   H = [I₂ 0₂ₓ₄]   (first order: z ≈ (v_y, −v_x) = H δθ),
// noise σ (rad) per axis. With lost_sigma > 0, an innovation beyond lost_sigma standard deviations
// (zᵀ S⁻¹ z > lost_sigma²) means the state is lost.
enum class Tilt { kDone, kRejected, kLost };

inline Vec2 tilt_residual(const V3 &v) {
  const double nxy = std::hypot(v.x, v.y);
  Vec2 z;
  if (nxy > 1e-12) {
    const double k = std::atan2(nxy, v.z) / nxy;
    z << k * v.y, -k * v.x;
  } else {
    z << (v.z < 0.0 ? kPi : 0.0), 0.0;  // upside down: any horizontal axis
  }
  return z;
}

// variance: R's per axis (rad²); lost_variance: the one the lost test adds to P (that of one sample's
// measurement when the update folds several samples in, so that the test does not tighten with them).
inline Tilt tilt_update(Estimate &x, const V3 &v, double variance, double lost_variance, double lost_sigma,
                        bool freeze_bias, Correction &out) {
  const Vec2 z = tilt_residual(v);
  Eigen::Matrix<double, 2, 6> H = Eigen::Matrix<double, 2, 6>::Zero();
  H(0, 0) = 1.0;
  H(1, 1) = 1.0;
  const Eigen::Matrix2d R = variance * Eigen::Matrix2d::Identity();
  if (lost_sigma > 0.0) {
    const Eigen::Matrix2d S = cov(x).topLeftCorner<2, 2>() + lost_variance * Eigen::Matrix2d::Identity();
    if (z.dot(S.ldlt().solve(z)) > lost_sigma * lost_sigma) return Tilt::kLost;
  }
  return kalman_update<2>(x, H, z, R, nullptr, freeze_bias, 0.0, out) ? Tilt::kDone : Tilt::kRejected;
}

inline Tilt tilt_update(Estimate &x, const V3 &v, double sigma, double lost_sigma, bool freeze_bias, Correction &out) {
  const double variance = sigma * sigma;
  return tilt_update(x, v, variance, variance, lost_sigma, freeze_bias, out);
}

}  // namespace attitude::esk
