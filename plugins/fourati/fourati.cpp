// Fourati's complementary filter: gyro integration corrected by a Levenberg-Marquardt step on the
// accelerometer and magnetometer directions. No gyro-bias estimate (the paper has none).
//
// Source: H. Fourati, N. Manamanni, L. Afilal, Y. Handrich, "A nonlinear filtering approach for the attitude
// and dynamic body acceleration estimation based on inertial and magnetic sensors: bio-logging application",
// IEEE Sensors J. 11(1), 2011 (its measurement model ŷ(q), Levenberg-Marquardt gain and complementary
// filter; the paper's own text was not at hand, so no equation numbers are cited), as written in the seed
// paper (Michel et al. 2015, section III, Algorithm 3) with the gain rule of its sections III and IV. Per
// sample, with q the estimate after the previous sample (the seed's q̂_{t-1}):
//
//   â = q* ⊗ a_ref ⊗ q,  m̂ = q* ⊗ m_ref ⊗ q                 estimated directions, body frame
//   ε = y - ŷ,  y = [a; m], ŷ = [â; m̂]                       a, m normalised
//   X = -2 [[â]x [m̂]x]^T = 2 [k_acc [â]x; k_mag [m̂]x]      6x3 (k_acc = k_mag = 1 in the paper)
//   K = (X^T X + λ I)^-1 X^T,  λ = 1e-5                       Levenberg-Marquardt gain
//   q_e = [1; K ε]                                            error quaternion
//   q̇ = ½ q ⊗ [0; ω] + β q ⊗ [0; K ε]                       integrated as q <- norm(q + q̇ dt)
//
// Sign of X: the seed paper's extraction shows the transpose, X = -2[[â]x [m̂]x]^T, which is +2[[â]x; [m̂]x]
// because [v]x^T = -[v]x. That is the Jacobian of ŷ(q ⊗ [1; v]) = ŷ + 2[ŷ]x v with respect to the
// body-frame increment v, so K ε is the Gauss-Newton / Levenberg-Marquardt step that moves ŷ onto y, and
// q ⊗ q_e is the corrected attitude. (Without the transpose the step points the other way and the filter
// diverges.) The authors' benchmark writes the same gain as Δ = 2[Ka[â]x; Km[m̂]x]^T, dq = (ΔΔ^T+λI)^-1 Δ ε.
//
// The update law: the seed paper's extraction "q̇ = ½ q ⊗ ω ⊗ β q_e" is garbled; read literally as a product
// it would scale the correction by the rotation rate (no correction at all when the device is still), which
// contradicts the complementary structure of Fourati's filter (accelerometer and magnetometer correct the
// gyro's low frequencies). This plugin implements the complementary form q̇ = ½ q ⊗ ω_q + β q ⊗ [0; Kε]: the
// LM increment q_e acts as a body-frame rate 2β Kε (its scalar part 1 is the identity and only rescales q,
// which the normalisation removes). It is also exactly the authors' benchmark (QFourati). For small errors
// the correction is a first-order loop of rate β: the attitude error decays as exp(-β t).
//
// Gain (seed paper sections III and IV, from Fourati's recommendation): β = 5 /s when |‖a‖ - g| < 0.03 and
// β = 0.5 /s otherwise. The papers give no unit for 0.03; the seed paper's accelerometer is in m/s², so the
// threshold is 0.03 m/s² here (`acc_norm_threshold`; 0.294 m/s² reproduces the reading "0.03 g"). β is a rate
// (1/s) because it multiplies a quaternion increment inside q̇.
//
// The benchmark's variant (docs/benchmark-protocol.md §4, "QFourati"): beta_mode = constant, beta = 0.3,
// k_acc = 2, k_mag = 1; "FouratiExtacc" adds acc_gate_threshold = 0.5 (k_acc := 0 when |‖a‖ - g| > 0.5).
//
// References: gravity a_ref = [0, 0, 1] (ENU, +g up at rest), g = init.gravity or the norm of the first
// usable accelerometer sample. Earth field m_ref: the unit vector of init.mag_ref when given (which is
// [0, cos(inc), -sin(inc)] for a field without east component), otherwise [0, cos(inc), -sin(inc)] with the
// inclination inc measured between the first accelerometer and magnetometer pair (the seed paper's "E m used by
// Fourati", built from the inclination alone). The filter runs in ENU; NED output is the exact rotation of it.
#include <attitude/plugin_frame.hpp>
#include <attitude/plugin_math.hpp>
#include <attitude/plugin_sdk.hpp>

