// Quaternion extended Kalman filter with accelerometer and magnetometer vector measurements: the generic
// EKF of the seed paper's authors' benchmark ("Ekf", identical there to their "Sabatini" and "MichelEkf").
//
// Model: A. M. Sabatini, "Kalman-filter-based orientation determination using inertial/magnetic sensors:
// observability analysis and performance evaluation", Sensors 11, 2011: the state is the quaternion, the
// gyro drives the prediction, gravity and the earth field are vector measurements (here without
// Sabatini's bias states, as the benchmark runs it). Behaviour to match: docs/benchmark-protocol.md §4 "Ekf".
// The Jacobians are derived below, in this project's convention (Hamilton, scalar first,
// q = q_world_from_body, v_world = R(q) v_body).
//
// Notation: q = [w, u]; Ξ(q) = [−uᵀ; w I + [u]×] so that q ⊗ [0, v] = Ξ(q) v; C(p) the matrix of the
// right product, q ⊗ p = C(p) q. For unit q, Ξ Ξᵀ = I₄ − q qᵀ.
//
// Prediction, with the gyro sample ω of the step (rad/s):
//     propagation: first_order      p = [1, ½ dt ω] / |·|    (normalised: F orthogonal, |q⁻| = 1)
//     propagation: first_order_raw  p = [1, ½ dt ω]          (the benchmark's Ekf, C([1, ½dt ω]) q: q⁻ keeps
//                                   |q⁻| = √(1 + |½ dt ω|²) into the update, F scales P by the same factor,
//                                   and only the corrected q is normalised. Normalising q⁻ first, as
//                                   first_order does, moves the benchmark's scores by O((|ω|dt)²): up to 0.8°
//                                   at 100 Hz on running recordings, 0.5° in the 10 Hz mean, 5° at 2 Hz)
//     propagation: exact            p = exp(ω dt) = [cos(|ω|dt/2), sin(|ω|dt/2) ω/|ω|]   (the "EkfExp" variant)
//     q⁻ = q ⊗ p = F q,  F = C(p);   P⁻ = F P Fᵀ + Q,
// where a gyro noise ε (σ_g per axis and sample) adds q ⊗ [0, ½ dt ε] = ½ dt Ξ(q) ε, so
//     Q = (dt/2)² Ξ(q) Σ_g Ξ(q)ᵀ = (dt/2)² σ_g² (I₄ − q qᵀ).
// Measurement, a and m normalised, references a_r = [0, 0, 1] and m_r (unit):
// (R(q⁻) is the rotation of q⁻/|q⁻|; the Jacobians take q⁻ as it is.)
//     residual: se   dz = [m_r − R(q⁻) m;  a_r − R(q⁻) a],     H = [J_SE(q⁻, m); J_SE(q⁻, a)]
//                    (measurements rotated into the earth frame: the benchmark's Ekf)
//     residual: es   dz = [m − R(q⁻)ᵀ m_r; a − R(q⁻)ᵀ a_r],   H = [J_ES(q⁻, m_r); J_ES(q⁻, a_r)]
//                    (references rotated into the body frame: the benchmark's "EkfRev")
// with J_SE(q, v) = ∂(R(q) v)/∂q and J_ES(q, v) = ∂(R(q)ᵀ v)/∂q (3×4):
//   long form, R(q) v = (w² − |u|²) v + 2 (u·v) u + 2 w (u × v)  (homogeneous in q):
//     J_SE = [ 2 (w v + u × v) | 2 ((u·v) I + u vᵀ − v uᵀ − w [v]×) ]
//   short form (the default), R(q) written with the unit-norm identity on its diagonal, 1 − 2(y² + z²)
//     etc., which is R_long(q) − (|q|² − 1) I, hence J_SE,short = J_SE,long − 2 v qᵀ;
//   and since R(q)ᵀ = R(q*) for both forms, J_ES(q, v) = J_SE(q*, v) diag(1, −1, −1, −1).
// With R = diag(σ_m² I₃, σ_a² I₃):
//     K = P⁻ Hᵀ (H P⁻ Hᵀ + R)⁻¹,   q = q⁻ + K dz (then normalised; P is not rescaled),
//     P = (I − K H) P⁻ (I − K H)ᵀ + K R Kᵀ
// (the Joseph form: equal to the benchmark's (I − K H) P⁻ for this optimal K, and symmetric PSD under
// rounding).
//
// The magnetic reference m_r is the field given at initialize() (ATT_I_MAG_REF), normalised, or by default
// [0, cos δ, −sin δ] (ENU) with the dip δ between the first accelerometer and magnetometer samples.
// Defaults are the benchmark's: σ_a = 0.5, σ_m = 0.8 (normalised units), σ_g = 0.3 rad/s, P₀ = 0.01 I₄.
//
// Output: the attitude and its 3×3 attitude-error covariance in rad², EARTH frame: q_true = [1, δφ/2] ⊗ q,
// so q_true − q = ½ Ψ(q) δφ with Ψ(q) = [−uᵀ; w I − [u]×] ([0, v] ⊗ q = Ψ(q) v, ΨᵀΨ = I₃, Ψᵀ q = 0),
// δφ = 2 Ψᵀ (q_true − q) and cov(δφ) = 4 Ψᵀ P Ψ (the radial part of P, along q, carries no attitude).
// Its z-z entry is the heading variance. ATT_I_COVARIANCE C₀ gives P₀ = ¼ Ψ C₀ Ψᵀ + p0 q qᵀ (C₀ = 4 p0 I₃
// is exactly P₀ = p0 I₄).
//
// The filter runs in ENU; NED is the exact rotation of its output. All matrices are fixed-size (no
// allocation in update()). A non-finite or non-PSD P is reset to P₀ (ATT_ST_RECOVERED); P is capped at the
// trace of a uniformly random attitude (I₄/4, trace 1), beyond which it carries no meaning.
#define EIGEN_NO_MALLOC  // any heap allocation by Eigen in this file is a bug (asserted in debug builds)
#include <attitude/plugin_eigen.hpp>
#include <attitude/plugin_math.hpp>
#include <attitude/plugin_quaternion_kf.hpp>
#include <attitude/plugin_sdk.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>

