// Renaudin & Combettes MAGYQ: an EKF on the attitude quaternion whose gyroscope model lives in the quaternion
// set, with opportunistic updates in quasi-static-field (QSF) periods.
//
// Source: V. Renaudin, C. Combettes, "Magnetic, acceleration fields and gyroscope quaternion (MAGYQ)-based
// attitude estimation with smartphone sensors for indoor pedestrian navigation", Sensors 14(12):22864-22890,
// 2014, as summarised in the seed paper (Michel et al. 2015, section III, Algorithm 6, reference [1]) with the
// parameters of its section IV (lambda_Acc = 3.92, lambda_Mag = 6, noises as Choukroun's). The seed text's
// Algorithm 6 is garbled by the extraction, and the text of [1] itself was not available to this
// implementation; what is implemented is written out below, each matrix derived here from the role it plays in
// Algorithm 6 (the state, the time update and the five residuals are legible there). The functions the seed
// paper leaves to [1] are implemented as:
//   M(p) q = p (x) q            (left product matrix),      C(p) q = q (x) p   (right product matrix),
//   h2(q) v = R(q) v = q (x) v (x) q*                       (rotation of a vector, 3x3),
//   h1(q, v) = d(q (x) v (x) q*)/dq                         (3x4, "long form": q not assumed unit),
//   h3(q, v) = d(q* (x) v (x) q)/dq = 2 [t, (u.v) I + [t]x], t = q0 v - u x v,  q = (q0, u)   (3x4).
// (h3 agrees with the form noted from the authors' benchmark code, docs/benchmark-protocol.md section 4.)
//
// Conventions: Hamilton, scalar first, q = q_world_from_body, world ENU internally (NED in and out on request),
// so the paper's S v = q^-1 (x) E v (x) q is the same q. Vectors a (m/s^2), m (uT), omega (rad/s) are body.
//
// ---- model: paper (default) ----------------------------------------------------------------------------
// State x = [q (4), q_wb (4), a_b (3)]: attitude, the bias of the gyro quaternion, the accelerometer bias.
// Time update (Algorithm 6, "Time update"):
//   q_w   = [cos(|w| dt/2), sin(|w| dt/2) w/|w|]          the gyro reading as the rotation between epochs
//   q^_w  = q_w - s q_wb,   s = dt / dt_ref                bias-corrected gyro quaternion
//   q-    = norm(q (x) q^_w),  q_wb- = q_wb,  a_b- = d a_b,  d = exp(-sigma_abn dt) (1 - sigma_abn dt in [1])
//   dx-   = [[C(q^_w), -s M(q), 0], [0, I4, 0], [0, 0, d I3]] dx
//           + [[-M(q), 0, 0], [0, I, 0], [0, 0, I]] [q_wn; q_wbn; a_n]
// q_wb is, as in the paper, the bias of the gyro quaternion of one step; the paper's filter runs at a fixed
// rate, so for per-sample dt the state holds it for the step dt_ref (the nominal rate given at create(), else
// the first dt) and each step uses s q_wb, which is its first-order value for that step. The gyro bias in
// rad/s reported in att_output is therefore 2 vec(q_wb) / dt_ref. Noises: Q_w = diag([1 - cos(sigma_g dt/2),
// sin(sigma_g dt/2) (x3)]^2) (each axis turning by a random sigma_g dt), mapped by M(q); q_wbn: a random walk
// of gyro_bias_walk rad/s/sqrt(s); a_n: a random walk of acc_bias_walk m/s^2/sqrt(s).
// Priors (not given by the seed paper): gyro bias 0.1 rad/s, accelerometer bias 0.01 m/s^2 without a walk. A
// horizontal accelerometer bias and a tilt look the same to a static device, so a loosely held a_b absorbs
// external accelerations and any tilt the magnetometer disagrees on: with 0.05 m/s^2 and a 1e-3 m/s^2/sqrt(s)
// walk, a_b reached -5 m/s^2 on BROAD's fast trial (total RMSE 26° against 11° with these defaults).
//
// Opportunistic updates, all Earth-frame residuals dz = z - z^ with the Jacobians above (batched into one
// EKF update, Joseph form):
//   QSF_acc:  acceleration field update   dz = E a - R(q-) u,  u = (S a - a_b)/|S a - a_b|, E a = [0,0,1];
//                                          H = [h1(q-, u), 0, -h2(q-)(I - u u^T)/|S a - a_b|], R = sigma_a^2
//             accelerometer gradient update (AGU)
//                                          dz = S a_t - (R(q^_w)^T (S a_t-1 - a_b,t-1) + a_b),
//                                          H = [0, -s h3(q^_w, S a_t-1 - a_b,t-1) N, I - R(q^_w)^T / d],
//                                          R = 2 (sigma_a g)^2  (the noise of both epochs)
//   QSF_mag:  magnetic field update        dz = E m - R(q-) m/|m|, H = [h1(q-, m/|m|), 0, 0], R = sigma_m^2
//             (only while |m| is within mag_earth_gate = 10 uT of the reference norm, i.e. the quasi-static
//             field is the Earth's; MARU needs only a static field. The authors' benchmark code declares such
//             thresholds, xi = 47 uT and gamma_Earth = 10 uT, but does not use them; 0 turns the check off.)
//             magnetic angular rate update (MARU)
//                                          dz = S m_t - R(q^_w)^T S m_t-1  (in units of the reference norm),
//                                          H = [0, -s h3(q^_w, S m_t-1) N, 0], R = 2 sigma_m^2
//   otherwise: gyro integration only.
// (The acceleration field update is Algorithm 6's dz_a: without it the tilt would never be corrected, AGU and
// MARU constraining the biases only.)
// In AGU and MARU, q^_w is used normalised and N = (I - q q^T)/|q^_w| is that normalisation's Jacobian, so the
// rotation, not the norm, of the bias-corrected gyro quaternion is what the field gradient constrains.
//
// QSF detection (the paper does not describe its detector; this is the authors' benchmark's,
// docs/benchmark-protocol.md section 5): windows of the last `qsf_window` = 10 norms; QSF_acc when the window is
// full and var(|a|) < 3.92 (m/s^2)^2; QSF_mag when var(|m|) < 6 uT^2 and | |m_k| - mean | <= 8 uT (no "window
// full" requirement, so the first samples count as quasi-static). The seed paper writes the thresholds as
// 3.92 m/s^2 and 6 uT; the benchmark applies them to the variances (sample variance, N - 1). The windows are
// fixed ring buffers in the state. `qsf: auto` uses the host's flags (ATT_S_QSF_KNOWN | ATT_S_QSF_ACC |
// ATT_S_QSF_MAG) on samples that carry them and these detectors otherwise.
//
// ---- model: benchmark --------------------------------------------------------------------------------
// The authors' benchmark's base "Renaudin" (QRenaudin): state q only, exact gyro quaternion, q- = norm(q (x)
// q_w), F = C(q_w), G = -M(q), P- = F P F^T + G Q_w G^T; measurement as the benchmark's EKF, dz = [m_r - R(q-) m;
// a_r - R(q-) a] with unit a and m, H = [h1(q-, m); h1(q-, a)], R = diag(sigma_m^2 I, sigma_a^2 I), q = norm(q- +
// K dz), P = (I - K H) P-; defaults sigma_a = 0.5, sigma_m = 0.8, sigma_g = 0.3 rad/s, P0 = 0.01 I4, no QSF
// (`qsf: auto` means off for this model; `internal` or `host` gate its rows as the benchmark's
// RenaudinExtaccExtmag does).
//
// References: the magnetic reference is the unit vector of init.mag_ref (world frame, uT) if given, else
// magnetic-north ENU [0, cos(dip), -sin(dip)] with the dip between a and m averaged over the first 50
// accelerometer + magnetometer pairs that the internal QSF detectors find quasi-static (independent of the
// attitude estimate; until the first one, i.e. for the first 9 samples of static data, there is no magnetic
// update); its norm (init.mag_ref's, else the mean |m| of the same samples) is the Earth-field norm for
// mag_earth_gate and the unit of MARU. Gravity points up; g is init.gravity or 9.80665 m/s^2 (it only
// sets the unit of the AGU noise). Without ATT_I_ATTITUDE the filter starts from the first accel + mag sample
// (TRIAD: e = (m x a)/|.|, u = a/|a|, n = u x e), or from the accelerometer alone when samples carry no mag.
//
// Covariance out (ATT_O_COVARIANCE): the attitude error as a small rotation in the WORLD frame, q_true =
// exp(dphi/2) (x) q, dphi = 2 E(q)^T dq with E(q) = C(q)[:, 1:3]; so cov[8] is the heading variance (ENU or NED
// axes as requested). init.cov0 is read the same way.
// Robustness: unusable vectors (not flagged, non-finite, zero, or beyond a physical range: 1000 rad/s,
// 2000 m/s^2, 1e4 uT) are skipped (ATT_ST_*_SKIPPED), gated ones reported (ATT_ST_*_REJECTED); a step longer
// than 100 reference steps (a gap) applies the gyro bias for 100 steps only; after
// every sample the state is checked: a non-finite state is restored from before the sample, a non-finite or
// non-positive-semidefinite P is reset to P0 (both flag ATT_ST_RECOVERED).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <attitude/plugin_eigen.hpp>
#include <attitude/plugin_frame.hpp>
#include <attitude/plugin_math.hpp>
#include <attitude/plugin_sdk.hpp>
#include <cmath>

