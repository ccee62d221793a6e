// Multiplicative (error-state) extended Kalman filter with the gyro bias in the state, in the style of
// Android's open-source sensor fusion (AOSP frameworks/native/services/sensorservice/Fusion.cpp, Apache-2.0,
// studied for its behaviour only: see docs/peers.md §2.6).
//
// Sources:
//   [M03] F. L. Markley, "Attitude error representations for Kalman filtering", J. Guidance, Control, and
//         Dynamics 26(2), 2003, 311-317: the global attitude is a unit quaternion, the Kalman filter estimates
//         a three-component attitude error about it (here the rotation vector), and after every measurement
//         update the error estimate is moved into the quaternion and reset to zero ("reset"), so that the
//         quaternion stays unit without any normalisation constraint inside the filter.
//   [MC14] F. L. Markley, J. L. Crassidis, "Fundamentals of Spacecraft Attitude Determination and Control",
//         Springer 2014, ch. 6 (the MEKF with gyro bias): gyro model ω_m = ω + b + η_v, ḃ = η_u, the
//         closed-form propagation of the quaternion and of the error-state transition matrix Φ over one step
//         with the rate held constant, and the discrete process noise of the angle-random-walk / rate-random-
//         walk gyro model (Farrenkopf's form):
//             Q = [ (σ_v² Δt + ⅓ σ_u² Δt³) I₃    −½ σ_u² Δt² I₃ ]
//                 [ −½ σ_u² Δt² I₃               σ_u² Δt I₃    ].
//   Equation numbers of [M03] and [MC14] could not be checked against the texts while writing this file, so
//   none is quoted; every equation used is written out below instead, with its derivation where this file
//   departs from the book (the error is put on the world side, see "Error state").
//
// Conventions: Hamilton, scalar first, q = q_world_from_body (v_world = R(q) v_body), ENU world; NED is the
// exact rotation of the ENU filter's input and output. Units SI, magnetometer in uT.
//
// Error state (6): δx = [δθ; δb], with the true attitude q = exp(δθ) ⊗ q̂ (exp of a rotation vector, i.e.
// R = exp([δθ]×) R̂) and the true bias b = b̂ + δb (body frame, rad/s). [MC14] puts the error on the body
// side (in its product convention, δq ⊗ q̂ is q̂ ⊗ δq in Hamilton's): the two are the same filter to first
// order (δθ_world = R̂ δθ_body); the world side is used here because the reported covariance is, by this
// project's convention, the world-frame attitude-error covariance (so ATT_O_COVARIANCE is exactly the
// attitude block of P, rad²), because gravity then only observes δθ_x, δθ_y and the heading is δθ_z.
//
// Prediction over one step Δt with ω̂ = ω_m − b̂ held constant:
//   q̂⁺ = q̂ ⊗ exp(ω̂ Δt)                                   (closed form: [cos(|ω̂|Δt/2), sin(|ω̂|Δt/2) ω̂/|ω̂|])
//   Error dynamics: d/dt (R R̂ᵀ) = R [ω − ω̂]× R̂ᵀ ⇒ δθ̇ = −R̂(t) (δb + η_v), δḃ = η_u, so
//   Φ = [ I₃   −R̂ₖ Γ ]     Γ = ∫₀^Δt exp([ω̂]× s) ds = Δt I + (1 − cos θ)/|ω̂|² [ω̂]× + (θ − sin θ)/|ω̂|³ [ω̂]×²,
//       [ 0    I₃    ]     θ = |ω̂| Δt  (closed form; series in θ below 1e-2)
//   Q (the body-frame Farrenkopf Q above, turned to the world side by R̂):
//       Q₁₁ = (σ_v² Δt + ⅓ σ_u² Δt³) I₃,  Q₁₂ = −½ σ_u² Δt R̂ₖ Γ  (= −½ σ_u² Δt² R̂ₖ at ω̂ = 0),  Q₂₂ = σ_u² Δt I₃,
//       positive semi-definite for any ω̂ since ‖Γ‖ ≤ Δt and (σ_v² Δt + ⅓ σ_u² Δt³) σ_u² Δt ≥ (½ σ_u² Δt²)².
//   P⁺ = Φ P Φᵀ + Q.
//   A sample without a usable gyro propagates with the last gyro reading for at most `gyro_hold` seconds (the
//   reading of a rate sensor holds until the next one: multi-rate streams), then with ω̂ = 0.
//
// Accelerometer update (rows δθ_x, δθ_y): the measured direction â = a/|a| is the body-frame up direction, so
// exp([δθ]×) v = e_z with v = R̂ â. The residual is the rotation vector taking v to e_z, tilt part only:
//   z = atan2(|v_xy|, v_z) (v_y, −v_x)/|v_xy|   (exact: no small-angle saturation, so a 90° error is one
//                                               residual of 90°),   H = [I₂ 0₂ₓ₄],
// whose first-order form is z ≈ (v_y, −v_x) = H δθ. The noise is that of a unit vector, σ = σ_a,eff/|a| (rad)
// per axis, with the accelerometer noise σ_a inflated as |a| departs from gravity g (external acceleration):
//   android:  σ_a,eff = σ_a · exp(c √| |a| − g |)        (Fusion.cpp's form; c = 1/√(m/s²) there)
//   additive: σ_a,eff = √(σ_a² + (k (|a| − g))²)         (an external acceleration of size e changes |a| by up
//                                                        to e and tilts â by up to e/|a|: k ≈ 1)
//   none:     σ_a,eff = σ_a.
// (With acc_lowpass the residual and |a| are those of the low-passed specific force, see below.) The sample is
// rejected (ATT_ST_ACCEL_REJECTED) near free fall (|a| < acc_free_fall · g), when | |a| − g | > acc_norm_gate
// (default 100 m/s², beyond a phone accelerometer's range), or when its noise overflows.
//
// Magnetometer update (9-axis mode; heading only): with up = R̂ᵀ e_z the estimated up direction, the horizontal
// field is north = up × (m × up), in the world frame the horizontal part of h = R̂ m. The residual is its heading
// relative to the reference field's (0 = magnetic north, or the declination of init.mag_ref):
//   z = atan2(h_x, h_y) − atan2(r_e, r_n),  H = [ −r_u r_e/r_h², −r_u r_n/r_h², 1, 0, 0, 0 ]
// (r = reference field, world; r_h its horizontal norm). The tilt columns of H are the first-order effect of a
// tilt error on the heading measured in the estimated frame (tan(dip) per radian about north): they enter S
// and the heading gain, but the gain's tilt rows are zeroed and its bias rows projected on the body up axis
// (a suboptimal gain, kept consistent by the Joseph form below), so the magnetometer never moves the
// inclination, not even through the bias (`mag_heading_only`, default on; off = the optimal gain). Noise:
// σ_ψ = σ_m / |h_xy| (rad). Gates (ATT_ST_MAG_REJECTED): |m| outside [mag_norm_min, mag_norm_max] (Android:
// 10-100 uT), m within mag_min_angle of the (estimated) vertical, and, if set, |z| > gate · √S.
//
// Kalman update (both): S = H P Hᵀ + R, K = P Hᵀ S⁻¹ (then masked as above), δx̂ = K z,
//   P = (I − K H) P (I − K H)ᵀ + K R Kᵀ (Joseph form: valid for any gain, symmetric PSD under rounding),
//   reset [M03]: q̂ ← exp(δθ̂) ⊗ q̂, b̂ ← b̂ + δb̂, δx̂ ← 0 (the covariance's reset Jacobian I − ½[δθ̂]× is taken
//   as I, as usual at first order). The accelerometer is processed before the magnetometer within a sample.
//
// Initialisation: initialize()'s attitude (ATT_I_ATTITUDE), gyro bias (ATT_I_GYRO_BIAS) and attitude
// covariance (ATT_I_COVARIANCE, world frame, must be symmetric positive definite) when given; else TRIAD from
// the first accelerometer + in-gate magnetometer sample (9-axis; turned to true north by init.mag_ref's
// declination when given), or the tilt from the accelerometer alone (6-axis, or no usable magnetometer: then
// the heading variance is that of a uniform heading, π²/3, so the first magnetometer update sets it). The
// reference field is init.mag_ref, else the mean over the first `mag_ref_window` seconds of the accepted
// magnetometer samples seen in the estimated frame, (0, |h_xy|, h_z). Gravity is init.gravity, else the
// `gravity` parameter, else (0) the norm of the first accelerometer sample within [0.5, 2] × 9.80665 m/s²
// (until then 9.80665).
//
// Additions beyond Android's filter (each a parameter; the plain MEKF is acc_lowpass = zaru_noise =
// bias_max_rate = mag_inflation = lost_sigma = 0):
//   acc_lowpass    the tilt residual is taken from the specific force low-passed in the (estimated) world
//                  frame, a_lp ← a_lp + (1 − e^(−Δt/τ)) (R̂ a − a_lp), rotated with every reset like the
//                  estimate's world frame. External accelerations integrate to a bounded velocity, so their
//                  world-frame mean vanishes (the idea of VQF: D. Laidig, T. Seel, "VQF: Highly accurate IMU
//                  orientation estimation with bias estimation and magnetic disturbance rejection",
//                  Information Fusion 91, 2023, §3: accelerometer low-pass in an almost inertial frame).
//   zaru_noise     zero-angular-rate update at rest (raw |ω| < rest_rate and | |a| − g | < rest_acc for
//                  rest_time): the gyro then reads its bias, z = ω_m − b̂ = δb + η, H = [0 I₃], R = σ_z² I₃.
//   bias_max_rate  above this rate the bias rows of every gain are zeroed (the bias is a "consider" state,
//                  S. F. Schmidt's suboptimal filter; the Joseph form keeps P consistent), so that the errors
//                  of fast motion are not learnt as bias.
//   mag_inflation  magnetometer noise σ_m,eff = √(σ_m² + (k (|m| − |m_ref|))²): a field whose norm departs from
//                  the reference is disturbed by at least that much (the accelerometer's inflation, for m);
//                  mag_norm_tol / mag_dip_tol are the hard gates of the same idea (off by default).
//   lost_sigma     an accelerometer innovation beyond this many standard deviations (√(zᵀ S⁻¹ z)) means the
//                  state is lost (e.g. a garbage rate was integrated): the filter re-initialises from that
//                  sample (TRIAD), keeping the reference field and gravity (ATT_ST_RECOVERED).
//   gyro_max       a reading beyond any MEMS gyro's range is skipped (ATT_ST_GYRO_SKIPPED).
// The defaults are an "effective noise" set: e.g. acc_noise 1 m/s² and mag_noise 15 uT describe the
// unmodelled errors of real motion, not the sensors' white noise. They were tuned on three BROAD trials, then
// acc_noise (0.5 before) was chosen by cross-validation on the smartphone development set (by user) and on
// BROAD's 13 trials (alternate halves, by group): every BROAD fold and one of the two users choose 1 m/s²
// (the other user 1.5, within 0.04°). acc_inflation and mag_noise do not carry over between the data sets and
// stay as tuned (docs/results-selection.md, "mekf's noise parameters"). Android's own constants are given with
// each parameter.
//
// Code: the propagation, the Kalman update with reset, the zero-rate and the tilt (accelerometer) updates are
// in plugins/shared/attitude/error_state_core.hpp, shared with plugins/robust; this file holds the gyro hold,
// the accelerometer's gates, low-pass and noise, the magnetometer update and the initialisation.
//
// Robustness: P is symmetrised after every step and reset to P₀ (ATT_ST_RECOVERED) when it is not finite or
// stops being positive definite (Cholesky test); a non-finite state is replaced by the one before the sample.
// All matrices are Eigen fixed-size (no allocation in update()).
#define EIGEN_NO_MALLOC  // any heap allocation by Eigen in this file is a bug (asserted in debug builds)
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <attitude/error_state_core.hpp>
#include <attitude/plugin_frame.hpp>
#include <attitude/plugin_math.hpp>
#include <attitude/plugin_sdk.hpp>
#include <cmath>

