// Choukroun's quaternion Kalman filter: a LINEAR Kalman filter on the four quaternion components, the
// vector observations written as the pseudo-measurement H q = 0.
//
// Source: D. Choukroun, I. Y. Bar-Itzhack, Y. Oshman, "Novel quaternion Kalman filter", IEEE Trans.
// Aerospace and Electronic Systems 42(1), 2006, as summarised in the seed paper (Michel et al. 2015,
// section III, Algorithm 5; section IV: "the only parameters are noises of sensors"). The seed text is
// garbled in two places, implemented here as the filter's own derivation gives them: the covariance is
// propagated with the transition matrix, P⁻ = Φ P Φᵀ (the seed shows Ω P Ωᵀ), and the process noise is
// discussed below. Everything is re-derived in this project's convention (Hamilton product, scalar first,
// q = q_world_from_body, v_world = q ⊗ v_body ⊗ q*), so the signs below are checked, not copied.
//
// Notation: for a unit q = [q0, q_v], Ξ(q) = [−q_vᵀ; q0 I + [q_v]×] (4×3) so that q ⊗ [0, v] = Ξ(q) v,
// and C(p) the matrix of the right product, q ⊗ p = C(p) q. For unit q, Ξᵀ Ξ = I₃ and Ξ Ξᵀ = I₄ − q qᵀ.
//
// Time update (Algorithm 5).  q̇ = ½ q ⊗ [0, ω] = ½ Ω(ω) q with Ω(ω) = [[0, −ωᵀ], [ω, −[ω]×]], so over one
// step at constant rate
//     Φ = exp(½ Ω dt) = C(exp(ω dt)),   q⁻ = Φ q,   P⁻ = Φ P Φᵀ + Q,
// i.e. the right product by the exact rotation quaternion of the step. A gyro noise ε (per sample, σ_g per
// axis) adds ½ dt q ⊗ [0, ε] = ½ dt Ξ(q) ε, hence
//     process_noise: discrete    Q = (dt/2)² Ξ Σ_g Ξᵀ,  Σ_g = σ_g² I   (σ_g in rad/s per sample: the authors'
//                                benchmark, Q = dt²/4 Ξ Σ_g Ξᵀ; the step derived above)
//     process_noise: continuous  Q = ¼ Ξ Q_g Ξᵀ dt,     Q_g = ρ² I    (the seed paper's Algorithm 5: Q_g is a
//                                power spectral density, ρ = gyro_noise_density in rad/s/√Hz)
// The two agree when ρ² = σ_g² dt; the default ρ = 0.05 equals σ_g = 0.5 at 100 Hz, the benchmark's rate.
// (Choukroun et al.'s own text was not available here to check which of the two its Q_k is.)
//
// Measurement update (Algorithm 5).  For a body vector b and its reference r = R(q) b (both unit),
// r ⊗ q = q ⊗ b. Writing the left and right products of pure quaternions as matrices,
//     r ⊗ q − q ⊗ b = −2 H q = 0,   H = [[0, −dᵀ], [d, −[s]×]],   s = ½ (b + r),   d = ½ (b − r),
// a measurement LINEAR in q (the seed's H_a, H_m). A measured b̃ = b + v gives H(b̃) q = ½ q ⊗ [0, v] =
// ½ Ξ(q) v, so the pseudo-measurement's noise is
//     R = ¼ Ξ(q⁻) Σ Ξ(q⁻)ᵀ + λ I₄        (the seed's R̄; λ keeps the rank-3 matrix invertible)
// with Σ = σ² I for the normalised accelerometer (σ_a) and magnetometer (σ_m). Both pairs are stacked,
// H̄ = [H_m; H_a], R̄ = diag(R_m, R_a), and
//     K = P⁻ H̄ᵀ (H̄ P⁻ H̄ᵀ + R̄)⁻¹,   q = q⁻ − K H̄ q⁻  (then normalised),
//     P = (I − K H̄) P⁻ (I − K H̄)ᵀ + K R̄ Kᵀ   (Joseph form).
// The stacked form has a flaw this plugin documents rather than hides: H is antisymmetric, so the component
// of H q⁻ along q⁻ is identically zero and carries no information, yet R̄ gives it the variance λ alone
// while its row q̂⁻ᵀ H̃ = −(H̃ q̂⁻)ᵀ = −½ (Ξ (v − b × δθ))ᵀ is proportional to the data's noise v (and to the
// error). The filter therefore books s²/(16 λ) per step and per axis perpendicular to each vector
// (s = the data's normalised noise) of information that is not there, and reports a covariance that much
// too small: with λ = 1e-6 and phone-grade noise (s ≈ 0.01-0.02) this is comparable to the real
// information 1/σ² = 11, and the reported covariance is about a third too small (unit test). Option
// `pseudo_measurement: projected` uses the three rows Ξ(q⁻)ᵀ H per vector, noise (¼ σ² + λ) I₃, which drop
// exactly that component: the covariance is then consistent.
// References (ENU): r_a = [0, 0, 1]; r_m = the unit field given at initialize() (ATT_I_MAG_REF) or, by
// default, [0, cos δ, −sin δ] with the dip δ between the first accelerometer and magnetometer samples.
//
// The authors' benchmark (docs/benchmark-protocol.md §4 "Choukroun") is the default: σ_a = σ_m = 0.3 (normalised
// units), σ_g = 0.5 rad/s with the discrete process noise, λ = 1e-6, P₀ = 0.01 I₄. The seed paper's form
// is `process_noise: continuous` (with gyro_noise_density); both use the stacked pseudo-measurement.
//
// Output: the attitude and its 3×3 attitude-error covariance in rad², EARTH frame: q_true = [1, δφ/2] ⊗ q,
// so that q_true − q = ½ Ψ(q) δφ with Ψ(q) = [−q_vᵀ; q0 I − [q_v]×] ([0, v] ⊗ q = Ψ(q) v, ΨᵀΨ = I₃,
// Ψᵀ q = 0), hence δφ = 2 Ψᵀ (q_true − q) and cov(δφ) = 4 Ψᵀ P Ψ (the radial part of P, along q, carries
// no attitude). Its z-z entry is the heading variance. Conversely ATT_I_COVARIANCE C₀ gives
// P₀ = ¼ Ψ C₀ Ψᵀ + p0 q qᵀ, so C₀ = 4 p0 I₃ is exactly P₀ = p0 I₄.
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