namespace {

using namespace attitude;
using pm::Q;
using pm::V3;

enum class Model : int { kPaper = 0, kBenchmark = 1 };
enum class QsfSource : int { kAuto = 0, kInternal = 1, kHost = 2, kOff = 3 };

constexpr int kN = 11;             // state size: q (0..3), q_wb (4..7), a_b (8..10)
constexpr int kMaxRows = 12;       // at most four 3-row updates in one sample
constexpr int kMaxWindow = 64;     // ring-buffer capacity of the QSF detectors
constexpr int kRefSamples = 50;    // samples the default magnetic reference is averaged over
constexpr int kRefFallback = 100;  // pairs after which the reference is taken even if none was quasi-static
// Physical ranges: a reading beyond them is a sensor fault and is skipped like a non-finite one.
constexpr double kMaxRate = 1000.0;   // rad/s (a phone gyro saturates near 35 rad/s)
constexpr double kMaxAccel = 2000.0;  // m/s^2 (about 200 g)
constexpr double kMaxField = 1.0e4;   // uT (200 times the Earth's field)
// The gyro bias is applied over at most this many reference steps (a longer step is a gap in the data).
constexpr double kMaxBiasSteps = 100.0;

using pe::ev;
using pe::left_matrix;
using pe::Mat3;
using pe::Mat34;
using pe::Mat4;
using pe::quat;
using pe::right_matrix;
using pe::skew;
using pe::Vec3;
using pe::Vec4;
using pe::vec4;
using MatN = Eigen::Matrix<double, kN, kN, Eigen::RowMajor>;
using VecN = Eigen::Matrix<double, kN, 1>;
// Row-count-limited matrices: storage is fixed (kMaxRows), so nothing is allocated.
using MatH = Eigen::Matrix<double, Eigen::Dynamic, kN, Eigen::RowMajor, kMaxRows, kN>;
using VecR = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;
using MatS = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxRows>;
using MatK = Eigen::Matrix<double, kN, Eigen::Dynamic, 0, kN, kMaxRows>;

struct Params {
  Model model;
  QsfSource qsf;
  int64_t qsf_window;       // samples
  double acc_qsf_var;       // (m/s^2)^2
  double mag_qsf_var;       // uT^2
  double mag_qsf_outlier;   // uT
  double mag_earth_gate;    // uT, 0 = off
  double sigma_acc;         // normalised units, 0 = the model's default
  double sigma_mag;         // normalised units, 0 = the model's default
  double sigma_gyro;        // rad/s, 0 = the model's default
  double p0;                // initial quaternion covariance (diagonal)
  double gyro_bias_sigma0;  // rad/s
  double gyro_bias_walk;    // rad/s/sqrt(s)
  double acc_bias_sigma0;   // m/s^2
  double acc_bias_walk;     // m/s^2/sqrt(s)
  double acc_bias_decay;    // 1/s
};

// ---- quaternion algebra as matrices (x = (w, x, y, z)) ----
// h2(q) = R(q) (long form, exact for unit q).
Mat3 rot(const Q &q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  Mat3 r;
  r << w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x),   //
      2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z;
  return r;
}
// h1(q, v) = d(q (x) v (x) q*)/dq. From R(q) v = (w^2 - u.u) v + 2 (u.v) u + 2 w (u x v):
// d/dw = 2 (w v + u x v), d/du = 2 ((u.v) I + u v^T - v u^T - w [v]x).
Mat34 h1(const Q &q, const Vec3 &v) {
  const Vec3 u(q.x, q.y, q.z);
  Mat34 j;
  j.col(0) = 2.0 * (q.w * v + u.cross(v));
  j.rightCols<3>() = 2.0 * (u.dot(v) * Mat3::Identity() + u * v.transpose() - v * u.transpose() - q.w * skew(v));
  return j;
}
// h3(q, v) = d(q* (x) v (x) q)/dq. From R(q)^T v = (w^2 - u.u) v + 2 (u.v) u - 2 w (u x v):
// d/dw = 2 t with t = w v - u x v, d/du = 2 ((u.v) I + u v^T - v u^T + w [v]x) = 2 ((u.v) I + [t]x).
Mat34 h3(const Q &q, const Vec3 &v) {
  const Vec3 u(q.x, q.y, q.z);
  Mat34 j;
  j.col(0) = 2.0 * (q.w * v - u.cross(v));
  j.rightCols<3>() = 2.0 * (u.dot(v) * Mat3::Identity() + u * v.transpose() - v * u.transpose() + q.w * skew(v));
  return j;
}
// E(q) = C(q)[:, 1:3]: [0, dphi] (x) q = E(q) dphi (a world-frame small rotation of q).
Eigen::Matrix<double, 4, 3> world_err_mat(const Q &q) {
  return right_matrix(q).rightCols<3>();
}

