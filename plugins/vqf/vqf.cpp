// VQF: versatile quaternion-based orientation filter with rest detection, gyro bias estimation and
// magnetic disturbance rejection.
//
// Source: D. Laidig, T. Seel, "VQF: Highly accurate IMU orientation estimation with bias estimation and
// magnetic disturbance rejection", Information Fusion 91 (2023) 187-204 (accepted manuscript:
// arXiv:2203.17024). The authors' MIT-licensed code (dlaidig/vqf) was read to understand behaviour the
// paper leaves to the implementation (marked "[impl]" below); this file is written anew.
// Algorithm/line/equation numbers follow the arXiv manuscript as transcribed in public readings of it
// (Algorithm 1 lines 1-21; eq. 8 for the filter cutoff; eqs. 19 and 42 and Appendices C-E for the bias
// filter; Appendix A.2 for the filter start); the paper's text itself was not at hand here.
//
// The estimate is a product of three parts (Algorithm 1, line 21):
//
//   q_E<-S = (delta @ z) (x) q_Ei<-Ii (x) q_Ii<-S
//            heading      inclination   strapdown
//
//   q_Ii<-S   gyro strapdown integration, exact exponential (line 8): the "almost-inertial" frame Ii drifts
//             only with the gyro's errors;
//   q_Ei<-Ii  inclination correction, a rotation of that frame: the accelerometer is rotated into Ii
//             (line 9), low-pass filtered there with a 2nd-order Butterworth of time constant tau_acc
//             (line 10), rotated into Ei (line 11) and the smallest rotation taking it to vertical is applied
//             to q_Ei<-Ii (lines 12-14);
//   delta     heading offset of the 9D frame E to the 6D frame Ei, a scalar: the horizontal direction of the
//             field in Ei (lines 17-18) drives a first-order filter of time constant tau_mag (line 19), so
//             the magnetometer never tilts the estimate.
//
// Extensions of the full VQF (all three can be switched off, leaving the basic filter):
//   rest detection    gyro and accelerometer are low-passed in the sensor frame (Butterworth, rest_filter_tau);
//                     rest = the norm of each sensor's deviation from its low-pass below rest_th_gyr /
//                     rest_th_acc, and every low-passed gyro component below bias_clip, for rest_min_t;
//   bias estimation   a 3-state Kalman filter on the gyro bias b (P, V, W from the sigma parameters): at rest
//                     the low-passed gyro is a direct measurement (C = I); in motion the inclination
//                     correction is (eq. 42) R_6D (b - b_hat) = -[c_x, c_y, *]/Ts, R and R b_hat low-passed
//                     like the accelerometer, with a weak artificial zero measurement of the vertical part;
//   mag disturbance   the field's norm and dip (in Ei) are compared with a reference; outside mag_norm_th /
//                     mag_dip_th the heading correction is off for up to mag_max_rejection_time, then slowed
//                     by mag_rejection_factor; a new homogeneous field is accepted after mag_new_time of
//                     motion (mag_new_first_time when there is no reference yet).
//
// Parameters are the paper's VQFParams defaults, as physical quantities in SI units (rad, rad/s, s, m/s^2);
// every coefficient is derived from them and the sensor's own time step: a sample may carry any subset of
// gyro/accel/mag (VQF's updateGyr/updateAcc/updateMag, in that order), and each sensor's filters use the
// time since that sensor's previous sample. The coefficients are recomputed when that time step changes.
// The low-pass filters are kept in direct form I (state = the signal history, independent of the
// coefficients), so a changed time step simply uses new coefficients on the same history.
//
// Initialisation: VQF's own, from the first samples (each low-pass starts from the mean of its first samples,
// the heading from the running mean of the first field directions). With an attitude at initialize(), the
// filter starts there instead: Ii = Ei = the world, the accelerometer filter in steady state on gravity, no
// heading averaging, so the estimate converges from q0 with tau_acc and tau_mag. A field reference at
// initialize() sets the norm/dip reference and the heading of north (its horizontal direction; default:
// magnetic north, the field's own). A gyro bias at initialize() starts the bias estimate.
//
// Output: the 9D estimate (with delta = 0, i.e. the 6D estimate, when no magnetometer arrived), the gyro
// bias, and status: ATT_ST_MAG_REJECTED while the field is regarded as disturbed (or no reference has been
// accepted yet) on a sample carrying it, kStatusRest (bit 8, proposed ATT_ST_REST) while rest is detected,
// ATT_ST_CONVERGING during the start-up averaging of the accelerometer filter and of the heading.
#include <algorithm>
#include <attitude/plugin_frame.hpp>
#include <attitude/plugin_math.hpp>
#include <attitude/plugin_sdk.hpp>
#include <cmath>
#include <cstdint>