#include <array>
#include <cmath>

namespace {

using namespace attitude;
using namespace attitude::pe;
using pm::Q;
using pm::V3;
using sdk::QuaternionKf;

enum class ProcessNoise : int { kDiscrete = 0, kContinuous = 1 };
enum class PseudoMeasurement : int { kStacked = 0, kProjected = 1 };

struct Params {
  double sigma_acc;           // normalised accelerometer noise (per axis, fraction of |a|)
  double sigma_mag;           // normalised magnetometer noise (per axis, fraction of |m|)
  double sigma_gyro;          // rad/s: gyro noise per sample (discrete process noise)
  double gyro_noise_density;  // rad/s/sqrt(Hz): gyro noise density (continuous process noise)
  double lambda;              // regularisation added to the pseudo-measurement covariance
  double p0;                  // initial variance of each quaternion component
  ProcessNoise process_noise;
  PseudoMeasurement pseudo_measurement;
};

// The pseudo-measurement matrix of one vector pair: H q = 0 when r = R(q) b (Algorithm 5's H_a, H_m).
inline Mat4 pair_matrix(const V3 &b, const V3 &r) {
  const V3 s = 0.5 * (b + r), d = 0.5 * (b - r);
  Mat4 h;
  h(0, 0) = 0.0;
  h.block<1, 3>(0, 1) = -Eigen::RowVector3d(d.x, d.y, d.z);
  h.block<3, 1>(1, 0) = Eigen::Vector3d(d.x, d.y, d.z);
  h.block<3, 3>(1, 1) = -skew(ev(s));
  return h;
}

class Choukroun {
 public:
  using Params = ::Params;