// Gyro-quaternion noise Q_w: each axis turns by a random sigma_g dt over the step.
Mat4 gyro_quat_noise(double sigma_g, double dt) {
  const double h = 0.5 * sigma_g * dt;
  const double c = 1.0 - std::cos(h), s = std::sin(h);
  return Vec4(c * c, s * s, s * s, s * s).asDiagonal();
}

// ---- QSF detector window: the last n values in a fixed ring buffer ----
struct Window {
  double v[kMaxWindow];
  int32_t count;
  int32_t head;
  void push(double x, int32_t n) {
    v[head] = x;
    head = (head + 1) % n;
    if (count < n) ++count;
  }
  double mean() const {
    double s = 0.0;
    for (int32_t i = 0; i < count; ++i) s += v[i];
    return count > 0 ? s / count : 0.0;
  }
  // Sample variance (N - 1), 0 for fewer than two values (MATLAB's var).
  double var() const {
    if (count < 2) return 0.0;
    const double m = mean();
    double s = 0.0;
    for (int32_t i = 0; i < count; ++i) s += (v[i] - m) * (v[i] - m);
    return s / (count - 1);
  }
};

class Renaudin {
 public:
  using Params = ::Params;

  static sdk::FilterInfo info() {
    return {"renaudin",
            "Renaudin MAGYQ EKF",
            "1.0.0",
            "attitude",
            "EKF with the gyroscope modelled as a quaternion between epochs, its bias and the accelerometer bias "
            "as states, and opportunistic updates only in quasi-static field periods: accelerometer field and "
            "gradient (AGU) updates, magnetic field and angular-rate (MARU) updates (Renaudin & Combettes, "
            "Sensors 14(12), 2014). `model: benchmark` is the authors' benchmark's base QRenaudin EKF.",
            ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG | ATT_CAP_OUT_COVARIANCE | ATT_CAP_OUT_GYRO_BIAS |
                ATT_CAP_USES_QSF | ATT_CAP_REALTIME_SAFE | ATT_CAP_DETERMINISTIC | ATT_CAP_FRAME_NED};
  }