namespace {

using namespace attitude;
using pm::Q;
using pm::V3;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// Proposed ATT_ST_REST (not in plugin.h yet): rest detected at this sample.
constexpr uint32_t kStatusRest = 1u << 8;

// ------------------------------------------------------------------------------------------------------
// Second-order Butterworth low-pass (line 10; also rest detection, motion bias, field norm/dip).
// The time constant tau maps to the cutoff f_c = sqrt(2) / (2 pi tau) (eq. 8), for which the continuous
// filter's step response is 1 - exp(-t/tau) (cos(t/tau) + sin(t/tau)). Discretised with the bilinear
// transform, cutoff pre-warped: C = tan(pi f_c Ts), and
//   H(z) = C^2 (1 + z^-1)^2 / (D + 2 (C^2 - 1) z^-1 + (1 - sqrt2 C + C^2) z^-2),  D = C^2 + sqrt2 C + 1.
struct Butter {
  double b0 = 0, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
  bool pass = false;  // the step is longer than tau: the filter passes its input through
};

Butter butterworth(double tau, double dt) {
  Butter c;
  if (!(dt > 0.0)) return c;  // no time step: filter() holds its output
  if (dt > tau) {             // a cutoff this close to (or above) Nyquist cannot be represented
    c.pass = true;
    return c;
  }
  const double fc = std::sqrt(2.0) / (2.0 * kPi * tau);
  const double C = std::tan(kPi * fc * dt);
  const double D = C * C + std::sqrt(2.0) * C + 1.0;
  c.b0 = C * C / D;
  c.b1 = 2.0 * c.b0;
  c.b2 = c.b0;
  c.a1 = 2.0 * (C * C - 1.0) / D;
  c.a2 = (1.0 - std::sqrt(2.0) * C + C * C) / D;
  return c;
}

// First-order low-pass gain for time constant tau: k = 1 - exp(-Ts / tau) (line 19's k_mag).
double gain_from_tau(double tau, double dt) {
  if (!(dt > 0.0)) return 0.0;
  if (tau <= 0.0) return 1.0;
  return 1.0 - std::exp(-dt / tau);
}

// N channels of the Butterworth filter with its start: the first samples are averaged until they span tau
// (Appendix A.2), and the filter then starts in steady state at that mean, so that it does not depend on a
// single first sample. Each sample counts as one time step; a sample without a known step (a sensor's first
// sample) counts with the mean of the known ones.
template <int N>
struct LowPass {
  double x1[N], x2[N], y1[N], y2[N];  // input and output history (direct form I)
  double sum[N];                      // start: running sum
  double count, elapsed, known;       // start: samples, seconds of the known steps, number of known steps
  bool ready;                         // started