namespace {

using namespace attitude;
using esk::ev;
using esk::kPi;
using esk::Mat3;
using esk::Mat6;
using esk::pv;
using esk::rotation;
using esk::spd;
using esk::Vec3;
using esk::wrap_pi;
using pm::Q;
using pm::V3;

constexpr double kStandardGravity = 9.80665;  // m/s^2

enum class Mode : int { k9Axis = 0, k6Axis = 1 };
enum class Inflation : int { kAndroid = 0, kAdditive = 1, kNone = 2 };

struct Params {
  Mode mode;
  double gyro_noise;    // σ_v, rad/s/√Hz: gyro angle random walk (white rate noise density)
  double gyro_bias_rw;  // σ_u, rad/s²/√Hz: gyro bias random walk
  double acc_noise;     // σ_a, m/s²: accelerometer noise per axis
  Inflation acc_inflation_model;
  double acc_inflation;        // c (android, 1/√(m/s²)) or k (additive, dimensionless)
  double acc_free_fall;        // fraction of g below which the accelerometer is rejected
  double acc_norm_gate;        // m/s²: reject when | |a| − g | exceeds it; 0 = off
  double mag_noise;            // σ_m, uT per axis
  double mag_norm_min;         // uT
  double mag_norm_max;         // uT
  double mag_min_angle;        // rad: reject m closer than this to the vertical
  double mag_gate;             // innovation gate in standard deviations; 0 = off
  bool mag_heading_only;       // mask the magnetometer gain to heading (and body-up bias)
  double init_attitude_sigma;  // rad, per axis
  double init_bias_sigma;      // rad/s, per axis
  double gravity;              // m/s²; 0 = from the data
  double gyro_hold;            // s
  double acc_lowpass;          // s: time constant of the world-frame low-pass of the specific force; 0 = off
  double mag_norm_tol;         // fraction of the reference norm; 0 = off
  double mag_dip_tol;          // rad; 0 = off
  double bias_max_rate;        // rad/s: no bias update (consider state) above this rate; 0 = off
  double mag_inflation;        // k: σ_m,eff = hypot(σ_m, k | |m| - |m_ref| |)
  double mag_ref_window;       // s: a reference taken from the data is the mean over this first window
  double zaru_noise;           // rad/s: gyro noise per sample of the zero-rate update at rest; 0 = off
  double rest_rate;            // rad/s: rest when the raw |w| stays below this ...
  double rest_acc;             // m/s^2: ... and | |a| - g | below this ...
  double rest_time;            // s: ... for this long
  double lost_sigma;           // accelerometer innovation (std devs) beyond which the state is lost; 0 = off
  double gyro_max;             // rad/s: a reading beyond this is not a rate (no MEMS gyro measures it)
};

class Mekf {
 public:
  using Params = ::Params;