  static sdk::FilterInfo info() {
    return {"choukroun", "Choukroun quaternion Kalman filter", "1.0.0", "attitude",
            "Linear Kalman filter on the quaternion with the vector observations as the pseudo-measurement "
            "H q = 0 (Choukroun, Bar-Itzhack, Oshman, IEEE TAES 42(1) 2006; Michel et al. 2015 Algorithm 5). "
            "Defaults are the authors' benchmark: sigma_a = sigma_m = 0.3, sigma_g = 0.5, P0 = 0.01 I.",
            ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG | ATT_CAP_OUT_COVARIANCE |
                ATT_CAP_REALTIME_SAFE | ATT_CAP_DETERMINISTIC | ATT_CAP_FRAME_NED};
  }

  static sdk::ParamTable<Params> param_table() {
    return {
        sdk::real<Params>(1, "sigma_acc", &Params::sigma_acc, 0.3, 1e-6, 100.0, "",
                          "accelerometer noise per axis of the normalised vector (Sigma_a = sigma^2 I)",
                          sdk::kRuntime),
        sdk::real<Params>(2, "sigma_mag", &Params::sigma_mag, 0.3, 1e-6, 100.0, "",
                          "magnetometer noise per axis of the normalised vector (Sigma_m = sigma^2 I)",
                          sdk::kRuntime),
        sdk::real<Params>(3, "sigma_gyro", &Params::sigma_gyro, 0.5, 0.0, 100.0, "rad/s",
                          "gyro noise per axis and sample; discrete process noise Q = (dt/2)^2 Xi Sigma_g Xi^T",
                          sdk::kRuntime),
        sdk::enumeration<Params, ProcessNoise>(
            4, "process_noise", &Params::process_noise, ProcessNoise::kDiscrete, {"discrete", "continuous"},
            "Q = (dt/2)^2 Xi sigma_gyro^2 Xi^T (discrete: the benchmark) or Q = 1/4 Xi rho^2 Xi^T dt "
            "(continuous: the seed paper, rho = gyro_noise_density)",
            sdk::kRuntime),
        sdk::real<Params>(5, "gyro_noise_density", &Params::gyro_noise_density, 0.05, 0.0, 100.0,
                          "rad/s/sqrt(Hz)",
                          "gyro noise density rho of the continuous process noise (0.05 = sigma_gyro 0.5 at 100 Hz)",
                          sdk::kRuntime),
        sdk::real<Params>(6, "lambda", &Params::lambda, 1e-6, 0.0, 1.0, "",
                          "regularisation lambda I added to each pseudo-measurement covariance", sdk::kRuntime),
        sdk::real<Params>(7, "p0", &Params::p0, 0.01, 1e-12, 0.25, "",
                          "initial covariance P0 = p0 I4 of the quaternion (attitude variance 4 p0 rad^2 per axis)"),
        sdk::enumeration<Params, PseudoMeasurement>(
            8, "pseudo_measurement", &Params::pseudo_measurement, PseudoMeasurement::kStacked,
            {"stacked", "projected"},
            "4 rows per vector with R = 1/4 Xi Sigma Xi^T + lambda I (the seed paper and the benchmark), or the 3 "
            "rows Xi^T H without the component along q, which is identically zero (consistent covariance)",
            sdk::kRuntime),
    };
  }

  QuaternionKf::State state{};  // q, P, m_ref (saved and restored by the SDK)

  explicit Choukroun(const sdk::CreateContext &ctx) : kf_(ctx.world_frame) {}

  void initialize(const Params &p, const sdk::Init &init) { kf_.initialize(state, p.p0, init); }