  void reset() { *this = LowPass{}; }
  void set_steady(const double *v) {
    for (int i = 0; i < N; ++i) x1[i] = x2[i] = y1[i] = y2[i] = v[i];
    ready = true;
  }
  void filter(const double *x, double dt, double tau, const Butter &c, double *out) {
    if (!ready) {
      count += 1.0;
      if (dt > 0.0) {
        elapsed += dt;
        known += 1.0;
      }
      for (int i = 0; i < N; ++i) {
        sum[i] += x[i];
        out[i] = sum[i] / count;
      }
      if (known > 0.0 && count * (elapsed / known) >= tau) set_steady(out);
      return;
    }
    if (!(dt > 0.0)) {  // no time has passed: keep the output
      for (int i = 0; i < N; ++i) out[i] = y1[i];
      return;
    }
    if (c.pass) {
      set_steady(x);
      for (int i = 0; i < N; ++i) out[i] = x[i];
      return;
    }
    for (int i = 0; i < N; ++i) {
      const double y = c.b0 * x[i] + c.b1 * x1[i] + c.b2 * x2[i] - c.a1 * y1[i] - c.a2 * y2[i];
      x2[i] = x1[i];
      x1[i] = x[i];
      y2[i] = y1[i];
      y1[i] = y;
      out[i] = y;
    }
  }
};

// ------------------------------------------------------------------------------------------------------
// 3x3 matrices, row-major.
struct M3 {
  double m[9];
};
M3 identity3() {
  return {{1, 0, 0, 0, 1, 0, 0, 0, 1}};
}
M3 mul(const M3 &a, const M3 &b) {
  M3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.m[3 * i + j] = a.m[3 * i] * b.m[j] + a.m[3 * i + 1] * b.m[3 + j] + a.m[3 * i + 2] * b.m[6 + j];
  return r;
}
M3 transpose(const M3 &a) {
  return {{a.m[0], a.m[3], a.m[6], a.m[1], a.m[4], a.m[7], a.m[2], a.m[5], a.m[8]}};
}
// Inverse by the adjugate; false if the matrix is numerically singular.
bool inverse(const M3 &a, M3 &r) {
  const double *m = a.m;
  const double c00 = m[4] * m[8] - m[5] * m[7], c01 = m[5] * m[6] - m[3] * m[8], c02 = m[3] * m[7] - m[4] * m[6];
  const double det = m[0] * c00 + m[1] * c01 + m[2] * c02;
  const double scale = std::fabs(m[0] * m[4] * m[8]) + 1e-300;
  if (!std::isfinite(det) || std::fabs(det) < 1e-12 * scale) return false;
  const double k = 1.0 / det;
  r = {{c00 * k, (m[2] * m[7] - m[1] * m[8]) * k, (m[1] * m[5] - m[2] * m[4]) * k,  //
        c01 * k, (m[0] * m[8] - m[2] * m[6]) * k, (m[2] * m[3] - m[0] * m[5]) * k,  //
        c02 * k, (m[1] * m[6] - m[0] * m[7]) * k, (m[0] * m[4] - m[1] * m[3]) * k}};
  return true;
}
// R(q): body -> world, row-major.
M3 rotation_matrix(const Q &q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  return {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
           2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),  //
           2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
}

double wrap_pi(double a) {
  return std::remainder(a, 2.0 * kPi);
}
double clip(double v, double lim) {
  return std::clamp(v, -lim, lim);
}

// ------------------------------------------------------------------------------------------------------
struct Params {
  double tau_acc;                   // s: accelerometer low-pass time constant (inclination correction)
  double tau_mag;                   // s: heading correction time constant
  bool motion_bias;                 // gyro bias estimation in motion (from the inclination correction)
  bool rest_bias;                   // rest detection and gyro bias estimation at rest
  bool mag_rejection;               // magnetic disturbance detection and rejection
  double bias_sigma_init;           // rad/s: initial bias uncertainty (std)
  double bias_forgetting_time;      // s: time for the bias uncertainty to grow from 0 to 0.1 deg/s
  double bias_clip;                 // rad/s: largest bias (and bias measurement error) accepted
  double bias_sigma_motion;         // rad/s: converged bias uncertainty from motion updates
  double bias_vertical_forgetting;  // relative weight of the zero measurement of the vertical bias in motion
  double bias_sigma_rest;           // rad/s: converged bias uncertainty from rest updates
  double rest_min_t;                // s: rest after this long within the thresholds
  double rest_filter_tau;           // s: rest detection low-pass time constant
  double rest_th_gyr;               // rad/s: rest threshold, gyro deviation from its low-pass
  double rest_th_acc;               // m/s^2: rest threshold, accelerometer deviation from its low-pass
  double mag_current_tau;           // s: low-pass of the current field norm and dip; 0 = none
  double mag_ref_tau;               // s: adaptation of the field reference to the undisturbed field
  double mag_norm_th;               // relative norm deviation regarded as a disturbance
  double mag_dip_th;                // rad: dip deviation regarded as a disturbance
  double mag_new_time;              // s: motion time after which a new homogeneous field is accepted
  double mag_new_first_time;        // s: the same when there is no reference yet
  double mag_new_min_gyr;           // rad/s: only motion faster than this counts towards mag_new_time
  double mag_min_undisturbed_time;  // s: time within the thresholds before the field is undisturbed again
  double mag_max_rejection_time;    // s: longest full rejection of the heading correction
  double mag_rejection_factor;      // slow-down of the heading correction after that (and recovery rate)
};

class Vqf {
 public:
  using Params = ::Params;

  static sdk::FilterInfo info() {
    return {"vqf",
            "VQF versatile quaternion-based filter",
            "1.0.0",
            "attitude",
            "Laidig & Seel, Information Fusion 91 (2023), arXiv:2203.17024: gyro strapdown integration, "
            "inclination correction from the accelerometer low-passed in an almost-inertial frame, heading "
            "as a separate scalar offset; rest detection, gyro bias Kalman filter at rest and in motion, "
            "magnetic disturbance rejection. Multi-rate: each sensor uses its own time step.",
            ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG | ATT_CAP_OUT_GYRO_BIAS | ATT_CAP_REALTIME_SAFE |
                ATT_CAP_DETERMINISTIC | ATT_CAP_FRAME_NED};
  }