  static sdk::FilterInfo info() {
    return {"mekf",
            "Multiplicative EKF with gyro bias (Android-style)",
            "1.0.0",
            "attitude",
            "Error-state (multiplicative) extended Kalman filter with 6 error states, attitude and gyro bias "
            "(Markley, J. Guidance 26(2) 2003; Markley & Crassidis 2014, ch. 6), as Android's sensor fusion "
            "runs it: closed-form propagation and transition matrix, Farrenkopf process noise, accelerometer "
            "with noise inflation and free-fall rejection, magnetometer for heading only with norm and "
            "verticality gates; 9-axis or 6-axis (game rotation vector) mode. Beyond Android: world-frame "
            "low-pass of the specific force (as VQF), zero-rate update at rest, bias held during fast "
            "rotation, magnetometer-norm noise inflation, lost-state detection; defaults tuned on BROAD. "
            "Outputs the world-frame attitude covariance and the gyro bias.",
            ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG | ATT_CAP_OUT_COVARIANCE | ATT_CAP_OUT_GYRO_BIAS |
                ATT_CAP_REALTIME_SAFE | ATT_CAP_DETERMINISTIC | ATT_CAP_FRAME_NED};
  }

  static sdk::ParamTable<Params> param_table() {
    return {
        sdk::enumeration<Params, Mode>(1, "mode", &Params::mode, Mode::k9Axis, {"9axis", "6axis"},
                                       "9axis: gyro + accelerometer + magnetometer (rotation vector); 6axis: no "
                                       "magnetometer (game rotation vector, heading free)"),
        sdk::real<Params>(2, "gyro_noise", &Params::gyro_noise, 0.005, 1e-7, 1.0, "rad/s/sqrt(Hz)",
                          "gyro white-noise density sigma_v (angle random walk); Android: sqrt(1e-7)", sdk::kRuntime),
        sdk::real<Params>(3, "gyro_bias_rw", &Params::gyro_bias_rw, 2e-6, 0.0, 1.0, "rad/s^2/sqrt(Hz)",
                          "gyro bias random walk sigma_u; Android: sqrt(1e-12)", sdk::kRuntime),
        sdk::real<Params>(4, "acc_noise", &Params::acc_noise, 1.0, 1e-6, 100.0, "m/s^2",
                          "accelerometer noise sigma_a per axis at rest; Android: 0.015", sdk::kRuntime),
        sdk::enumeration<Params, Inflation>(5, "acc_inflation_model", &Params::acc_inflation_model, Inflation::kAndroid,
                                            {"android", "additive", "none"},
                                            "accelerometer noise inflation with | |a| - g |: android "
                                            "sigma_a exp(c sqrt|.|), additive sqrt(sigma_a^2 + (k |.|)^2), none",
                                            sdk::kRuntime),
        sdk::real<Params>(6, "acc_inflation", &Params::acc_inflation, 0.5, 0.0, 100.0, "",
                          "inflation coefficient: c in 1/sqrt(m/s^2) (android; 1 in Android) or k (additive)",
                          sdk::kRuntime),
        sdk::real<Params>(7, "acc_free_fall", &Params::acc_free_fall, 0.1, 0.0, 1.0, "",
                          "reject the accelerometer when |a| < acc_free_fall * g (Android: 0.1)", sdk::kRuntime),
        sdk::real<Params>(8, "acc_norm_gate", &Params::acc_norm_gate, 100.0, 0.0, 1000.0, "m/s^2",
                          "reject the accelerometer when | |a| - g | exceeds this; 0 = off", sdk::kRuntime),
        sdk::real<Params>(9, "mag_noise", &Params::mag_noise, 15.0, 1e-6, 1000.0, "uT",
                          "magnetometer noise sigma_m per axis; heading noise sigma_m / |m horizontal|", sdk::kRuntime),
        sdk::real<Params>(10, "mag_norm_min", &Params::mag_norm_min, 10.0, 0.0, 1e4, "uT",
                          "reject the magnetometer below this norm (Android: 10)", sdk::kRuntime),
        sdk::real<Params>(11, "mag_norm_max", &Params::mag_norm_max, 100.0, 0.0, 1e4, "uT",
                          "reject the magnetometer above this norm (Android: 100)", sdk::kRuntime),
        sdk::real<Params>(12, "mag_min_angle", &Params::mag_min_angle, 0.1745, 0.0, 1.5708, "rad",
                          "reject the magnetometer when within this angle of the vertical", sdk::kRuntime),
        sdk::real<Params>(13, "mag_gate", &Params::mag_gate, 0.0, 0.0, 1000.0, "",
                          "reject a heading innovation beyond this many standard deviations; 0 = off", sdk::kRuntime),
        sdk::boolean<Params>(14, "mag_heading_only", &Params::mag_heading_only, true,
                             "magnetometer corrects the heading (and the body-up gyro bias) only; off = the "
                             "optimal gain, which also moves the tilt",
                             sdk::kRuntime),
        sdk::real<Params>(15, "init_attitude_sigma", &Params::init_attitude_sigma, 0.1, 1e-6, 3.2, "rad",
                          "initial attitude-error standard deviation per axis (when initialize() gives none)"),
        sdk::real<Params>(16, "init_bias_sigma", &Params::init_bias_sigma, 0.005, 1e-9, 10.0, "rad/s",
                          "initial gyro-bias standard deviation per axis"),
        sdk::real<Params>(17, "gravity", &Params::gravity, 0.0, 0.0, 100.0, "m/s^2",
                          "gravity magnitude g when initialize() gives none; 0 = the norm of the first "
                          "accelerometer sample within [0.5, 2] x 9.80665"),
        sdk::real<Params>(18, "gyro_hold", &Params::gyro_hold, 0.1, 0.0, 10.0, "s",
                          "a sample without gyro propagates with the last gyro reading up to this age", sdk::kRuntime),
        sdk::real<Params>(19, "acc_lowpass", &Params::acc_lowpass, 2.0, 0.0, 100.0, "s",
                          "time constant of a low-pass of the specific force in the world frame before the "
                          "tilt update (VQF-style external-acceleration averaging); 0 = off (Android)",
                          sdk::kRuntime),
        sdk::real<Params>(20, "mag_norm_tol", &Params::mag_norm_tol, 0.0, 0.0, 10.0, "",
                          "reject the magnetometer when | |m| - |m_ref| | exceeds this fraction of |m_ref|; 0 = off",
                          sdk::kRuntime),
        sdk::real<Params>(21, "mag_dip_tol", &Params::mag_dip_tol, 0.0, 0.0, 3.2, "rad",
                          "reject the magnetometer when its dip (in the estimated frame) differs from the "
                          "reference's by more than this; 0 = off",
                          sdk::kRuntime),
        sdk::real<Params>(22, "bias_max_rate", &Params::bias_max_rate, 0.2, 0.0, 100.0, "rad/s",
                          "above this angular rate the gyro bias is not updated (kept as a consider state); "
                          "0 = always updated",
                          sdk::kRuntime),
        sdk::real<Params>(23, "mag_inflation", &Params::mag_inflation, 15.0, 0.0, 1000.0, "",
                          "magnetometer noise inflation k: sigma_m,eff = sqrt(sigma_m^2 + (k (|m| - |m_ref|))^2)",
                          sdk::kRuntime),
        sdk::real<Params>(24, "mag_ref_window", &Params::mag_ref_window, 1.0, 0.0, 1000.0, "s",
                          "without init.mag_ref, the reference field (norm, dip) is the mean of the accepted "
                          "samples over this first window; 0 = the first sample"),
        sdk::real<Params>(25, "zaru_noise", &Params::zaru_noise, 0.005, 0.0, 10.0, "rad/s",
                          "zero-angular-rate update at rest (the gyro reads its bias): noise of one gyro "
                          "sample; 0 = off",
                          sdk::kRuntime),
        sdk::real<Params>(26, "rest_rate", &Params::rest_rate, 0.03, 0.0, 10.0, "rad/s",
                          "rest detection: the raw rate |w| below this ...", sdk::kRuntime),
        sdk::real<Params>(27, "rest_acc", &Params::rest_acc, 0.5, 0.0, 100.0, "m/s^2",
                          "... and | |a| - g | below this ...", sdk::kRuntime),
        sdk::real<Params>(28, "rest_time", &Params::rest_time, 1.0, 0.0, 100.0, "s", "... for at least this long",
                          sdk::kRuntime),
        sdk::real<Params>(29, "lost_sigma", &Params::lost_sigma, 15.0, 0.0, 1e6, "",
                          "an accelerometer innovation beyond this many standard deviations means the state is "
                          "lost: the filter re-initialises from the sample (ATT_ST_RECOVERED); 0 = never",
                          sdk::kRuntime),
        sdk::real<Params>(30, "gyro_max", &Params::gyro_max, 100.0, 0.0, 1e300, "rad/s",
                          "a gyro reading beyond this norm is skipped (ATT_ST_GYRO_SKIPPED): MEMS gyros end at "
                          "about 70 rad/s",
                          sdk::kRuntime),
    };
  }