  static sdk::ParamTable<Params> param_table() {
    return {
        sdk::enumeration<Params, Model>(1, "model", &Params::model, Model::kPaper, {"paper", "benchmark"},
                                        "paper: MAGYQ (bias states, QSF updates AGU/MARU); benchmark: the authors' "
                                        "base QRenaudin EKF (q only, no QSF)"),
        sdk::enumeration<Params, QsfSource>(
            2, "qsf", &Params::qsf, QsfSource::kAuto, {"auto", "internal", "host", "off"},
            "QSF gating: auto = host flags when a sample has them, else the internal detectors (paper model; "
            "off for the benchmark model); internal; host (no flags = not quasi-static); off = update always"),
        sdk::integer<Params>(3, "qsf_window", &Params::qsf_window, 10, 2, kMaxWindow, "samples",
                             "length of the QSF detectors' windows of |a| and |m|"),
        sdk::real<Params>(4, "acc_qsf_threshold", &Params::acc_qsf_var, 3.92, 0.0, 1.0e4, "(m/s^2)^2",
                          "QSF_acc when var(|a|) over a full window is below this (lambda_Acc)", sdk::kRuntime),
        sdk::real<Params>(5, "mag_qsf_threshold", &Params::mag_qsf_var, 6.0, 0.0, 1.0e6, "uT^2",
                          "QSF_mag when var(|m|) over the window is below this (lambda_Mag)", sdk::kRuntime),
        sdk::real<Params>(6, "mag_qsf_outlier", &Params::mag_qsf_outlier, 8.0, 0.0, 1.0e4, "uT",
                          "QSF_mag also needs | |m| - mean(|m|) | at most this", sdk::kRuntime),
        sdk::real<Params>(7, "mag_earth_gate", &Params::mag_earth_gate, 10.0, 0.0, 1.0e4, "uT",
                          "paper model: the magnetic field update (not MARU) needs | |m| - |m_ref| | at most this "
                          "(the QSF field is the Earth's); 0 = off, as in the authors' benchmark",
                          sdk::kRuntime),
        sdk::real<Params>(8, "sigma_acc", &Params::sigma_acc, 0.0, 0.0, 100.0, "",
                          "accelerometer noise on unit vectors; 0 = model default (paper 0.3, benchmark 0.5)",
                          sdk::kRuntime),
        sdk::real<Params>(9, "sigma_mag", &Params::sigma_mag, 0.0, 0.0, 100.0, "",
                          "magnetometer noise on unit vectors; 0 = model default (paper 0.3, benchmark 0.8)",
                          sdk::kRuntime),
        sdk::real<Params>(10, "sigma_gyro", &Params::sigma_gyro, 0.0, 0.0, 100.0, "rad/s",
                          "gyro noise per axis; 0 = model default (paper 0.5, benchmark 0.3)", sdk::kRuntime),
        sdk::real<Params>(11, "p0", &Params::p0, 0.01, 1.0e-12, 10.0, "",
                          "initial covariance of each quaternion component (P0 = p0 I4)"),
        sdk::real<Params>(12, "gyro_bias_sigma0", &Params::gyro_bias_sigma0, 0.1, 0.0, 10.0, "rad/s",
                          "paper model: initial std of the gyro bias; 0 disables the gyro-bias state"),
        sdk::real<Params>(13, "gyro_bias_walk", &Params::gyro_bias_walk, 1.0e-4, 0.0, 1.0, "rad/s/sqrt(s)",
                          "paper model: random walk of the gyro bias", sdk::kRuntime),
        sdk::real<Params>(14, "acc_bias_sigma0", &Params::acc_bias_sigma0, 0.01, 0.0, 10.0, "m/s^2",
                          "paper model: initial std of the accelerometer bias; 0 disables the accel-bias state"),
        sdk::real<Params>(15, "acc_bias_walk", &Params::acc_bias_walk, 0.0, 0.0, 10.0, "m/s^2/sqrt(s)",
                          "paper model: random walk of the accelerometer bias", sdk::kRuntime),
        sdk::real<Params>(16, "acc_bias_decay", &Params::acc_bias_decay, 0.0, 0.0, 100.0, "1/s",
                          "paper model: decay rate sigma_abn of the accelerometer bias "
                          "(a_b <- exp(-sigma_abn dt) a_b; 0 = random walk)",
                          sdk::kRuntime),
    };
  }

  // Everything that evolves; saved and restored by the state extension (plain arrays: trivially copyable).
  struct State {
    double q[4];                   // q_enu_from_body
    double bq[4];                  // gyro-quaternion bias for a step of dt_ref
    double ab[3];                  // accelerometer bias, m/s^2, body
    double P[kN * kN];             // row-major error covariance (quaternion-component units)
    double cov0[9];                // init.cov0 in ENU, applied when the attitude becomes known
    double dt_ref;                 // s; 0 until known
    V3 pending_bias;               // rad/s from initialize(), applied when dt_ref becomes known
    V3 m_ref;                      // unit earth field, ENU
    double m_norm;                 // uT: the Earth-field norm (unit of MARU, reference of mag_earth_gate)
    double gravity;                // m/s^2
    V3 a_prev, m_prev;             // the previous sample's vectors (AGU, MARU)
    Window wa, wm;                 // QSF windows of |a| (m/s^2) and |m| (uT)
    double sum_sin_dip, sum_norm;  // the reference learnt from the first quasi-static samples
    int32_t n_dip, n_pairs;
    int32_t window;
    int32_t has_attitude, has_mag_ref, has_m_norm, ref_given, has_cov0, has_pending_bias, bias_cov_set, a_prev_ok,
        m_prev_ok;
  } state{};

  explicit Renaudin(const sdk::CreateContext &ctx)
      : world_(ctx.world_frame), nominal_dt_(ctx.nominal_rate_hz > 0.0 ? 1.0 / ctx.nominal_rate_hz : 0.0) {}

