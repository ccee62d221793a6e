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
#include <attitude/plugin_math.hpp>
#include <attitude/plugin_sdk.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>

namespace {

using namespace attitude;
using pm::Q;
using pm::V3;
using Vec3 = Eigen::Matrix<double, 3, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Mat43 = Eigen::Matrix<double, 4, 3>;
using Mat34 = Eigen::Matrix<double, 3, 4>;
using Mat3 = Eigen::Matrix<double, 3, 3>;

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

constexpr double kMaxTrace = 1.0;  // trace of the covariance of a uniformly random unit quaternion

inline Vec4 vec4(const Q &q) { return Vec4(q.w, q.x, q.y, q.z); }
inline Q quat(const Vec4 &v) { return {v[0], v[1], v[2], v[3]}; }
inline Vec3 ev(const V3 &v) { return Vec3(v.x, v.y, v.z); }
inline Mat3 skew(const Vec3 &v) {
  Mat3 m;
  m << 0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0;
  return m;
}
// q ⊗ p = C(p) q.
inline Mat4 right_matrix(const Q &p) {
  Mat4 m;
  m << p.w, -p.x, -p.y, -p.z,  //
      p.x, p.w, p.z, -p.y,     //
      p.y, -p.z, p.w, p.x,     //
      p.z, p.y, -p.x, p.w;
  return m;
}
// [0, v] ⊗ q = Ψ(q) v.
inline Mat43 psi(const Q &q) {
  Mat43 m;
  m << -q.x, -q.y, -q.z,  //
      q.w, q.z, -q.y,     //
      -q.z, q.w, q.x,     //
      q.y, -q.x, q.w;
  return m;
}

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

// Finite, positive semi-definite (to rounding) and not beyond the meaningful size.
inline bool healthy(const Mat4 &P) {
  if (!P.allFinite()) return false;
  const double tr = P.trace();
  if (!(tr > 0.0) || tr > 1.0001 * kMaxTrace) return false;
  const Eigen::LLT<Mat4> llt(P + (1e-12 * tr) * Mat4::Identity());
  return llt.info() == Eigen::Success;
}

// The unit earth-field direction [0, cos(dip), -sin(dip)] (ENU) with the dip between a and m.
inline V3 dip_reference(V3 a, V3 m) {
  const double s = std::clamp(-pm::dot(pm::normalized(a), pm::normalized(m)), -1.0, 1.0);  // sin(dip)
  return {0.0, std::sqrt(1.0 - s * s), -s};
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

  // Everything that evolves (trivially copyable: the SDK saves and restores it).
  struct State {
    Q q;                       // q_enu_from_body, unit
    std::array<double, 16> P;  // 4x4 quaternion covariance, column-major
    V3 m_ref;                  // unit earth-field direction, ENU
    bool has_attitude;
    bool has_mag_ref;
  } state{};

  explicit Ekf(const sdk::CreateContext &ctx) : frame_(ctx.world_frame) {}

  void initialize(const Params &p, const sdk::Init &init) {
    state = State{};
    init_ = init;
    if (init.has_mag_ref) {
      V3 m = pm::normalized(pm::v3(init.mag_ref));
      if (frame_ == ATT_FRAME_NED) m = pm::rotate(pm::conj(pm::q_ned_from_enu()), m);
      state.m_ref = m;
      state.has_mag_ref = true;
    }
    if (init.has_attitude) start(p, to_enu(pm::q4(init.q0)));
  }

  void update(const Params &p, const sdk::Sample &s, att_output &out) {
    const att_sample &r = *s.raw;
    const bool gyro_ok = sdk::usable_gyro(r) && std::isfinite(sdk::norm3(r.gyro));
    const bool acc_ok = sdk::usable(r, ATT_S_ACCEL, r.accel);
    const bool mag_ok = sdk::usable(r, ATT_S_MAG, r.mag);
    out.status = sdk::skipped_bits(gyro_ok, acc_ok, mag_ok);

    if (!state.has_attitude) {
      // First attitude from the first accelerometer + magnetometer sample (TRIAD), or from the accelerometer
      // alone when the stream carries no magnetometer at all.
      Q q0;
      const bool ok = (acc_ok && mag_ok) ? pm::triad(pm::v3(r.accel), pm::v3(r.mag), ATT_FRAME_ENU, q0)
                      : (acc_ok && !(r.valid & ATT_S_MAG)) ? pm::tilt(pm::v3(r.accel), ATT_FRAME_ENU, q0)
                                                          : false;
      if (!ok) {
        out.status |= ATT_ST_UNINITIALIZED;
        return;
      }
      start(p, q0);
      if (acc_ok && mag_ok && !state.has_mag_ref) set_mag_ref(pm::v3(r.accel), pm::v3(r.mag));
      write(out);
      return;
    }
    if (acc_ok && mag_ok && !state.has_mag_ref) set_mag_ref(pm::v3(r.accel), pm::v3(r.mag));
    const bool use_mag = mag_ok && state.has_mag_ref;
    if (mag_ok && !use_mag) out.status |= ATT_ST_MAG_SKIPPED;  // no reference field yet

    Vec4 x = vec4(state.q);
    Eigen::Map<Mat4> P(state.P.data());

    // Prediction: q⁻ = F q, P⁻ = F P Fᵀ + Q. Without a usable gyro the attitude is held (F = I) and the
    // gyro noise is still added.
    const double qvar = 0.25 * s.dt * s.dt * p.sigma_gyro * p.sigma_gyro;
    const Mat4 Qn = std::isfinite(qvar) ? Mat4(qvar * (Mat4::Identity() - x * x.transpose())) : Mat4::Zero();
    if (gyro_ok) {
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
    const double tr = P.trace();
    if (tr > kMaxTrace) P *= kMaxTrace / tr;

    // Measurement update with whichever vectors are usable (magnetometer rows first, as in the benchmark).
    bool corrected = true;
    const V3 up{0.0, 0.0, 1.0};
    if (acc_ok && use_mag) {
      corrected = correct<2>(p, x, P, {pm::normalized(pm::v3(r.mag)), pm::normalized(pm::v3(r.accel))},
                             {state.m_ref, up}, {p.sigma_mag, p.sigma_acc});
    } else if (acc_ok) {
      corrected = correct<1>(p, x, P, {pm::normalized(pm::v3(r.accel))}, {up}, {p.sigma_acc});
    } else if (use_mag) {
      corrected = correct<1>(p, x, P, {pm::normalized(pm::v3(r.mag))}, {state.m_ref}, {p.sigma_mag});
    }
    if (!corrected)
      out.status |= sdk::bit_if(acc_ok, ATT_ST_ACCEL_REJECTED) | sdk::bit_if(use_mag, ATT_ST_MAG_REJECTED);

    const double n = x.norm();
    if (std::isfinite(n) && n > 1e-6) state.q = quat(x / n);
    if (!healthy(P)) {
      P = p.p0 * Mat4::Identity();
      out.status |= ATT_ST_RECOVERED;
    }
    write(out);
  }

 private:
  // EKF measurement update with N stacked vectors (y body, ref earth, sigma): returns false, state
  // untouched, if the innovation covariance is not positive definite or the result is not finite.
  template <int N>
  static bool correct(const Params &p, Vec4 &x, Eigen::Map<Mat4> &P, const std::array<V3, N> &y,
                      const std::array<V3, N> &ref, const std::array<double, N> &sigma) {
    constexpr int M = 3 * N;
    Eigen::Matrix<double, M, 4> H;
    Eigen::Matrix<double, M, 1> dz;
    Eigen::Matrix<double, M, M> R = Eigen::Matrix<double, M, M>::Zero();
    const Q q = quat(x.normalized());  // the rotation of q- (normalised: the benchmark's quatrotate normalises)
    for (int i = 0; i < N; ++i) {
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

  void start(const Params &p, const Q &q) {
    state.q = pm::normalized(q);
    Eigen::Map<Mat4> P(state.P.data());
    P = p.p0 * Mat4::Identity();
    if (init_.has_covariance) {
      Mat3 c = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(init_.cov0.data());
      if (frame_ == ATT_FRAME_NED) c = ned_from_enu().transpose() * c * ned_from_enu();
      const Mat43 S = psi(state.q);
      const Vec4 x = vec4(state.q);
      const Mat4 P_init = 0.25 * S * (0.5 * (c + c.transpose())) * S.transpose() + p.p0 * x * x.transpose();
      if (healthy(P_init)) P = P_init;
    }
    state.has_attitude = true;
  }

  void set_mag_ref(const V3 &a, const V3 &m) {
    state.m_ref = dip_reference(a, m);
    state.has_mag_ref = true;
  }

  static Mat3 ned_from_enu() {
    Mat3 m;
    m << 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0;
    return m;
  }
  Q to_enu(const Q &q) const { return frame_ == ATT_FRAME_NED ? pm::conj(pm::q_ned_from_enu()) * q : q; }
  Q from_enu(const Q &q) const { return frame_ == ATT_FRAME_NED ? pm::q_ned_from_enu() * q : q; }

  void write(att_output &out) const {
    out.q = pm::to_att(from_enu(state.q));
    out.valid = ATT_O_ATTITUDE;
    const Mat43 S = psi(state.q);
    Mat3 c = 4.0 * S.transpose() * Eigen::Map<const Mat4>(state.P.data()) * S;  // earth-frame δφ, rad²
    if (frame_ == ATT_FRAME_NED) c = ned_from_enu() * c * ned_from_enu().transpose();
    c = 0.5 * (c + c.transpose());
    if (c.allFinite()) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(out.cov) = c;
      out.valid |= ATT_O_COVARIANCE;
    }
  }

  uint32_t frame_;
  sdk::Init init_{};
};

}  // namespace

ATTITUDE_PLUGIN_LIBRARY(Ekf)