  // Everything that evolves (trivially copyable: the SDK saves and restores it). The estimate (q, b, P) first.
  struct State : esk::Estimate {
    V3 m_ref;            // uT, ENU: reference field
    double psi_ref;      // rad: heading of m_ref (atan2(east, north))
    double g;            // m/s^2
    V3 a_lp;             // m/s^2, ENU: low-passed specific force (acc_lowpass)
    esk::GyroHold gyro;  // the last usable gyro reading
    double rate;         // rad/s: |w - b| of the last propagation
    bool has_attitude;
    bool has_mag_ref;
    bool mag_ref_learning;  // m_ref is still the running mean of the first window
    double mag_ref_age;     // s since the first accepted magnetometer sample
    double mag_ref_n;       // samples in the running mean
    double rest_for;        // s the rest conditions have held
    bool has_gravity;
    bool has_a_lp;
  } state{};

  explicit Mekf(const sdk::CreateContext &ctx) : world_(ctx.world_frame) {}

  void initialize(const Params &p, const sdk::Init &init) {
    state = State{};
    state.g = kStandardGravity;  // until the data or initialize() says otherwise
    init_ = init;
    if (init.has_covariance) {  // validated here, used when the attitude starts
      Mat3 C;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) C(i, j) = init.cov0[static_cast<std::size_t>(3 * i + j)];
      C = 0.5 * (C + C.transpose()).eval();
      if (world_.ned()) {
        const Mat3 M = rotation(pm::q_ned_from_enu());  // v_ned = M v_enu (to rounding: its outputs are pinned)
        C = (M.transpose() * C * M).eval();
      }
      const Eigen::LLT<Mat3> llt(C);
      if (!C.allFinite() || llt.info() != Eigen::Success)
        throw sdk::Error(ATT_E_INVALID_ARG, "initial covariance is not symmetric positive definite");
      Eigen::Map<Mat3>(cov0_.data()) = C;
    }
    if (init.has_mag_ref) set_mag_ref(world_.to_enu(pm::v3(init.mag_ref)));
    if (init.has_gravity) {
      state.g = init.gravity;
      state.has_gravity = true;
    } else if (p.gravity > 0.0) {
      state.g = p.gravity;
      state.has_gravity = true;
    }
    if (init.has_attitude) start(p, world_.to_enu(pm::q4(init.q0)), false);
  }