  static sdk::ParamTable<Params> param_table() {
    using P = Params;
    return {
        sdk::real<P>(1, "tau_acc", &P::tau_acc, 3.0, 1e-3, 1e4, "s",
                     "accelerometer low-pass time constant, s (2nd-order Butterworth, f_c = sqrt(2)/(2 pi tau)); "
                     "larger trusts the gyro more",
                     sdk::kRuntime),
        sdk::real<P>(2, "tau_mag", &P::tau_mag, 9.0, 0.0, 1e4, "s",
                     "heading correction time constant, s (first-order); 0 takes the heading from each sample",
                     sdk::kRuntime),
        sdk::boolean<P>(3, "motion_bias_estimation", &P::motion_bias, true,
                        "estimate the gyro bias in motion from the inclination correction"),
        sdk::boolean<P>(4, "rest_bias_estimation", &P::rest_bias, true,
                        "detect rest and estimate the gyro bias at rest"),
        sdk::boolean<P>(5, "mag_disturbance_rejection", &P::mag_rejection, true,
                        "detect magnetic disturbances (norm and dip) and reject the heading correction meanwhile"),
        sdk::real<P>(6, "bias_sigma_init", &P::bias_sigma_init, 0.5 * kDeg, 1e-6, 1.0, "rad/s",
                     "initial gyro bias uncertainty (std), rad/s (paper: 0.5 deg/s)"),
        sdk::real<P>(7, "bias_forgetting_time", &P::bias_forgetting_time, 100.0, 1e-3, 1e7, "s",
                     "time in which the bias uncertainty grows from 0 to 0.1 deg/s, s (the Kalman filter's "
                     "process noise)"),
        sdk::real<P>(8, "bias_clip", &P::bias_clip, 2.0 * kDeg, 1e-6, 1.0, "rad/s",
                     "largest gyro bias and bias measurement error, rad/s (paper: 2 deg/s); also a rest "
                     "condition on the low-passed gyro"),
        sdk::real<P>(9, "bias_sigma_motion", &P::bias_sigma_motion, 0.1 * kDeg, 1e-6, 1.0, "rad/s",
                     "converged bias uncertainty from motion updates, rad/s (paper: 0.1 deg/s)"),
        sdk::real<P>(10, "bias_vertical_forgetting_factor", &P::bias_vertical_forgetting, 1e-4, 0.0, 1.0, "",
                     "relative weight of the zero measurement that makes the unobservable vertical bias "
                     "decay in motion"),
        sdk::real<P>(11, "bias_sigma_rest", &P::bias_sigma_rest, 0.03 * kDeg, 1e-6, 1.0, "rad/s",
                     "converged bias uncertainty from rest updates, rad/s (paper: 0.03 deg/s)"),
        sdk::real<P>(12, "rest_min_t", &P::rest_min_t, 1.5, 0.0, 1e4, "s",
                     "rest is detected after this long within the rest thresholds, s"),
        sdk::real<P>(13, "rest_filter_tau", &P::rest_filter_tau, 0.5, 1e-3, 1e4, "s",
                     "time constant of the rest detection low-pass (2nd-order Butterworth), s"),
        sdk::real<P>(14, "rest_th_gyr", &P::rest_th_gyr, 2.0 * kDeg, 0.0, 10.0, "rad/s",
                     "rest threshold on the gyro's deviation from its low-pass (norm), rad/s (paper: 2 deg/s)"),
        sdk::real<P>(15, "rest_th_acc", &P::rest_th_acc, 0.5, 0.0, 100.0, "m/s^2",
                     "rest threshold on the accelerometer's deviation from its low-pass (norm), m/s^2"),
        sdk::real<P>(16, "mag_current_tau", &P::mag_current_tau, 0.05, 0.0, 100.0, "s",
                     "low-pass time constant of the current field norm and dip, s; 0 uses them unfiltered"),
        sdk::real<P>(17, "mag_ref_tau", &P::mag_ref_tau, 20.0, 0.0, 1e4, "s",
                     "time constant of the field reference's adaptation to the undisturbed field, s"),
        sdk::real<P>(18, "mag_norm_th", &P::mag_norm_th, 0.1, 0.0, 10.0, "",
                     "relative deviation of the field norm from the reference that is a disturbance"),
        sdk::real<P>(19, "mag_dip_th", &P::mag_dip_th, 10.0 * kDeg, 0.0, kPi, "rad",
                     "deviation of the field dip from the reference that is a disturbance, rad (paper: 10 deg)"),
        sdk::real<P>(20, "mag_new_time", &P::mag_new_time, 20.0, 0.0, 1e5, "s",
                     "a different homogeneous field is accepted after this much motion time in it, s"),
        sdk::real<P>(21, "mag_new_first_time", &P::mag_new_first_time, 5.0, 0.0, 1e5, "s",
                     "the same for the first field, when there is no reference yet, s"),
        sdk::real<P>(22, "mag_new_min_gyr", &P::mag_new_min_gyr, 20.0 * kDeg, 0.0, 100.0, "rad/s",
                     "only motion with a low-passed gyro norm above this counts for mag_new_time, rad/s "
                     "(paper: 20 deg/s)"),
        sdk::real<P>(23, "mag_min_undisturbed_time", &P::mag_min_undisturbed_time, 0.5, 0.0, 1e4, "s",
                     "time within the thresholds after which the field is undisturbed again, s"),
        sdk::real<P>(24, "mag_max_rejection_time", &P::mag_max_rejection_time, 60.0, 0.0, 1e6, "s",
                     "longest full rejection of the heading correction during a disturbance, s"),
        sdk::real<P>(25, "mag_rejection_factor", &P::mag_rejection_factor, 2.0, 1.0, 1e3, "",
                     "slow-down of the heading correction after mag_max_rejection_time; the rejection time "
                     "recovers this much faster in an undisturbed field"),
    };
  }