namespace {

using namespace attitude;
using namespace attitude::pe;
using pm::Q;
using pm::V3;
using sdk::QuaternionKf;

enum class Propagation : int { kFirstOrder = 0, kExact = 1, kFirstOrderRaw = 2 };
enum class Jacobian : int { kShort = 0, kLong = 1 };
enum class Residual : int { kSE = 0, kES = 1 };

struct Params {
  double sigma_acc;   // normalised accelerometer noise (per axis)
  double sigma_mag;   // normalised magnetometer noise (per axis)
  double sigma_gyro;  // rad/s: gyro noise per axis and sample
  double p0;          // initial variance of each quaternion component
  Propagation propagation;
  Jacobian jacobian;
  Residual residual;
};

// J_SE(q, v) = ∂(R(q) v)/∂q, long or short form (see the header).
inline Mat34 jacobian_se(const Vec4 &q, const Vec3 &v, Jacobian form) {
  const double w = q[0];
  const Vec3 u = q.tail<3>();
  Mat34 j;
  j.col(0) = 2.0 * (w * v + u.cross(v));
  j.block<3, 3>(0, 1) = 2.0 * (u.dot(v) * Mat3::Identity() + u * v.transpose() - v * u.transpose() - w * skew(v));
  if (form == Jacobian::kShort) j -= 2.0 * v * q.transpose();
  return j;
}
// J_ES(q, v) = ∂(R(q)ᵀ v)/∂q = J_SE(q*, v) diag(1, −1, −1, −1).
inline Mat34 jacobian_es(const Vec4 &q, const Vec3 &v, Jacobian form) {
  const Vec4 qc(q[0], -q[1], -q[2], -q[3]);
  Mat34 j = jacobian_se(qc, v, form);
  j.rightCols<3>() *= -1.0;
  return j;
}

// [1, ½ dt ω] normalised without overflow (any finite ω).
inline Q first_order_step(const V3 &omega, double dt) {
  const V3 h = (0.5 * dt) * omega;
  const double s = std::max({1.0, std::fabs(h.x), std::fabs(h.y), std::fabs(h.z)});
  return pm::normalized(Q{1.0 / s, h.x / s, h.y / s, h.z / s});
}

class Ekf {
 public:
  using Params = ::Params;