  void update(const Params &p, const sdk::Sample &s, att_output &out) {
    const att_sample &r = *s.raw;
    const bool nine = p.mode == Mode::k9Axis;
    const bool gyro_ok = sdk::usable_gyro(r) && std::isfinite(sdk::norm3(r.gyro)) && sdk::norm3(r.gyro) <= p.gyro_max;
    const bool acc_ok = sdk::usable(r, ATT_S_ACCEL, r.accel);
    const bool mag_ok = nine && sdk::usable(r, ATT_S_MAG, r.mag);
    out.status = sdk::skipped_bits(gyro_ok, acc_ok, mag_ok);
    if (acc_ok && !state.has_gravity) {  // g from the data: the first plausible accelerometer norm
      const double na = sdk::norm3(r.accel);
      if (na > 0.5 * kStandardGravity && na < 2.0 * kStandardGravity) {
        state.g = na;
        state.has_gravity = true;
      }
    }

    if (!state.has_attitude) {
      if (!start_from(p, r, gyro_ok, acc_ok, mag_ok)) {
        out.status |= ATT_ST_UNINITIALIZED;
        return;
      }
      write(p, out);
      return;
    }

    const State before = state;
    predict(p, s.dt, gyro_ok, r.gyro);
    freeze_bias_ = p.bias_max_rate > 0.0 && state.rate > p.bias_max_rate;
    if (p.zaru_noise > 0.0) update_rest(p, s.dt, gyro_ok, r.gyro, acc_ok, r.accel);
    const Outcome acc = acc_ok ? update_accel(p, pm::v3(r.accel), s.dt) : Outcome::kDone;
    if (acc == Outcome::kLost) {
      // Gross inconsistency (e.g. a garbage rate integrated): start again from this sample; the reference
      // field and gravity stay.
      state.has_attitude = false;
      state.has_a_lp = false;
      state.rest_for = 0.0;
      start_from(p, r, gyro_ok, acc_ok, mag_ok);
      out.status |= ATT_ST_RECOVERED;
      write(p, out);
      return;
    }
    if (acc == Outcome::kRejected) out.status |= ATT_ST_ACCEL_REJECTED;
    if (mag_ok && !update_mag(p, pm::v3(r.mag), s.dt)) out.status |= ATT_ST_MAG_REJECTED;

    Eigen::Map<Mat6> P(state.P.data());
    P = 0.5 * (P + P.transpose()).eval();
    if (!pm::finite(state.q) || !pm::finite(state.b) || !pm::finite(state.m_ref)) {
      state = before;
      out.status |= ATT_ST_RECOVERED;
    }
    state.q = pm::normalized(state.q);
    if (!spd(P)) {
      P = initial_covariance(p, false);
      out.status |= ATT_ST_RECOVERED;
    }
    write(p, out);
  }