  // Everything that evolves (saved and restored by the state extension); params and coefficients are apart.
  struct State {
    Q gyr_q;       // q_Ii<-S, strapdown integration
    Q acc_q;       // q_Ei<-Ii, inclination correction
    double delta;  // rad: heading of Ei in E (9D = (delta @ z) (x) 6D)
    bool has_attitude;
    bool rest;
    bool mag_dist;
    bool mag_seen;
    LowPass<3> acc_lp;  // accelerometer in Ii
    double acc_lp_out[3];
    double k_mag_init;       // start-up heading gain 1, 1/2, 1/3, ... (0 when done)
    double bias[3];          // rad/s
    double P[9];             // (rad/s)^2, bias covariance
    LowPass<9> motion_r_lp;  // R_6D, low-passed like the accelerometer
    LowPass<2> motion_b_lp;  // (R_6D b_hat)_xy, the same
    double rest_t;           // s within the rest thresholds
    LowPass<3> rest_gyr_lp;
    double rest_gyr[3];  // low-passed gyro, rad/s
    LowPass<3> rest_acc_lp;
    double rest_acc[3];
    double mag_ref_norm, mag_ref_dip;  // reference field (0 norm = none yet)
    double mag_ref_heading;            // rad: heading of the given reference (0 = magnetic north)
    double mag_undisturbed_t, mag_reject_t;
    double mag_cand_norm, mag_cand_dip, mag_cand_t;
    double mag_norm_dip[2];
    LowPass<2> mag_norm_dip_lp;
    int64_t t_gyr, t_acc, t_mag;  // ns, each sensor's previous sample
    bool have_t_gyr, have_t_acc, have_t_mag;
  } state{};

  explicit Vqf(const sdk::CreateContext &ctx) : world_(ctx.world_frame) {}

  void initialize(const Params &p, const sdk::Init &init) {
    state = State{};
    State &s = state;
    s.mag_dist = true;
    s.k_mag_init = 1.0;
    const double p0 = p.bias_sigma_init * p.bias_sigma_init;
    s.P[0] = s.P[4] = s.P[8] = p0;
    s.mag_reject_t = p.mag_max_rejection_time;  // [impl] the rejection timer starts at its limit
    s.mag_cand_norm = -1.0;
    if (init.has_gyro_bias) {
      s.bias[0] = clip(init.gyro_bias0.x, p.bias_clip);
      s.bias[1] = clip(init.gyro_bias0.y, p.bias_clip);
      s.bias[2] = clip(init.gyro_bias0.z, p.bias_clip);
    }
    if (init.has_attitude) {
      // Start from q0: Ii = Ei = the world at the start, the accelerometer filter in steady state on
      // gravity there, no start-up averaging of the heading. The filters then converge from q0 with their
      // own time constants.
      s.gyr_q = world_.to_enu(pm::q4(init.q0));
      const double up[3] = {0.0, 0.0, init.gravity};
      s.acc_lp.set_steady(up);
      for (int i = 0; i < 3; ++i) s.acc_lp_out[i] = up[i];
      s.k_mag_init = 0.0;
      s.has_attitude = true;
    }
    if (init.has_mag_ref) {
      const V3 m = world_.to_enu(pm::v3(init.mag_ref));
      const double n = pm::norm(m);
      s.mag_ref_norm = n;
      s.mag_ref_dip = -std::asin(std::clamp(m.z / n, -1.0, 1.0));
      s.mag_ref_heading = std::hypot(m.x, m.y) > 0.0 ? std::atan2(m.x, m.y) : 0.0;
    }
    if (init.has_time) {
      s.t_gyr = s.t_acc = s.t_mag = init.t_ns;
      s.have_t_gyr = s.have_t_acc = s.have_t_mag = true;
    }
    gc_ = GyrCoeffs{};
    ac_ = AccCoeffs{};
    mc_ = MagCoeffs{};
  }

  void update(const Params &p, const sdk::Sample &smp, att_output &out) {
    const att_sample &r = *smp.raw;
    const bool gyro_ok = sdk::usable_gyro(r) && std::isfinite(sdk::norm3(r.gyro));
    const bool acc_ok = sdk::usable(r, ATT_S_ACCEL, r.accel);
    const bool mag_ok = sdk::usable(r, ATT_S_MAG, r.mag);
    out.status = sdk::skipped_bits(gyro_ok, acc_ok, mag_ok);
    if (gyro_ok) update_gyr(p, pm::v3(r.gyro), step(r.t_ns, state.t_gyr, state.have_t_gyr));
    if (acc_ok) update_acc(p, pm::v3(r.accel), step(r.t_ns, state.t_acc, state.have_t_acc));
    if (mag_ok) {
      update_mag(p, pm::v3(r.mag), step(r.t_ns, state.t_mag, state.have_t_mag));
      if (p.mag_rejection && state.mag_dist) out.status |= ATT_ST_MAG_REJECTED;
    }
    if (state.rest) out.status |= kStatusRest;
    out.gyro_bias = {state.bias[0], state.bias[1], state.bias[2]};
    out.valid = ATT_O_GYRO_BIAS;
    if (!state.has_attitude) {  // no accelerometer sample yet (and no initial attitude)
      out.status |= ATT_ST_UNINITIALIZED;
      return;
    }
    if (!state.acc_lp.ready || (state.mag_seen && state.k_mag_init > 0.0)) out.status |= ATT_ST_CONVERGING;
    out.q = pm::to_att(world_.from_enu(quat_9d()));
    out.valid |= ATT_O_ATTITUDE;
  }