  void initialize(const Params &p, const sdk::Init &init) {
    state = State{};
    benchmark_ = p.model == Model::kBenchmark;
    set_q(Q{});
    state.window = static_cast<int32_t>(std::clamp<int64_t>(p.qsf_window, 2, kMaxWindow));
    state.gravity = init.has_gravity ? init.gravity : 9.80665;
    state.dt_ref = std::isfinite(nominal_dt_) ? nominal_dt_ : 0.0;
    if (init.has_attitude) {
      set_q(world_.to_enu(pm::q4(init.q0)));
      state.has_attitude = 1;
    }
    if (init.has_gyro_bias && !benchmark_) {
      state.pending_bias = pm::v3(init.gyro_bias0);
      state.has_pending_bias = 1;
    }
    if (init.has_mag_ref) {
      const V3 m = world_.to_enu(pm::v3(init.mag_ref));
      state.m_ref = pm::normalized(m);
      state.m_norm = pm::norm(m);
      state.has_mag_ref = state.has_m_norm = state.ref_given = 1;
    }
    if (init.has_covariance) {
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> c(init.cov0.data());
      Mat3 ce = c;
      if (world_.ned()) {  // world-frame error: rotate the axes NED -> ENU
        const Mat3 r = rot(pm::conj(pm::q_ned_from_enu()));
        ce = r * ce * r.transpose();
      }
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(state.cov0) = 0.5 * (ce + ce.transpose());
      state.has_cov0 = 1;
    }
    reset_covariance(p);
  }

  void update(const Params &p, const sdk::Sample &s, att_output &out) {
    const att_sample &r = *s.raw;
    const V3 a = pm::v3(r.accel), m = pm::v3(r.mag), w = pm::v3(r.gyro);
    // Usable: flagged, finite, non-zero, and within a physical range (a larger reading is a fault, not motion).
    const bool gyro_ok = sdk::usable_gyro(r) && pm::norm(w) <= kMaxRate;
    const bool acc_ok = sdk::usable(r, ATT_S_ACCEL, r.accel) && pm::norm(a) <= kMaxAccel;
    const bool mag_ok = sdk::usable(r, ATT_S_MAG, r.mag) && pm::norm(m) <= kMaxField;
    out.status = sdk::skipped_bits(gyro_ok, acc_ok, mag_ok);

    // The internal QSF detectors see every usable sample, before and after initialisation.
    if (acc_ok) state.wa.push(pm::norm(a), state.window);
    if (mag_ok) state.wm.push(pm::norm(m), state.window);
    const bool det_acc = state.wa.count >= state.window && state.wa.var() < p.acc_qsf_var;
    const bool det_mag = mag_ok && state.wm.count > 0 && state.wm.var() < p.mag_qsf_var &&
                         std::fabs(pm::norm(m) - state.wm.mean()) <= p.mag_qsf_outlier;
    learn_reference(acc_ok, det_acc, a, mag_ok, det_mag, m);

    if (!state.has_attitude) {
      Q q0;
      if (!pm::first_attitude(r, acc_ok, mag_ok, ATT_FRAME_ENU, q0)) {
        out.status |= ATT_ST_UNINITIALIZED;
        return;
      }
      set_q(q0);
      state.has_attitude = 1;
      reset_covariance(p);
      remember(acc_ok, a, mag_ok, m);
      write(out);
      return;
    }

    // Quasi-static field flags for this sample.
    QsfSource src = p.qsf;
    if (src == QsfSource::kAuto)
      src = benchmark_ ? QsfSource::kOff : ((r.valid & ATT_S_QSF_KNOWN) ? QsfSource::kHost : QsfSource::kInternal);
    bool qsf_acc = true, qsf_mag = true;
    if (src == QsfSource::kHost) {
      const bool known = (r.valid & ATT_S_QSF_KNOWN) != 0;
      qsf_acc = known && (r.valid & ATT_S_QSF_ACC);
      qsf_mag = known && (r.valid & ATT_S_QSF_MAG);
    } else if (src == QsfSource::kInternal) {
      qsf_acc = det_acc;
      qsf_mag = det_mag;
    }

    const State before = state;
    bad_ = false;
    uint32_t status = 0;
    if (benchmark_)
      step_benchmark(p, s.dt, gyro_ok, w, acc_ok && qsf_acc, a, mag_ok && qsf_mag, m);
    else
      status = step_paper(p, s.dt, gyro_ok, w, acc_ok, qsf_acc, a, mag_ok, qsf_mag, m);
    if (acc_ok && !qsf_acc) status |= ATT_ST_ACCEL_REJECTED;
    if (mag_ok && !qsf_mag) status |= ATT_ST_MAG_REJECTED;
    status |= guard(p, before);
    out.status |= status;
    remember(acc_ok, a, mag_ok, m);
    write(out);
  }