 private:
  using Outcome = esk::Tilt;

  // First attitude: TRIAD from accelerometer + in-gate magnetometer, else the tilt alone (heading unknown).
  bool start_from(const Params &p, const att_sample &r, bool gyro_ok, bool acc_ok, bool mag_ok) {
    const bool nine = p.mode == Mode::k9Axis;
    Q q0;
    if (acc_ok && mag_ok && mag_in_gate(p, r.mag) && pm::triad(pm::v3(r.accel), pm::v3(r.mag), ATT_FRAME_ENU, q0)) {
      // TRIAD's north is the horizontal field; with a given reference its declination turns it to true north.
      const double d = state.has_mag_ref ? state.psi_ref : 0.0;
      start(p, Q{std::cos(-0.5 * d), 0.0, 0.0, std::sin(-0.5 * d)} * q0, false);
    } else if (acc_ok && pm::tilt(pm::v3(r.accel), ATT_FRAME_ENU, q0)) {
      start(p, q0, nine);
    } else {
      return false;
    }
    if (gyro_ok) esk::remember(state.gyro, r.gyro);
    return true;
  }

  Mat6 initial_covariance(const Params &p, bool heading_unknown) const {
    return esk::initial_covariance(p.init_attitude_sigma, p.init_bias_sigma, heading_unknown);
  }