  static sdk::FilterInfo info() {
    return {"ekf", "Quaternion EKF (Sabatini form)", "1.0.0", "attitude",
            "Extended Kalman filter on the quaternion with accelerometer and magnetometer vector measurements "
            "(Sabatini, Sensors 11, 2011), as the seed paper's authors' benchmark runs it (\"Ekf\"): "
            "earth-frame residuals, short-form Jacobians; long-form, body-frame and exact-propagation "
            "variants as parameters.",
            ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG | ATT_CAP_OUT_COVARIANCE |
                ATT_CAP_REALTIME_SAFE | ATT_CAP_DETERMINISTIC | ATT_CAP_FRAME_NED};
  }

  static sdk::ParamTable<Params> param_table() {
    return {
        sdk::real<Params>(1, "sigma_acc", &Params::sigma_acc, 0.5, 1e-6, 100.0, "",
                          "accelerometer noise per axis of the normalised vector (R_a = sigma^2 I)", sdk::kRuntime),
        sdk::real<Params>(2, "sigma_mag", &Params::sigma_mag, 0.8, 1e-6, 100.0, "",
                          "magnetometer noise per axis of the normalised vector (R_m = sigma^2 I)", sdk::kRuntime),
        sdk::real<Params>(3, "sigma_gyro", &Params::sigma_gyro, 0.3, 0.0, 100.0, "rad/s",
                          "gyro noise per axis and sample: Q = (dt/2)^2 Xi Sigma_g Xi^T", sdk::kRuntime),
        sdk::real<Params>(4, "p0", &Params::p0, 0.01, 1e-12, 0.25, "",
                          "initial covariance P0 = p0 I4 of the quaternion (attitude variance 4 p0 rad^2 per axis)"),
        sdk::enumeration<Params, Propagation>(5, "propagation", &Params::propagation, Propagation::kFirstOrder,
                                              {"first_order", "exact", "first_order_raw"},
                                              "gyro step q (x) [1, dt w/2] normalised, the exact exponential (the "
                                              "benchmark's EkfExp), or q (x) [1, dt w/2] left unnormalised until "
                                              "after the update (the benchmark's Ekf: F, P and the Jacobians see "
                                              "|q-| > 1)",
                                              sdk::kRuntime),
        sdk::enumeration<Params, Jacobian>(6, "jacobian", &Params::jacobian, Jacobian::kShort, {"short", "long"},
                                           "measurement Jacobian of R(q) written with the unit-norm identity "
                                           "(short, the benchmark's Ekf) or homogeneous (long, its EkfLJ)",
                                           sdk::kRuntime),
        sdk::enumeration<Params, Residual>(7, "residual", &Params::residual, Residual::kSE, {"se", "es"},
                                           "innovation in the earth frame, ref - R(q) y (se, the benchmark's "
                                           "Ekf), or in the body frame, y - R(q)^T ref (es, its EkfRev)",
                                           sdk::kRuntime),
    };
  }

  QuaternionKf::State state{};  // q, P, m_ref (saved and restored by the SDK)

  explicit Ekf(const sdk::CreateContext &ctx) : kf_(ctx.world_frame) {}

  void initialize(const Params &p, const sdk::Init &init) { kf_.initialize(state, p.p0, init); }