namespace {

using namespace attitude;
using pm::Q;
using pm::V3;

enum class BetaMode : int { kAdaptive = 0, kConstant = 1 };

struct Params {
  BetaMode beta_mode;         // adaptive (paper) or constant (benchmark)
  double beta;                // 1/s: the gain in constant mode
  double beta_high;           // 1/s: adaptive gain when |‖a‖ - g| < acc_norm_threshold
  double beta_low;            // 1/s: adaptive gain otherwise
  double acc_norm_threshold;  // m/s²: quasi-static test of the adaptive gain
  double k_acc;               // weight of the accelerometer rows of X
  double k_mag;               // weight of the magnetometer rows of X
  double lambda;              // Levenberg-Marquardt damping
  double acc_gate_threshold;  // m/s²: k_acc := 0 when |‖a‖ - g| exceeds it; 0 = never
};

// x = M^-1 r for a symmetric positive definite 3x3 M (adjugate / determinant); false if singular.
inline bool solve_spd3(const double m[3][3], const V3 &r, V3 &x) {
  const double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
  const double c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
  const double c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
  const double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
  if (!(det > 0.0) || !std::isfinite(det)) return false;
  const double c11 = m[0][0] * m[2][2] - m[0][2] * m[2][0];
  const double c12 = m[0][2] * m[1][0] - m[0][0] * m[1][2];
  const double c22 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
  // M symmetric: the adjugate is symmetric too.
  x = {(c00 * r.x + c01 * r.y + c02 * r.z) / det, (c01 * r.x + c11 * r.y + c12 * r.z) / det,
       (c02 * r.x + c12 * r.y + c22 * r.z) / det};
  return pm::finite(x);
}

class Fourati {
 public:
  using Params = ::Params;

  static sdk::FilterInfo info() {
    return {"fourati", "Fourati complementary filter (Levenberg-Marquardt)", "1.0.0", "attitude",
            "Complementary filter of Fourati et al. 2011 (IEEE Sensors J.): gyro integration corrected by a "
            "Levenberg-Marquardt step on the accelerometer and magnetometer directions, with the adaptive gain "
            "of Michel et al. 2015 (beta 5 /s when |‖a‖-g| < 0.03 m/s², else 0.5 /s); the authors' benchmark "
            "variant (constant beta 0.3, Ka 2, Km 1, optional accelerometer gate) by parameters.",
            ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG | ATT_CAP_REALTIME_SAFE |
                ATT_CAP_DETERMINISTIC | ATT_CAP_FRAME_NED};
  }

  static sdk::ParamTable<Params> param_table() {
    return {
        sdk::enumeration<Params, BetaMode>(1, "beta_mode", &Params::beta_mode, BetaMode::kAdaptive,
                                           {"adaptive", "constant"},
                                           "gain rule: adaptive (paper: beta_high when quasi-static, else "
                                           "beta_low) or constant (benchmark: beta)",
                                           sdk::kRuntime),
        sdk::real<Params>(2, "beta", &Params::beta, 0.3, 0.0, 100.0, "1/s",
                          "correction rate in constant mode (the benchmark's 0.3)", sdk::kRuntime),
        sdk::real<Params>(3, "beta_high", &Params::beta_high, 5.0, 0.0, 100.0, "1/s",
                          "adaptive mode: correction rate when |‖a‖ - g| < acc_norm_threshold", sdk::kRuntime),
        sdk::real<Params>(4, "beta_low", &Params::beta_low, 0.5, 0.0, 100.0, "1/s",
                          "adaptive mode: correction rate otherwise", sdk::kRuntime),
        sdk::real<Params>(5, "acc_norm_threshold", &Params::acc_norm_threshold, 0.03, 0.0, 100.0, "m/s^2",
                          "adaptive mode: |‖a‖ - g| below this counts as quasi-static", sdk::kRuntime),
        sdk::real<Params>(6, "k_acc", &Params::k_acc, 1.0, 0.0, 100.0, "",
                          "weight of the accelerometer rows of X (paper 1, benchmark Ka = 2)", sdk::kRuntime),
        sdk::real<Params>(7, "k_mag", &Params::k_mag, 1.0, 0.0, 100.0, "",
                          "weight of the magnetometer rows of X (paper 1, benchmark Km = 1)", sdk::kRuntime),
        sdk::real<Params>(8, "lambda", &Params::lambda, 1e-5, 1e-12, 1.0, "",
                          "Levenberg-Marquardt damping added to X^T X", sdk::kRuntime),
        sdk::real<Params>(9, "acc_gate_threshold", &Params::acc_gate_threshold, 0.0, 0.0, 100.0, "m/s^2",
                          "k_acc := 0 when |‖a‖ - g| exceeds this (benchmark FouratiExtacc: 0.5); 0 = never",
                          sdk::kRuntime),
    };
  }

  // Everything that evolves; saved and restored by the state extension.
  struct State {
    Q q;         // q_enu_from_body
    V3 m_ref;    // unit earth-field direction, ENU
    double g;    // m/s²: gravity magnitude for the norm tests
    bool has_attitude;
    bool has_mag_ref;
    bool has_gravity;
  } state{};

  explicit Fourati(const sdk::CreateContext &ctx) : world_(ctx.world_frame) {}