  void start(const Params &p, const Q &q, bool heading_unknown) {
    state.q = pm::normalized(q);
    state.b = init_.has_gyro_bias ? pm::v3(init_.gyro_bias0) : V3{};
    Eigen::Map<Mat6> P(state.P.data());
    P = initial_covariance(p, heading_unknown);
    if (init_.has_covariance) P.topLeftCorner<3, 3>() = Eigen::Map<const Mat3>(cov0_.data());
    state.has_attitude = true;
  }

  // Prediction (see the header): closed-form quaternion step, Φ and Farrenkopf Q.
  void predict(const Params &p, double dt, bool gyro_ok, const att_vec3 &gyro) {
    const V3 wm = esk::measured_rate(state.gyro, state.b, dt, p.gyro_hold, gyro_ok, gyro);
    if (!(dt > 0.0)) return;
    const Vec3 w = ev(wm - state.b);
    state.rate = w.norm();
    esk::propagate(state, w, dt, p.gyro_noise, p.gyro_bias_rw);
  }

  // Kalman update with M scalar rows, an optional gain mask (see the header), Joseph form and reset: the
  // shared core's; the low-passed specific force lives in the estimated world frame, so it turns with it.
  template <int M>
  bool kalman(const Eigen::Matrix<double, M, 6> &H, const Eigen::Matrix<double, M, 1> &z,
              const Eigen::Matrix<double, M, M> &R, const Mat6 *mask, double gate) {
    esk::Correction c;
    if (!esk::kalman_update<M>(state, H, z, R, mask, freeze_bias_, gate, c)) return false;
    carry(c);
    return true;
  }

  void carry(const esk::Correction &c) {
    if (state.has_a_lp) state.a_lp = pm::rotate(c.dq, state.a_lp);
  }

  // Zero-angular-rate update at rest (the shared core's).
  void update_rest(const Params &p, double dt, bool gyro_ok, const att_vec3 &gyro, bool acc_ok, const att_vec3 &acc) {
    esk::Correction c;
    if (esk::zero_rate_update(state, state.rest_for, {p.rest_rate, p.rest_acc, p.rest_time}, p.zaru_noise, state.g, dt,
                              gyro_ok, gyro, acc_ok, acc, freeze_bias_, c))
      carry(c);
  }

  double accel_sigma(const Params &p, double na) const {
    const double d = std::fabs(na - state.g);
    switch (p.acc_inflation_model) {
      case Inflation::kAndroid:
        return p.acc_noise * std::exp(p.acc_inflation * std::sqrt(d)) / na;
      case Inflation::kAdditive:
        return std::hypot(p.acc_noise, p.acc_inflation * d) / na;
      case Inflation::kNone:
        break;
    }
    return p.acc_noise / na;
  }

  Outcome update_accel(const Params &p, const V3 &a, double dt) {
    const double na = pm::norm(a);
    if (!std::isfinite(na) || na < p.acc_free_fall * state.g) return Outcome::kRejected;
    if (p.acc_norm_gate > 0.0 && std::fabs(na - state.g) > p.acc_norm_gate) return Outcome::kRejected;
    if (!std::isfinite(accel_sigma(p, na))) return Outcome::kRejected;  // e.g. exp overflow: not a usable reading
    // The specific force in the estimated world frame, optionally low-passed there.
    const V3 aw = pm::rotate(state.q, a);
    if (!state.has_a_lp || !(p.acc_lowpass > 0.0)) {
      state.a_lp = aw;
      state.has_a_lp = true;
    } else {
      const double alpha = -std::expm1(-std::max(dt, 0.0) / p.acc_lowpass);
      state.a_lp = state.a_lp + alpha * (aw - state.a_lp);
    }
    const double nl = pm::norm(state.a_lp);
    if (!std::isfinite(nl) || !(nl > 0.0)) {
      state.has_a_lp = false;
      return Outcome::kRejected;
    }
    const double sigma = accel_sigma(p, nl);
    if (!std::isfinite(sigma) || !(sigma > 0.0)) return Outcome::kRejected;
    esk::Correction c;
    const Outcome o = esk::tilt_update(state, (1.0 / nl) * state.a_lp, sigma, p.lost_sigma, freeze_bias_, c);
    if (o == Outcome::kDone) carry(c);
    return o;
  }