 private:
  // Coefficients derived from the parameters and one sensor's time step (recomputed when either changes).
  struct GyrCoeffs {
    double dt = -1.0;
    Butter rest_lp;
  };
  struct AccCoeffs {
    double dt = -1.0, tau_acc = -1.0;
    Butter acc_lp, rest_lp;
    double bias_v = 0.0;                                    // (rad/s)^2 per step: process noise
    double w_motion = 0.0, w_vertical = 0.0, w_rest = 0.0;  // (rad/s)^2: measurement noise
  };
  struct MagCoeffs {
    double dt = -1.0, tau_mag = -1.0;
    double k_mag = 0.0, k_ref = 0.0;
    Butter norm_dip_lp;
  };

  const GyrCoeffs &gyr_coeffs(const Params &p, double dt) {
    if (dt != gc_.dt) {
      gc_.dt = dt;
      gc_.rest_lp = butterworth(p.rest_filter_tau, dt);
    }
    return gc_;
  }
  const AccCoeffs &acc_coeffs(const Params &p, double dt) {
    if (dt != ac_.dt || p.tau_acc != ac_.tau_acc) {
      ac_.dt = dt;
      ac_.tau_acc = p.tau_acc;
      ac_.acc_lp = butterworth(p.tau_acc, dt);
      ac_.rest_lp = butterworth(p.rest_filter_tau, dt);
      // Kalman filter parametrisation (Appendices C-E): the process noise makes the variance grow from 0 to
      // (0.1 deg/s)^2 in bias_forgetting_time; a measurement noise w = sigma^4 / v + sigma^2 makes the
      // variance converge to sigma^2 under continuous updates (the stationary Riccati solution).
      const double s01 = 0.1 * kDeg;
      ac_.bias_v = s01 * s01 * dt / p.bias_forgetting_time;
      const double pm2 = p.bias_sigma_motion * p.bias_sigma_motion;
      const double pr2 = p.bias_sigma_rest * p.bias_sigma_rest;
      ac_.w_motion = dt > 0.0 ? pm2 * pm2 / ac_.bias_v + pm2 : 0.0;
      ac_.w_vertical = ac_.w_motion / std::max(p.bias_vertical_forgetting, 1e-10);
      ac_.w_rest = dt > 0.0 ? pr2 * pr2 / ac_.bias_v + pr2 : 0.0;
    }
    return ac_;
  }
  const MagCoeffs &mag_coeffs(const Params &p, double dt) {
    if (dt != mc_.dt || p.tau_mag != mc_.tau_mag) {
      mc_.dt = dt;
      mc_.tau_mag = p.tau_mag;
      mc_.k_mag = gain_from_tau(p.tau_mag, dt);
      mc_.k_ref = gain_from_tau(p.mag_ref_tau, dt);
      mc_.norm_dip_lp = p.mag_current_tau > 0.0 ? butterworth(p.mag_current_tau, dt) : Butter{};
    }
    return mc_;
  }

  // Time since this sensor's previous sample (0 = unknown: its first sample), and the clock advanced.
  static double step(int64_t t, int64_t &t_prev, bool &have) {
    const double dt = (have && t > t_prev) ? static_cast<double>(t - t_prev) * 1e-9 : 0.0;
    t_prev = t;
    have = true;
    return dt;
  }

  Q quat_6d() const { return state.acc_q * state.gyr_q; }  // line 15
  Q quat_9d() const {                                      // line 21
    const double h = 0.5 * state.delta;
    return pm::normalized(Q{std::cos(h), 0.0, 0.0, std::sin(h)} * quat_6d());
  }

  void update_gyr(const Params &p, const V3 &g, double dt) {
    State &s = state;
    if (p.rest_bias || p.mag_rejection) {
      // Rest detection, gyro part: deviation from the low-pass, and the low-pass itself below bias_clip
      // (a large constant rate is not rest). The low-pass also serves the new-field motion check.
      const double x[3] = {g.x, g.y, g.z};
      s.rest_gyr_lp.filter(x, dt, p.rest_filter_tau, gyr_coeffs(p, dt).rest_lp, s.rest_gyr);
      const double d0 = g.x - s.rest_gyr[0], d1 = g.y - s.rest_gyr[1], d2 = g.z - s.rest_gyr[2];
      const double dev2 = d0 * d0 + d1 * d1 + d2 * d2;
      if (dev2 >= p.rest_th_gyr * p.rest_th_gyr || std::fabs(s.rest_gyr[0]) > p.bias_clip ||
          std::fabs(s.rest_gyr[1]) > p.bias_clip || std::fabs(s.rest_gyr[2]) > p.bias_clip) {
        s.rest_t = 0.0;
        s.rest = false;
      }
    }
    // Strapdown integration with the bias removed, exact for a rate constant over the step (line 8):
    // q_Ii<-S = q_Ii<-S (x) (Ts |w| @ w/|w|).
    if (dt > 0.0) s.gyr_q = pm::integrate_exact(s.gyr_q, g - V3{s.bias[0], s.bias[1], s.bias[2]}, dt);
  }