 private:
  // ---------------------------------------------------------------------------------------------------
  // The paper's MAGYQ step. Returns extra status bits.
  uint32_t step_paper(const Params &p, double dt, bool gyro_ok, V3 w, bool acc_ok, bool qsf_acc, V3 a, bool mag_ok,
                      bool qsf_mag, V3 m) {
    Eigen::Map<MatN> P(state.P);
    const double sa = p.sigma_acc > 0.0 ? p.sigma_acc : 0.3;
    const double sm = p.sigma_mag > 0.0 ? p.sigma_mag : 0.3;
    const double sg = p.sigma_gyro > 0.0 ? p.sigma_gyro : 0.5;
    const Q q = get_q();
    Q qw_hat{};          // bias-corrected gyro quaternion of this step (identity without a gyro)
    double scale = 0.0;  // s = dt / dt_ref
    if (dt > 0.0) {
      if (state.dt_ref <= 0.0) state.dt_ref = dt;
      init_bias(p);
      scale = std::min(dt / state.dt_ref, kMaxBiasSteps);
      const Vec4 bq(state.bq);
      if (gyro_ok) qw_hat = quat(vec4(pm::exp_rotvec(dt * w)) - scale * bq);  // q^_w = q_w - s q_wb
      // Time update.
      const Q qm = checked_normalized(q * qw_hat);
      MatN F = MatN::Identity();
      F.block<4, 4>(0, 0) = right_matrix(qw_hat);                  // C(q^_w)
      if (gyro_ok) F.block<4, 4>(0, 4) = -scale * left_matrix(q);  // -s M(q)
      const double decay = std::exp(-p.acc_bias_decay * dt);
      F.block<3, 3>(8, 8) = decay * Mat3::Identity();
      MatN Qn = MatN::Zero();
      const Mat4 Mq = left_matrix(q);
      Qn.block<4, 4>(0, 0) = Mq * gyro_quat_noise(sg, dt) * Mq.transpose();
      if (p.gyro_bias_sigma0 > 0.0) {
        const double b = 0.5 * state.dt_ref * p.gyro_bias_walk;  // rad/s/sqrt(s) -> quaternion units
        Qn.block<3, 3>(5, 5) = (b * b * dt) * Mat3::Identity();
      }
      if (p.acc_bias_sigma0 > 0.0) Qn.block<3, 3>(8, 8) = (p.acc_bias_walk * p.acc_bias_walk * dt) * Mat3::Identity();
      const MatN FP = F.lazyProduct(P);
      P = FP.lazyProduct(F.transpose()) + Qn;
      set_q(qm);
      for (int i = 0; i < 3; ++i) state.ab[i] *= decay;
    }

    // Opportunistic updates: rows of one batched EKF update.
    MatH H(kMaxRows, kN);
    H.setZero();
    VecR dz(kMaxRows), rdiag(kMaxRows);
    int rows = 0;
    const Q qm = get_q();
    const Mat3 Rq = rot(qm);
    const Vec3 ab(state.ab);
    const bool grad_ok = gyro_ok && dt > 0.0;
    const Q qn = pm::normalized(qw_hat);
    const double nqw = pm::norm(qw_hat);
    // d norm(q^_w)/d q_wb = -(I - qn qn^T)/|q^_w| * s
    const Mat4 Nq = (nqw > 0.0 ? -scale / nqw : 0.0) * (Mat4::Identity() - vec4(qn) * vec4(qn).transpose());
    const Mat3 Rw = rot(qn);
    uint32_t status = 0;
    if (acc_ok && qsf_acc) {
      const Vec3 f = ev(a) - ab;
      const double nf = f.norm();
      if (nf > 1e-9 * (ev(a).norm() + 1.0)) {  // acceleration field update
        const Vec3 u = f / nf;
        dz.segment<3>(rows) = Vec3::UnitZ() - Rq * u;
        H.block<3, 4>(rows, 0) = h1(qm, u);
        H.block<3, 3>(rows, 8) = -Rq * (Mat3::Identity() - u * u.transpose()) / nf;
        rdiag.segment<3>(rows).setConstant(sa * sa);
        rows += 3;
      }
      if (grad_ok && state.a_prev_ok) {  // accelerometer gradient update (AGU)
        const double decay = std::exp(-p.acc_bias_decay * dt);
        const double inv_decay = decay > 1e-6 ? 1.0 / decay : 1.0;
        const Vec3 v = ev(state.a_prev) - inv_decay * ab;  // S a_t-1 - a_b,t-1
        dz.segment<3>(rows) = ev(a) - (Rw.transpose() * v + ab);
        H.block<3, 4>(rows, 4) = h3(qn, v) * Nq;
        H.block<3, 3>(rows, 8) = Mat3::Identity() - inv_decay * Rw.transpose();
        rdiag.segment<3>(rows).setConstant(2.0 * sa * sa * state.gravity * state.gravity);
        rows += 3;
      }
    }
    if (mag_ok && qsf_mag) {
      const double nm = pm::norm(m);
      const bool earth = p.mag_earth_gate <= 0.0 || std::fabs(nm - state.m_norm) <= p.mag_earth_gate;
      if (!state.has_mag_ref) {
        // no reference learnt yet: nothing to compare the field with
      } else if (earth) {  // magnetic field update
        const Vec3 u = ev(m) / nm;
        dz.segment<3>(rows) = ev(state.m_ref) - Rq * u;
        H.block<3, 4>(rows, 0) = h1(qm, u);
        rdiag.segment<3>(rows).setConstant(sm * sm);
        rows += 3;
      } else {
        status |= ATT_ST_MAG_REJECTED;
      }
      if (grad_ok && state.m_prev_ok && state.has_m_norm &&
          state.m_norm > 0.0) {  // magnetic angular rate update (MARU)
        const Vec3 v = ev(state.m_prev) / state.m_norm;
        dz.segment<3>(rows) = ev(m) / state.m_norm - Rw.transpose() * v;
        H.block<3, 4>(rows, 4) = h3(qn, v) * Nq;
        rdiag.segment<3>(rows).setConstant(2.0 * sm * sm);
        rows += 3;
      }
    }
    if (rows > 0) {
      VecN dx;
      if (kalman<kN>(rows, H, dz, rdiag, true, dx)) {
        set_q(checked_normalized(quat(vec4(get_q()) + dx.head<4>())));
        for (int i = 0; i < 4; ++i) state.bq[i] += dx[4 + i];
        for (int i = 0; i < 3; ++i) state.ab[i] += dx[8 + i];
      }
    }
    return status;
  }