  bool mag_in_gate(const Params &p, const att_vec3 &m) const {
    const double nm = sdk::norm3(m);
    return std::isfinite(nm) && nm >= p.mag_norm_min && nm <= p.mag_norm_max;
  }

  void set_mag_ref(const V3 &m) {
    state.m_ref = m;
    state.psi_ref = std::atan2(m.x, m.y);
    state.has_mag_ref = true;
  }

  bool update_mag(const Params &p, const V3 &m, double dt) {
    const double nm = pm::norm(m);
    if (!std::isfinite(nm) || nm < p.mag_norm_min || nm > p.mag_norm_max) return false;
    const V3 h = pm::rotate(state.q, m);  // the field in the estimated world frame
    const double hxy = std::hypot(h.x, h.y);
    if (!(hxy > nm * std::sin(p.mag_min_angle)) || !(hxy > 0.0)) return false;  // near-parallel to up
    if (!state.has_mag_ref) {
      set_mag_ref(V3{0.0, hxy, h.z});
      state.mag_ref_learning = p.mag_ref_window > 0.0;
      state.mag_ref_age = 0.0;
      state.mag_ref_n = 1.0;
    } else if (state.mag_ref_learning) {
      state.mag_ref_age += dt;
      if (state.mag_ref_age > p.mag_ref_window) {
        state.mag_ref_learning = false;
      } else {
        state.mag_ref_n += 1.0;
        state.m_ref = state.m_ref + (1.0 / state.mag_ref_n) * (V3{0.0, hxy, h.z} - state.m_ref);
      }
    }
    const V3 &r = state.m_ref;
    const double rh2 = r.x * r.x + r.y * r.y;
    if (!(rh2 > 0.0)) return false;
    const double nr = pm::norm(r);
    if (p.mag_norm_tol > 0.0 && std::fabs(nm - nr) > p.mag_norm_tol * nr) return false;
    if (p.mag_dip_tol > 0.0 && std::fabs(std::atan2(-h.z, hxy) - std::atan2(-r.z, std::sqrt(rh2))) > p.mag_dip_tol)
      return false;
    Eigen::Matrix<double, 1, 1> z;
    z << wrap_pi(std::atan2(h.x, h.y) - state.psi_ref);
    Eigen::Matrix<double, 1, 6> H = Eigen::Matrix<double, 1, 6>::Zero();
    H(0, 0) = -r.z * r.x / rh2;
    H(0, 1) = -r.z * r.y / rh2;
    H(0, 2) = 1.0;
    const double sigma = std::hypot(p.mag_noise, p.mag_inflation * (nm - nr)) / hxy;
    Eigen::Matrix<double, 1, 1> R;
    R << sigma * sigma;
    if (!p.mag_heading_only) return kalman<1>(H, z, R, nullptr, p.mag_gate);
    // Gain mask: heading row kept, tilt rows zeroed, bias rows projected on the body up axis.
    const Vec3 up_b = ev(pm::rotate_inv(state.q, V3{0.0, 0.0, 1.0}));
    Mat6 mask = Mat6::Zero();
    mask(2, 2) = 1.0;
    mask.bottomRightCorner<3, 3>() = up_b * up_b.transpose();
    return kalman<1>(H, z, R, &mask, p.mag_gate);
  }

  void write(const Params &p, att_output &out) const {
    out.q = pm::to_att(world_.from_enu(state.q));
    out.gyro_bias = pm::to_att(state.b);
    const Eigen::Map<const Mat6> P(state.P.data());
    Mat3 C = P.topLeftCorner<3, 3>();
    if (world_.ned()) {
      const Mat3 M = rotation(pm::q_ned_from_enu());
      C = M * C * M.transpose();
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out.cov[3 * i + j] = C(i, j);
    out.valid = ATT_O_ATTITUDE | ATT_O_COVARIANCE | ATT_O_GYRO_BIAS;
    // Converging while the filter's own standard deviation exceeds 2° on an axis it observes.
    const double lim = (2.0 * kPi / 180.0) * (2.0 * kPi / 180.0);
    const bool nine = p.mode == Mode::k9Axis;
    if (P(0, 0) > lim || P(1, 1) > lim || (nine && P(2, 2) > lim)) out.status |= ATT_ST_CONVERGING;
  }

  sdk::WorldFrame world_;  // the host's world frame; the filter computes in ENU
  sdk::Init init_{};
  bool freeze_bias_ = false;      // this sample: bias kept as a consider state
  std::array<double, 9> cov0_{};  // init.cov0 in ENU, column-major (validated)
};

}  // namespace

ATTITUDE_PLUGIN_LIBRARY(Mekf)