  void initialize(const Params &, const sdk::Init &init) {
    state = State{};
    if (init.has_attitude) {
      state.q = world_.to_enu(pm::q4(init.q0));
      state.has_attitude = true;
    }
    if (init.has_mag_ref) {
      state.m_ref = world_.to_enu(pm::normalized(pm::v3(init.mag_ref)));
      state.has_mag_ref = true;
    }
    if (init.has_gravity) {
      state.g = init.gravity;
      state.has_gravity = true;
    }
  }

  void update(const Params &p, const sdk::Sample &s, att_output &out) {
    const att_sample &r = *s.raw;
    const bool gyro_ok = sdk::usable_gyro(r);
    const bool acc_ok = sdk::usable(r, ATT_S_ACCEL, r.accel);
    const bool mag_ok = sdk::usable(r, ATT_S_MAG, r.mag);
    out.status = sdk::skipped_bits(gyro_ok, acc_ok, mag_ok);
    if (acc_ok && !state.has_gravity) {
      state.g = sdk::norm3(r.accel);  // gravity from the first usable accelerometer sample
      state.has_gravity = true;
    }
    if (acc_ok && mag_ok && !state.has_mag_ref) {
      // No reference given: [0, cos(inc), -sin(inc)] with the inclination of the first a, m pair, which does
      // not depend on the (possibly wrong) current estimate.
      state.m_ref = pm::dip_reference(pm::v3(r.accel), pm::v3(r.mag));
      state.has_mag_ref = true;
    }
    if (!state.has_attitude) {
      // Initial attitude from the first accelerometer + magnetometer sample (TRIAD), or from the
      // accelerometer alone when the sample carries no magnetometer at all (IMU use).
      if (!pm::first_attitude(r, acc_ok, mag_ok, ATT_FRAME_ENU, state.q)) {
        out.status |= ATT_ST_UNINITIALIZED;
        return;
      }
      state.has_attitude = true;
      write(out);
      return;
    }

    // Gain rule and accelerometer gate, from |‖a‖ - g|.
    const double dev = acc_ok ? std::fabs(sdk::norm3(r.accel) - state.g) : INFINITY;
    double beta = p.beta;
    if (p.beta_mode == BetaMode::kAdaptive) beta = dev < p.acc_norm_threshold ? p.beta_high : p.beta_low;
    double k_acc = p.k_acc;
    if (acc_ok && p.acc_gate_threshold > 0.0 && dev > p.acc_gate_threshold) {
      k_acc = 0.0;
      out.status |= ATT_ST_ACCEL_REJECTED;
    }
    const bool use_acc = acc_ok && k_acc > 0.0;
    const bool use_mag = mag_ok && state.has_mag_ref && p.k_mag > 0.0;
    if (mag_ok && !state.has_mag_ref) out.status |= ATT_ST_MAG_SKIPPED;  // no field reference yet

    // Levenberg-Marquardt step dq = (X^T X + λI)^-1 X^T ε with X = 2[k_acc[â]x; k_mag[m̂]x]. For a unit p,
    // [p]x^T [p]x = I - p p^T and [p]x^T e = e x p, so X^T X = 4 Σ k² (I - p p^T), X^T ε = 2 Σ k (ε_p x p).
    V3 dq{};
    if (use_acc || use_mag) {
      double m[3][3] = {{p.lambda, 0.0, 0.0}, {0.0, p.lambda, 0.0}, {0.0, 0.0, p.lambda}};
      V3 rhs{};
      auto add = [&](const V3 &est, const V3 &meas, double k) {
        const double e[3] = {est.x, est.y, est.z};
        const double w = 4.0 * k * k;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) m[i][j] += w * ((i == j ? 1.0 : 0.0) - e[i] * e[j]);
        rhs = rhs + (2.0 * k) * pm::cross(meas - est, est);
      };
      if (use_acc) add(pm::rotate_inv(state.q, V3{0.0, 0.0, 1.0}), pm::normalized(pm::v3(r.accel)), k_acc);
      if (use_mag) add(pm::rotate_inv(state.q, state.m_ref), pm::normalized(pm::v3(r.mag)), p.k_mag);
      if (!solve_spd3(m, rhs, dq)) dq = V3{};
    }

    // q̇ = ½ q ⊗ [0; ω] + β q ⊗ [0; dq], Euler step, normalised. Without a usable gyro the rate is zero.
    const V3 omega = gyro_ok ? pm::v3(r.gyro) : V3{};
    const V3 rate = 0.5 * omega + beta * dq;
    state.q = pm::normalized(state.q + s.dt * (state.q * pm::pure(rate)));
    write(out);
  }

 private:
  void write(att_output &out) const {
    out.q = pm::to_att(world_.from_enu(state.q));
    out.valid = ATT_O_ATTITUDE;
  }

  sdk::WorldFrame world_;
};

}  // namespace

ATTITUDE_PLUGIN_LIBRARY(Fourati)