  // ---------------------------------------------------------------------------------------------------
  // The authors' benchmark's base QRenaudin step (state q; the bias blocks of P stay zero).
  void step_benchmark(const Params &p, double dt, bool gyro_ok, V3 w, bool use_acc, V3 a, bool use_mag, V3 m) {
    Eigen::Map<MatN> P(state.P);
    const double sa = p.sigma_acc > 0.0 ? p.sigma_acc : 0.5;
    const double sm = p.sigma_mag > 0.0 ? p.sigma_mag : 0.8;
    const double sg = p.sigma_gyro > 0.0 ? p.sigma_gyro : 0.3;
    if (dt > 0.0) {
      const Q q = get_q();
      const Q qw = gyro_ok ? pm::exp_rotvec(dt * w) : Q{};  // exact gyro quaternion
      const Mat4 F = right_matrix(qw);                      // F = C(q_w)
      const Mat4 G = -left_matrix(q);                       // G = -M(q)
      const Mat4 Pq = P.block<4, 4>(0, 0);
      P.block<4, 4>(0, 0) = F * Pq * F.transpose() + G * gyro_quat_noise(sg, dt) * G.transpose();
      set_q(checked_normalized(q * qw));
    }
    MatH H(kMaxRows, kN);
    H.setZero();
    VecR dz(kMaxRows), rdiag(kMaxRows);
    int rows = 0;
    const Q qm = get_q();
    const Mat3 Rq = rot(qm);
    if (use_mag && state.has_mag_ref) {
      const Vec3 u = ev(pm::normalized(m));
      dz.segment<3>(rows) = ev(state.m_ref) - Rq * u;
      H.block<3, 4>(rows, 0) = h1(qm, u);
      rdiag.segment<3>(rows).setConstant(sm * sm);
      rows += 3;
    }
    if (use_acc) {
      const Vec3 u = ev(pm::normalized(a));
      dz.segment<3>(rows) = Vec3::UnitZ() - Rq * u;
      H.block<3, 4>(rows, 0) = h1(qm, u);
      rdiag.segment<3>(rows).setConstant(sa * sa);
      rows += 3;
    }
    if (rows > 0) {
      VecN dx;
      if (kalman<4>(rows, H, dz, rdiag, false, dx)) set_q(checked_normalized(quat(vec4(qm) + dx.head<4>())));
    }
  }

  // One EKF measurement update with `rows` rows on the first Nx states (11: paper; 4: benchmark, whose other
  // states stay zero): dx = K dz and P updated (Joseph form, or (I - K H) P as in the benchmark). Returns false
  // (nothing changed) if the innovation covariance is not positive definite. Small products are evaluated
  // coefficient-wise (lazyProduct): at these sizes that is several times faster than Eigen's blocked GEMM.
  template <int Nx>
  bool kalman(int rows, const MatH &Hfull, const VecR &dzfull, const VecR &rfull, bool joseph, VecN &dx) {
    using MatX = Eigen::Matrix<double, Nx, Nx>;
    using MatHx = Eigen::Matrix<double, Eigen::Dynamic, Nx, 0, kMaxRows, Nx>;
    using MatKx = Eigen::Matrix<double, Nx, Eigen::Dynamic, 0, Nx, kMaxRows>;
    Eigen::Map<MatN> Pfull(state.P);
    const MatX P = Pfull.template topLeftCorner<Nx, Nx>();
    const MatHx H = Hfull.topLeftCorner(rows, Nx);
    const VecR dz = dzfull.head(rows);
    const VecR rd = rfull.head(rows);
    const MatKx PHt = P.lazyProduct(H.transpose());
    MatS S = H.lazyProduct(PHt);
    S.diagonal() += rd;
    const Eigen::LLT<MatS> llt(S);
    if (llt.info() != Eigen::Success) return false;
    const MatS Sinv = llt.solve(MatS::Identity(rows, rows));
    const MatKx K = PHt.lazyProduct(Sinv);
    dx.setZero();
    dx.template head<Nx>() = K * dz;
    const MatX IKH = MatX::Identity() - K.lazyProduct(H);
    if (joseph) {
      const MatX A = IKH.lazyProduct(P);
      const MatKx KR = K * rd.asDiagonal();
      Pfull.template topLeftCorner<Nx, Nx>() = A.lazyProduct(IKH.transpose()) + KR.lazyProduct(K.transpose());
    } else {
      Pfull.template topLeftCorner<Nx, Nx>() = IKH.lazyProduct(P);
    }
    return true;
  }

  // ---------------------------------------------------------------------------------------------------
  // The state after a sample: finite and unit q, finite biases, symmetric positive-semidefinite P.
  uint32_t guard(const Params &p, const State &before) {
    Eigen::Map<MatN> P(state.P);
    bool finite = !bad_ && pm::finite(get_q()) && std::fabs(pm::norm(get_q()) - 1.0) < 1e-6;
    for (double v : state.bq) finite = finite && std::isfinite(v);
    for (double v : state.ab) finite = finite && std::isfinite(v);
    if (!finite) {
      state = before;
      reset_covariance(p);
      return ATT_ST_RECOVERED;
    }
    const MatN Ps = 0.5 * (P + P.transpose());
    P = Ps;
    bool ok = P.allFinite();
    if (ok) {
      const Eigen::LDLT<MatN> ldlt(P);
      const double tol = 1e-9 * std::max(P.diagonal().maxCoeff(), 1e-300);
      ok = ldlt.info() == Eigen::Success && ldlt.vectorD().minCoeff() >= -tol && P.diagonal().minCoeff() >= 0.0;
    }
    if (!ok) {
      reset_covariance(p);
      return ATT_ST_RECOVERED;
    }
    return 0;
  }