  void update(const Params &p, const sdk::Sample &s, att_output &out) {
    const att_sample &r = *s.raw;
    const QuaternionKf::Inputs in = kf_.begin(state, p.p0, r, out);
    if (!in.proceed) return;
    Vec4 x = vec4(state.q);
    const Vec4 x_start = x;  // the attitude the step starts from: the gyro noise enters there (Ξ(q) ε)
    Eigen::Map<Mat4> P = QuaternionKf::covariance(state);

    // Time update: q⁻ = Φ q, P⁻ = Φ P Φᵀ + Q. Without a usable gyro the attitude is held (Φ = I) and the
    // gyro noise is still added.
    if (in.gyro_ok) {
      const Mat4 Phi = right_matrix(pm::exp_rotvec(s.dt * pm::v3(r.gyro)));
      x = Phi * x;
      P = Phi * P * Phi.transpose();
    }
    x.normalize();  // Φ is orthogonal: only rounding
    const double qvar = p.process_noise == ProcessNoise::kDiscrete
                            ? 0.25 * s.dt * s.dt * p.sigma_gyro * p.sigma_gyro
                            : 0.25 * s.dt * p.gyro_noise_density * p.gyro_noise_density;
    // ¼ Ξ(q) Σ Ξ(q)ᵀ = ¼ σ² (I − q qᵀ) with q the step's starting attitude, as derived in the header (and as
    // the authors' benchmark computes it: with Ξ(q⁻) instead, seven of its 84 development recordings, all
    // running ones, move by 0.15-0.46°).
    if (std::isfinite(qvar)) P += qvar * (Mat4::Identity() - x_start * x_start.transpose());
    QuaternionKf::cap(P);

    // Measurement update with whichever vector pairs are usable.
    const bool corrected = QuaternionKf::correct_vectors(
        state, r, in, p.sigma_acc, p.sigma_mag,
        [&](const auto &b, const auto &ref, const auto &sigma) { return correct(p, x, P, b, ref, sigma); });
    kf_.finish(state, p.p0, x, in, corrected, out);
  }

 private:
  // Kalman measurement update with N vector pairs (b body, r reference, sigma), stacked or projected
  // (see PseudoMeasurement): returns false, state untouched, if the innovation covariance is not positive
  // definite or the result is not finite.
  template <std::size_t N>
  static bool correct(const Params &p, Vec4 &x, Eigen::Map<Mat4> &P, const std::array<V3, N> &b,
                      const std::array<V3, N> &r, const std::array<double, N> &sigma) {
    if (p.pseudo_measurement == PseudoMeasurement::kProjected) return correct_rows<N, 3>(p, x, P, b, r, sigma);
    return correct_rows<N, 4>(p, x, P, b, r, sigma);
  }

  template <std::size_t N, int ROWS>
  static bool correct_rows(const Params &p, Vec4 &x, Eigen::Map<Mat4> &P, const std::array<V3, N> &b,
                           const std::array<V3, N> &r, const std::array<double, N> &sigma) {
    constexpr int M = ROWS * static_cast<int>(N);
    Eigen::Matrix<double, M, 4> H;
    Eigen::Matrix<double, M, M> R = Eigen::Matrix<double, M, M>::Zero();
    const Vec4 xn = x / x.norm();
    const Mat43 X = xi(quat(xn));
    for (int i = 0; i < static_cast<int>(N); ++i) {
      const auto k = static_cast<std::size_t>(i);
      const Mat4 Hi = pair_matrix(b[k], r[k]);
      const double v = 0.25 * sigma[k] * sigma[k];
      if constexpr (ROWS == 4) {  // stacked: R = ¼ σ² Ξ Ξᵀ + λ I = ¼ σ² (I − q qᵀ) + λ I
        H.template block<4, 4>(4 * i, 0) = Hi;
        R.template block<4, 4>(4 * i, 4 * i) = v * (Mat4::Identity() - xn * xn.transpose()) + p.lambda * Mat4::Identity();
      } else {  // projected: Ξᵀ H, noise Ξᵀ (½ Ξ v) = ½ v
        H.template block<3, 4>(3 * i, 0) = X.transpose() * Hi;
        R.template block<3, 3>(3 * i, 3 * i) = (v + p.lambda) * Mat3::Identity();
      }
    }
    const Eigen::Matrix<double, M, M> S = H * P * H.transpose() + R;
    const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::Matrix<double, 4, M> K = llt.solve(H * P).transpose();  // P Hᵀ S⁻¹ (P, S symmetric)
    const Vec4 x_new = x - K * (H * x);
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

ATTITUDE_PLUGIN_LIBRARY(Choukroun)