  void update(const Params &p, const sdk::Sample &s, att_output &out) {
    const att_sample &r = *s.raw;
    const QuaternionKf::Inputs in = kf_.begin(state, p.p0, r, out);
    if (!in.proceed) return;
    Vec4 x = vec4(state.q);
    Eigen::Map<Mat4> P = QuaternionKf::covariance(state);

    // Prediction: q⁻ = F q, P⁻ = F P Fᵀ + Q. Without a usable gyro the attitude is held (F = I) and the
    // gyro noise is still added.
    const double qvar = 0.25 * s.dt * s.dt * p.sigma_gyro * p.sigma_gyro;
    const Mat4 Qn = std::isfinite(qvar) ? Mat4(qvar * (Mat4::Identity() - x * x.transpose())) : Mat4::Zero();
    if (in.gyro_ok) {
      const V3 w = pm::v3(r.gyro);
      const V3 h = (0.5 * s.dt) * w;
      const Q step = p.propagation == Propagation::kExact         ? pm::exp_rotvec(s.dt * w)
                     : p.propagation == Propagation::kFirstOrderRaw ? Q{1.0, h.x, h.y, h.z}
                                                                   : first_order_step(w, s.dt);
      const Mat4 F = right_matrix(step);
      x = F * x;
      P = F * P * F.transpose();
    }
    P += Qn;
    // F is orthogonal up to rounding, except for first_order_raw, whose |q-| = |[1, dt w/2]| is kept into the
    // update (the benchmark's Ekf normalises only the result).
    if (p.propagation != Propagation::kFirstOrderRaw || !x.allFinite()) x.normalize();
    QuaternionKf::cap(P);

    // Measurement update with whichever vectors are usable (magnetometer rows first, as in the benchmark).
    const bool corrected = QuaternionKf::correct_vectors(
        state, r, in, p.sigma_acc, p.sigma_mag,
        [&](const auto &y, const auto &ref, const auto &sigma) { return correct(p, x, P, y, ref, sigma); });
    kf_.finish(state, p.p0, x, in, corrected, out);
  }

 private:
  // EKF measurement update with N stacked vectors (y body, ref earth, sigma): returns false, state
  // untouched, if the innovation covariance is not positive definite or the result is not finite.
  template <std::size_t N>
  static bool correct(const Params &p, Vec4 &x, Eigen::Map<Mat4> &P, const std::array<V3, N> &y,
                      const std::array<V3, N> &ref, const std::array<double, N> &sigma) {
    constexpr int M = 3 * static_cast<int>(N);
    Eigen::Matrix<double, M, 4> H;
    Eigen::Matrix<double, M, 1> dz;
    Eigen::Matrix<double, M, M> R = Eigen::Matrix<double, M, M>::Zero();
    const Q q = quat(x.normalized());  // the rotation of q- (normalised: the benchmark's quatrotate normalises)
    for (int i = 0; i < static_cast<int>(N); ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (p.residual == Residual::kSE) {
        dz.template segment<3>(3 * i) = ev(ref[k] - pm::rotate(q, y[k]));
        H.template block<3, 4>(3 * i, 0) = jacobian_se(x, ev(y[k]), p.jacobian);
      } else {
        dz.template segment<3>(3 * i) = ev(y[k] - pm::rotate_inv(q, ref[k]));
        H.template block<3, 4>(3 * i, 0) = jacobian_es(x, ev(ref[k]), p.jacobian);
      }
      R.template block<3, 3>(3 * i, 3 * i) = sigma[k] * sigma[k] * Mat3::Identity();
    }
    const Eigen::Matrix<double, M, M> S = H * P * H.transpose() + R;
    const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::Matrix<double, 4, M> K = llt.solve(H * P).transpose();  // P Hᵀ S⁻¹ (P, S symmetric)
    const Vec4 x_new = x + K * dz;
    const Mat4 A = Mat4::Identity() - K * H;
    Mat4 P_new = A * P * A.transpose() + K * R * K.transpose();
    P_new = 0.5 * (P_new + P_new.transpose());
    if (!x_new.allFinite() || !P_new.allFinite()) return false;
    x = x_new;
    P = P_new;
    return true;
  }

  QuaternionKf kf_;
};

}  // namespace

ATTITUDE_PLUGIN_LIBRARY(Ekf)