  // P0: p0 I4 on q (or init.cov0 mapped into quaternion components, plus p0 along q), the bias blocks from
  // their initial std (the gyro-quaternion bias needs dt_ref: set by init_bias()).
  void reset_covariance(const Params &p) {
    Eigen::Map<MatN> P(state.P);
    P.setZero();
    if (state.has_cov0 && state.has_attitude) {
      const Q q = get_q();
      const Eigen::Matrix<double, 4, 3> E = world_err_mat(q);
      const Vec4 qe = vec4(q);
      P.block<4, 4>(0, 0) =
          0.25 * E * Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(state.cov0) * E.transpose() +
          p.p0 * qe * qe.transpose();
    } else {
      P.block<4, 4>(0, 0) = p.p0 * Mat4::Identity();
    }
    if (!benchmark_ && p.acc_bias_sigma0 > 0.0)
      P.block<3, 3>(8, 8) = (p.acc_bias_sigma0 * p.acc_bias_sigma0) * Mat3::Identity();
    state.bias_cov_set = 0;
    if (state.dt_ref > 0.0) init_bias(p);
  }

  // Once dt_ref is known: the gyro-quaternion bias covariance and the bias given at initialize().
  void init_bias(const Params &p) {
    if (benchmark_ || state.bias_cov_set) return;
    Eigen::Map<MatN> P(state.P);
    const double h = 0.5 * state.dt_ref;
    if (p.gyro_bias_sigma0 > 0.0) {
      const double v = (h * p.gyro_bias_sigma0) * (h * p.gyro_bias_sigma0);
      P(4, 4) = v * v;  // the scalar part is of second order in the bias
      P.block<3, 3>(5, 5) = v * Mat3::Identity();
    }
    if (state.has_pending_bias) {
      state.bq[0] = 0.0;
      state.bq[1] = h * state.pending_bias.x;
      state.bq[2] = h * state.pending_bias.y;
      state.bq[3] = h * state.pending_bias.z;
      state.has_pending_bias = 0;
    }
    state.bias_cov_set = 1;
  }

  void remember(bool acc_ok, V3 a, bool mag_ok, V3 m) {
    state.a_prev_ok = acc_ok;
    state.m_prev_ok = mag_ok;
    if (acc_ok) state.a_prev = a;
    if (mag_ok) state.m_prev = m;
  }

  // Without init.mag_ref: the reference is magnetic-north ENU [0, cos(dip), -sin(dip)] with sin(dip) the mean
  // of -a.m/(|a||m|), and the reference norm the mean |m|, over the first kRefSamples samples that the internal
  // detectors find quasi-static (both fields), so that a fault or a disturbance at the start is not learnt; if
  // none has come after kRefFallback accelerometer + magnetometer pairs, the current pair is taken. It is
  // independent of the attitude estimate.
  void learn_reference(bool acc_ok, bool acc_static, V3 a, bool mag_ok, bool mag_static, V3 m) {
    if (state.ref_given || !acc_ok || !mag_ok) return;
    ++state.n_pairs;
    const bool fallback = state.n_dip == 0 && state.n_pairs > kRefFallback;
    if (!(fallback || (acc_static && mag_static)) || state.n_dip >= kRefSamples) return;
    state.sum_norm += pm::norm(m);
    state.sum_sin_dip += std::clamp(-pm::dot(pm::normalized(a), pm::normalized(m)), -1.0, 1.0);
    ++state.n_dip;
    const double sd = state.sum_sin_dip / state.n_dip;
    state.m_ref = {0.0, std::sqrt(1.0 - sd * sd), -sd};
    state.m_norm = state.sum_norm / state.n_dip;
    state.has_mag_ref = state.has_m_norm = 1;
  }

  // Unit q; a non-finite or vanishing q keeps the current attitude and marks the sample for guard().
  Q checked_normalized(const Q &q) {
    const double n = pm::norm(q);
    if (!std::isfinite(n) || n < 1e-12) {
      bad_ = true;
      return get_q();
    }
    return (1.0 / n) * q;
  }

  Q get_q() const { return {state.q[0], state.q[1], state.q[2], state.q[3]}; }
  void set_q(const Q &q) {
    state.q[0] = q.w;
    state.q[1] = q.x;
    state.q[2] = q.y;
    state.q[3] = q.z;
  }

  void write(att_output &out) const {
    const Q q = get_q();
    out.q = pm::to_att(world_.from_enu(q));
    out.valid = ATT_O_ATTITUDE | ATT_O_COVARIANCE;
    Eigen::Map<const MatN> P(state.P);
    const Eigen::Matrix<double, 4, 3> E = world_err_mat(q);
    Mat3 c = 4.0 * E.transpose() * P.block<4, 4>(0, 0) * E;  // world-frame (ENU) small-angle covariance
    if (world_.ned()) {
      const Mat3 r = rot(pm::q_ned_from_enu());
      c = r * c * r.transpose();
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out.cov[3 * i + j] = 0.5 * (c(i, j) + c(j, i));
    if (!benchmark_) {
      const V3 b =
          state.dt_ref > 0.0 ? V3{state.bq[1], state.bq[2], state.bq[3]} * (2.0 / state.dt_ref) : state.pending_bias;
      out.gyro_bias = pm::to_att(b);
      out.valid |= ATT_O_GYRO_BIAS;
    }
  }

  sdk::WorldFrame world_;
  double nominal_dt_;
  bool benchmark_ = false;  // from Params::model at initialize()
  bool bad_ = false;        // a non-finite intermediate in the current sample
};

}  // namespace

ATTITUDE_PLUGIN_LIBRARY(Renaudin)