  void update_acc(const Params &p, const V3 &a, double dt) {
    State &s = state;
    const AccCoeffs &c = acc_coeffs(p, dt);
    if (p.rest_bias) {  // rest detection, accelerometer part, and the rest timer
      const double x[3] = {a.x, a.y, a.z};
      s.rest_acc_lp.filter(x, dt, p.rest_filter_tau, c.rest_lp, s.rest_acc);
      const double d0 = a.x - s.rest_acc[0], d1 = a.y - s.rest_acc[1], d2 = a.z - s.rest_acc[2];
      if (d0 * d0 + d1 * d1 + d2 * d2 >= p.rest_th_acc * p.rest_th_acc) {
        s.rest_t = 0.0;
        s.rest = false;
      } else {
        s.rest_t += dt;
        if (s.rest_t >= p.rest_min_t) s.rest = true;
      }
    }

    // Inclination correction (lines 9-14).
    const V3 a_i = pm::rotate(s.gyr_q, a);  // line 9: into the almost-inertial frame Ii
    const double ai[3] = {a_i.x, a_i.y, a_i.z};
    s.acc_lp.filter(ai, dt, p.tau_acc, c.acc_lp, s.acc_lp_out);  // line 10
    const V3 a_e = pm::normalized(pm::rotate(s.acc_q, V3{s.acc_lp_out[0], s.acc_lp_out[1], s.acc_lp_out[2]}));  // 11-12
    // line 13-14: the smallest rotation taking a_e to [0 0 1], applied to the inertial frame:
    // q = [q_w, a_y / (2 q_w), -a_x / (2 q_w), 0], q_w = sqrt((a_z + 1) / 2).
    const double qw = std::sqrt(std::max(0.0, (a_e.z + 1.0) * 0.5));
    const Q corr = qw > 1e-6 ? Q{qw, 0.5 * a_e.y / qw, -0.5 * a_e.x / qw, 0.0}
                             : Q{0.0, 1.0, 0.0, 0.0};  // a_e within 1e-4 deg of down: turn by 180 deg
    s.acc_q = pm::normalized(corr * s.acc_q);
    s.has_attitude = true;

    if (p.motion_bias || p.rest_bias) estimate_bias(p, c, a_e, dt);
  }

  // Gyro bias Kalman filter (state b, covariance P), one step per accelerometer sample.
  void estimate_bias(const Params &p, const AccCoeffs &c, const V3 &a_e, double dt) {
    State &s = state;
    // Motion measurement (eqs. 19, 42): with R = R(q_6D), in steady state R (b - b_hat) = -[c_x, c_y, *]/Ts for
    // the inclination correction c = [a_y, -a_x, 0] just applied. R and R b_hat are low-passed like the
    // accelerometer (tau_acc), so that both sides see the same filter.
    M3 R = rotation_matrix(quat_6d());
    const double rb[2] = {R.m[0] * s.bias[0] + R.m[1] * s.bias[1] + R.m[2] * s.bias[2],
                          R.m[3] * s.bias[0] + R.m[4] * s.bias[1] + R.m[5] * s.bias[2]};
    M3 Rf{};
    s.motion_r_lp.filter(R.m, dt, p.tau_acc, c.acc_lp, Rf.m);
    double rb_lp[2];
    s.motion_b_lp.filter(rb, dt, p.tau_acc, c.acc_lp, rb_lp);

    double e[3], w[3];
    M3 C = Rf;
    bool measure = true;
    if (s.rest && p.rest_bias) {  // rest: the low-passed gyro measures the bias directly
      for (int i = 0; i < 3; ++i) {
        e[i] = s.rest_gyr[i] - s.bias[i];
        w[i] = c.w_rest;
      }
      C = identity3();
    } else if (p.motion_bias) {
      const double *f = Rf.m;
      const double *b = s.bias;
      e[0] = -a_e.y / dt + rb_lp[0] - (f[0] * b[0] + f[1] * b[1] + f[2] * b[2]);
      e[1] = a_e.x / dt + rb_lp[1] - (f[3] * b[0] + f[4] * b[1] + f[5] * b[2]);
      e[2] = -(f[6] * b[0] + f[7] * b[1] + f[8] * b[2]);  // artificial zero measurement, vertical
      w[0] = w[1] = c.w_motion;
      w[2] = c.w_vertical;
    } else {
      measure = false;
    }

    // Prediction: P = P + V (also without a measurement), each variance capped at the initial one.
    const double p0 = p.bias_sigma_init * p.bias_sigma_init;
    for (int i : {0, 4, 8})
      if (s.P[i] < p0) s.P[i] += c.bias_v;
    if (!measure || !(dt > 0.0)) return;  // no time step: no measurement noise model (w would be infinite)

    // Update: K = P C^T (W + C P C^T)^-1, b += K e, P -= K C P; e and b clipped to bias_clip (this also
    // bounds the effect of the large first inclination correction).
    for (double &ei : e) ei = clip(ei, p.bias_clip);
    M3 P{};
    std::copy(s.P, s.P + 9, P.m);
    const M3 PCt = mul(P, transpose(C));
    M3 S = mul(C, PCt);
    S.m[0] += w[0];
    S.m[4] += w[1];
    S.m[8] += w[2];
    M3 Si;
    if (!inverse(S, Si)) return;
    const M3 K = mul(PCt, Si);
    for (int i = 0; i < 3; ++i) s.bias[i] += K.m[3 * i] * e[0] + K.m[3 * i + 1] * e[1] + K.m[3 * i + 2] * e[2];
    const M3 KCP = mul(mul(K, C), P);
    for (int i = 0; i < 9; ++i) s.P[i] -= KCP.m[i];
    for (double &bi : s.bias) bi = clip(bi, p.bias_clip);
  }

  void update_mag(const Params &p, const V3 &m, double dt) {
    State &s = state;
    const MagCoeffs &c = mag_coeffs(p, dt);
    s.mag_seen = true;
    const V3 m_e = pm::rotate(quat_6d(), m);  // line 17: the field in the 6D frame Ei

    if (p.mag_rejection) {
      // Current norm and dip (dip > 0 for a field pointing down), optionally low-passed.
      const double n = pm::norm(m_e);
      double nd[2] = {n, -std::asin(std::clamp(m_e.z / n, -1.0, 1.0))};
      if (p.mag_current_tau > 0.0) s.mag_norm_dip_lp.filter(nd, dt, p.mag_current_tau, c.norm_dip_lp, nd);
      s.mag_norm_dip[0] = nd[0];
      s.mag_norm_dip[1] = nd[1];

      // Disturbance detection against the reference; the reference follows the undisturbed field.
      if (std::fabs(nd[0] - s.mag_ref_norm) < p.mag_norm_th * s.mag_ref_norm &&
          std::fabs(nd[1] - s.mag_ref_dip) < p.mag_dip_th) {
        s.mag_undisturbed_t += dt;
        if (s.mag_undisturbed_t >= p.mag_min_undisturbed_time) {
          s.mag_dist = false;
          s.mag_ref_norm += c.k_ref * (nd[0] - s.mag_ref_norm);
          s.mag_ref_dip += c.k_ref * (nd[1] - s.mag_ref_dip);
        }
      } else {
        s.mag_undisturbed_t = 0.0;
        s.mag_dist = true;
      }

      // New-field acceptance: a candidate field, homogeneous (within the same thresholds) for mag_new_time
      // of motion, replaces the reference while the field is regarded as disturbed. [impl] Motion is the
      // rest detector's low-passed gyro norm; the first field needs only mag_new_first_time.
      if (std::fabs(nd[0] - s.mag_cand_norm) < p.mag_norm_th * s.mag_cand_norm &&
          std::fabs(nd[1] - s.mag_cand_dip) < p.mag_dip_th) {
        const double gn =
            std::sqrt(s.rest_gyr[0] * s.rest_gyr[0] + s.rest_gyr[1] * s.rest_gyr[1] + s.rest_gyr[2] * s.rest_gyr[2]);
        if (gn >= p.mag_new_min_gyr) s.mag_cand_t += dt;
        s.mag_cand_norm += c.k_ref * (nd[0] - s.mag_cand_norm);
        s.mag_cand_dip += c.k_ref * (nd[1] - s.mag_cand_dip);
        if (s.mag_dist &&
            (s.mag_cand_t >= p.mag_new_time || (s.mag_ref_norm == 0.0 && s.mag_cand_t >= p.mag_new_first_time))) {
          s.mag_ref_norm = s.mag_cand_norm;
          s.mag_ref_dip = s.mag_cand_dip;
          s.mag_dist = false;
          s.mag_undisturbed_t = p.mag_min_undisturbed_time;
        }
      } else {
        s.mag_cand_t = 0.0;
        s.mag_cand_norm = nd[0];
        s.mag_cand_dip = nd[1];
      }
    }

    // Heading disagreement (line 18): the field's horizontal direction in Ei, from north (+y) towards east,
    // minus the reference's own (0 = magnetic north), minus the current offset.
    const double dis = wrap_pi(std::atan2(m_e.x, m_e.y) - s.mag_ref_heading - s.delta);

    double k = c.k_mag;
    if (p.mag_rejection) {  // rejection: off for up to mag_max_rejection_time, then slowed
      if (s.mag_dist) {
        if (s.mag_reject_t <= p.mag_max_rejection_time) {
          s.mag_reject_t += dt;
          k = 0.0;
        } else {
          k /= p.mag_rejection_factor;
        }
      } else {
        s.mag_reject_t = std::max(s.mag_reject_t - p.mag_rejection_factor * dt, 0.0);
      }
    }
    // Start-up: the gain is at least 1/N for the N-th sample, i.e. the heading is the running mean of the
    // first samples, until 1/N falls below Ts/tau_mag (after about tau_mag). [impl] This overrides rejection.
    if (s.k_mag_init != 0.0) {
      k = std::max(k, s.k_mag_init);
      s.k_mag_init = s.k_mag_init / (s.k_mag_init + 1.0);
      if (s.k_mag_init * p.tau_mag < dt) s.k_mag_init = 0.0;
    }
    s.delta = wrap_pi(s.delta + k * dis);  // line 19: first-order filter step
  }

  sdk::WorldFrame world_;
  GyrCoeffs gc_;
  AccCoeffs ac_;
  MagCoeffs mc_;
};

}  // namespace

ATTITUDE_PLUGIN_LIBRARY(Vqf)
