// robust's filter class: the plugin robust (robust.cpp), and the two passes of robust-smoother (plugins/smoother).
// A robust multiplicative EKF for handheld devices (phones) and body-worn IMUs: plugins/mekf's error-state
// filter (attitude + gyro bias, 6 error states; its header derives the propagation, Φ, the Farrenkopf Q and
// the exact tilt residual; the code of those steps, the Kalman update with reset and the zero-rate update is
// shared with mekf in plugins/shared/attitude/error_state_core.hpp) with the measurement models changed where the
// smartphone recordings (../shared/datasets/tyrex, Michel et al.) showed mekf to fail, and one parameter set
// that also stays below VQF on the BROAD trials.
//
// Sources (physics and papers; no peer code):
//   [M03]  F. L. Markley, "Attitude error representations for Kalman filtering", J. Guidance 26(2), 2003:
//          the multiplicative error state and its reset.
//   [MC14] F. L. Markley, J. L. Crassidis, "Fundamentals of Spacecraft Attitude Determination and Control",
//          Springer 2014, ch. 6: the MEKF with gyro bias, Farrenkopf's process noise.
//   [LS23] D. Laidig, T. Seel, "VQF", Information Fusion 91, 2023, §3-4: accelerometer low-pass in an
//          almost-inertial frame; magnetic disturbance detection on norm and dip against a reference that
//          is learnt online, and acceptance of a new homogeneous field after a confirmation time.
//   [Mi17] T. Michel, P. Genevès, H. Fourati, N. Layaïda, "Attitude estimation for indoor navigation and
//          augmented reality with smartphones", Pervasive and Mobile Computing 46, 2018: magnetometer norm
//          gate, and the observation that a perturbation is detected only after it has started (their
//          replay of the last 3 s; here the cheaper equivalent "mag_confirm", below).
//   [H64]  P. J. Huber, "Robust estimation of a location parameter", Ann. Math. Statist. 35(1), 1964: an
//          innovation clipped at c standard deviations bounds the influence of any one measurement.
//   [TW13] G. Troni, L. L. Whitcomb, "Adaptive estimation of measurement bias in three-dimensional field
//          sensors with angular-rate sensors", Robotics: Science and Systems 2013: a body-fixed sensor bias h
//          from dm/dt = −ω × (m − h), without the attitude.
//
// Conventions: Hamilton, scalar first, q = q_world_from_body, ENU world (NED is the exact rotation of the
// ENU filter's input and output), SI units, magnetometer in uT. Error state δx = [δθ_world; δb_body].
//
// What it does differently from plugins/mekf (the measurements behind each choice, and what was tried and
// left off, are in README.md's lab notebook):
//   1. Heading innovations clipped to mag_clip standard deviations (Huber [H64]): a locally distorted indoor
//      field corrects the heading at a bounded rate.
//   2. The reference field (norm, dip) learnt from the data: running mean of the accepted samples, then a
//      low-pass of time constant mag_ref_tau; the heading noise is inflated with | |m| − |m_ref| |. The
//      declination is always init.mag_ref's when given.
//   3. Disturbance gate on the field norm against that reference (mag_norm_tol): a disturbed sample is not
//      used, and after a disturbance the field must stay undisturbed for mag_clear_time before it is used
//      again (the "wait" of [Mi17]'s gate); a disturbed field that stays steady about its own mean for
//      mag_new_time becomes the reference (a new homogeneous field, [LS23]).
//   4. A phone-sized effective accelerometer noise (acc_noise) inflated with | |a_lp| − g |, on the specific
//      force low-passed in the world frame (acc_lowpass, [LS23]).
//   5. Zero-rate updates at rest (as mekf); the bias learnt in motion, by every update up to bias_max_rate and
//      by the tilt update up to tilt_bias_max_rate (its dynamic error grows with the rate; the phones' bias in
//      a recording is not the calibration's), a consider state above.
//   6. The output extrapolated by the gyro's latency: q_out = q ⊗ exp(ω gyro_delay) with the last
//      bias-corrected rate (the state, and what the measurements are compared with, stay on the gyro's clock).
//   7. The magnetometer's latency relative to the gyro estimated online from the kinematics of a constant
//      field (mag_latency.hpp): m(t) − m(t − T) = −∫ ω(s − d) × m(s) ds; the field is rotated by the attitude of
//      (estimate + mag_delay_offset) ago, mag_delay until the estimate is known.
//   8. A heading update in a clean field (norm and dip within tight tolerances of a reference learnt from such
//      samples) also corrects the gyro bias above bias_max_rate, once the latency estimate is known.
//   9. Readings held by the input across a gap (held_readings.hpp: flagged ATT_S_*_HELD for held_after): a held
//      accelerometer or magnetometer reading is not used; while the gyro is held no rate is integrated and the
//      attitude covariance grows (held_gyro_noise), so the first real samples after the gap correct quickly.
//  10. The measurement updates (tilt, zero-rate, heading, with the magnetometer's gates and references) run at
//      most every update_every seconds, each on the samples folded in since the last one: the low-passed
//      specific force, the mean gyro reading at rest, the latest field, each with the variance of one sample's
//      measurement divided by their number (the information per second unchanged; the Huber clip and the lost
//      test keep one sample's, so that a clipped heading corrects at the same rate per second). The state and
//      its covariance are propagated, and the latency estimator fed, at every sample.
//  11. While a magnetometer reading is not used (disturbed, waiting after a disturbance, out of range) the
//      heading variance grows as a random walk (mag_reject_noise): the gyro's heading drifts faster during hand
//      motion than its noise says, so the field pulls the heading back faster when it is used again.
//  12. The magnetometer's residual hard-iron offset (what the calibration left, or a magnet the device carries)
//      estimated online from the same kinematics, dm/dt + ω × m = ω × h ([TW13]; hard_iron.hpp: a
//      regularised least squares over the windows of an undisturbed field, weighted down with the device's
//      speed, since a field gradient crossed on a lever arm reads as an offset), and removed from every field
//      sample before the gates and the heading update.
// Optional, off by default: dip gate (mag_dip_tol), confirmation delay with dropping of the pending heading
// measurements at a detected onset (mag_confirm, mag_bin), a fixed latency (mag_delay_auto off),
// rate-dependent noise (acc_rate_inflation, mag_rate_inflation).
//
// The defaults are one parameter set for every recording and every device, chosen by cross-validation
// across the phone users and across halves of the BROAD trials (README.md).
//
// Robustness (from mekf): accelerometer innovation beyond lost_sigma σ re-initialises (ATT_ST_RECOVERED); P is
// symmetrised every step and reset when not positive definite; no step stores a non-finite state (a
// correction or a low-passed specific force that is not finite is not applied; the filter starts again should
// the bias or the heading sum overflow), so no copy of the state is kept per sample. Fixed-size Eigen only (no
// allocation in update()); the state (including the pending bins and the propagation history) is trivially copyable, so
// the SDK's attitude.state/1 extension saves and restores it bitwise.
#pragma once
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

#include "hard_iron.hpp"
#include "held_readings.hpp"
#include "mag_latency.hpp"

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
constexpr int kHistory = 64;                  // propagation steps kept for the magnetometer latency
constexpr int kBins = 128;                    // pending (not yet confirmed) heading measurements

enum class Mode : int { k9Axis = 0, k6Axis = 1 };

// ---------------------------------------------------------------------------------------------------
// Parameters: physical quantities, set by the host (units and defaults in param_table()).
struct Params {
  Mode mode;
  double gyro_noise;           // σ_v, rad/s/√Hz: gyro angle random walk
  double gyro_bias_rw;         // σ_u, rad/s²/√Hz: gyro bias random walk
  double init_attitude_sigma;  // rad per axis
  double init_bias_sigma;      // rad/s per axis
  double acc_noise;            // σ_a, m/s²: accelerometer error per axis at rest
  double acc_inflation;        // c, 1/√(m/s²): σ_a exp(c √| |a_lp| − g |)
  double acc_rate_inflation;   // s: tilt noise grows by this × |ω| (rad)
  double acc_lowpass;          // τ_a, s: world-frame low-pass of the specific force
  double acc_free_fall;        // fraction of g
  double lost_sigma;           // std devs of the accelerometer innovation that mean "lost"; 0 = off
  double mag_noise;            // σ_m, uT per axis
  double mag_inflation;        // k_m: σ_m,eff = √(σ_m² + (k_m (|m| − |m_ref|))²)
  double mag_rate_inflation;   // s: heading noise grows by this × |ω| (rad)
  double mag_norm_min;         // uT: absolute gates
  double mag_norm_max;         // uT
  double mag_min_angle;        // rad: reject m within this angle of the vertical
  double mag_norm_tol;         // uT: disturbed when | |m| − |m_ref| | exceeds it; 0 = off
  double mag_dip_tol;          // rad: disturbed when |dip − dip_ref| exceeds it; 0 = off
  double mag_ref_tau;          // s: adaptation time constant of the reference (norm, dip); 0 = fixed
  double mag_new_time;         // s: a disturbed but steady field becomes the reference after this; 0 = never
  double mag_clear_time;       // s: undisturbed time before the magnetometer is used again
  double mag_confirm;          // s: a heading measurement is applied this late, dropped if a disturbance starts
  double mag_bin;              // s: heading measurements are averaged over bins of this length
  double mag_delay;            // s: magnetometer latency relative to the gyro
  bool mag_ref_from_init;      // start the reference (norm, dip) from init.mag_ref rather than the data
  double mag_clip;             // std devs: heading innovation clipped to ± this × √S; 0 = off
  double bias_max_rate;        // rad/s: no bias update above this rate; 0 = off
  double tilt_bias_max_rate;   // rad/s: ... and none from the tilt update above this one; 0 = off
  double zaru_noise;           // rad/s: zero-rate update noise at rest; 0 = off
  double rest_rate;            // rad/s
  double rest_acc;             // m/s²
  double rest_time;            // s
  double gravity;              // m/s²; 0 = from the data
  double gyro_hold;            // s
  double gyro_max;             // rad/s
  double gyro_delay;           // s: gyro latency; the output is the state extrapolated by it
  bool mag_delay_auto;         // estimate the magnetometer latency online (mag_delay until it is known)
  double mag_delay_max;        // s: largest candidate latency
  double mag_delay_step;       // s: spacing of the candidates
  double mag_delay_memory;     // s: forgetting time constant of the estimator
  double mag_delay_window;     // s: length of the field's finite difference
  double mag_delay_min_rate;   // rad/s: windows with a lower mean rate are not used
  double mag_delay_norm_tol;   // uT: windows whose |m| is farther from the reference are not used; 0 = no check
  double mag_delay_min_info;   // s: used windows before the estimate replaces mag_delay
  double mag_delay_offset;     // s: added to the estimate before it is used
  double mag_delay_every;      // s: a usable window is evaluated at most this often; 0 = every sample
  double mag_clean_norm_tol;   // uT: clean field (bias learnt from the heading above bias_max_rate); 0 = off
  double mag_clean_dip_tol;    // rad: ... and dip within this of the clean reference
  double held_after;           // s: a sensor flagged held (ATT_S_*_HELD) this long is not used; 0 = off
  double held_gyro_noise;      // rad/√s: attitude process noise while the gyro is held
  double update_every;         // s: tilt, zero-rate and heading updates at most this often; 0 = every sample
  double mag_reject_noise;     // rad/√s: heading random walk while the field is not used (rejected, waiting)
  double hard_iron_prior;      // s (rad/s)²: zero prior's weight of the online hard-iron offset; 0 = off
  double hard_iron_window;     // s: its finite difference of the field
  double hard_iron_min_rate;   // rad/s: its windows' mean rate at least this ...
  double hard_iron_max_rate;   // rad/s: ... and at most this
  double hard_iron_norm_tol;   // uT: ... and their field (offset removed) within this of the reference norm
  double hard_iron_speed;      // m/s: a window's weight is divided by 1 + (peak speed / this)²; 0 = off
  double hard_iron_speed_tau;  // s: high-pass time constant of that speed (the integrated linear acceleration)
};

// 1 − e^(−dt/τ): the gain of a first-order low-pass over one step; 1 when τ = 0.
inline double lowpass_gain(double dt, double tau) {
  return tau > 0.0 ? -std::expm1(-std::max(dt, 0.0) / tau) : 1.0;
}

class Robust {
 public:
  using Params = ::Params;

  static sdk::FilterInfo info() {
    return {"robust",
            "Robust MEKF for handheld devices",
            "1.0.0",
            "attitude",
            "Multiplicative EKF with gyro bias (6 error states) for phones and body-worn IMUs: accelerometer "
            "low-passed in the world frame with noise inflated by the specific-force norm and the angular "
            "rate; magnetometer for the heading only, compensated for its latency (estimated online from dm/dt = -w x "
            "m), gated on its norm against a reference learned online (used again after a wait; a new steady "
            "field is accepted after a confirmation time), heading innovations clipped; zero-rate updates at "
            "rest. 9-axis or 6-axis mode.",
            ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG | ATT_CAP_OUT_COVARIANCE | ATT_CAP_OUT_GYRO_BIAS |
                ATT_CAP_REALTIME_SAFE | ATT_CAP_DETERMINISTIC | ATT_CAP_FRAME_NED};
  }

  static sdk::ParamTable<Params> param_table() {
    using P = Params;
    const uint32_t rt = sdk::kRuntime;
    return {
        sdk::enumeration<P, Mode>(1, "mode", &P::mode, Mode::k9Axis, {"9axis", "6axis"},
                                  "9axis: gyro + accelerometer + magnetometer; 6axis: no magnetometer (heading free)"),
        sdk::real<P>(2, "gyro_noise", &P::gyro_noise, 0.005, 1e-7, 1.0, "rad/s/sqrt(Hz)",
                     "gyro white-noise density (angle random walk)", rt),
        sdk::real<P>(3, "gyro_bias_rw", &P::gyro_bias_rw, 2e-6, 0.0, 1.0, "rad/s^2/sqrt(Hz)", "gyro bias random walk",
                     rt),
        sdk::real<P>(4, "init_attitude_sigma", &P::init_attitude_sigma, 0.3, 1e-6, 3.2, "rad",
                     "initial attitude-error standard deviation per axis (when initialize() gives none): the "
                     "first sample's TRIAD in hand motion is off by tenths of a radian"),
        sdk::real<P>(5, "init_bias_sigma", &P::init_bias_sigma, 0.005, 1e-9, 10.0, "rad/s",
                     "initial gyro-bias standard deviation per axis"),
        sdk::real<P>(6, "acc_noise", &P::acc_noise, 3.0, 1e-6, 100.0, "m/s^2",
                     "accelerometer error per axis at rest (an effective noise: the unmodelled errors of motion)", rt),
        sdk::real<P>(7, "acc_inflation", &P::acc_inflation, 0.1, 0.0, 20.0, "1/sqrt(m/s^2)",
                     "noise inflation c with the departure of the low-passed specific force from g: "
                     "sigma_a exp(c sqrt(| |a_lp| - g |))",
                     rt),
        sdk::real<P>(8, "acc_rate_inflation", &P::acc_rate_inflation, 0.0, 0.0, 10.0, "s",
                     "tilt noise added in quadrature: this times the angular rate |w| (rad)", rt),
        sdk::real<P>(9, "acc_lowpass", &P::acc_lowpass, 1.0, 0.0, 100.0, "s",
                     "time constant of the low-pass of the specific force in the world frame; 0 = off", rt),
        sdk::real<P>(10, "acc_free_fall", &P::acc_free_fall, 0.1, 0.0, 1.0, "",
                     "reject the accelerometer when |a| < acc_free_fall * g", rt),
        sdk::real<P>(11, "lost_sigma", &P::lost_sigma, 15.0, 0.0, 1e6, "",
                     "an accelerometer innovation beyond this many standard deviations re-initialises the "
                     "filter (ATT_ST_RECOVERED); 0 = never",
                     rt),
        sdk::real<P>(12, "mag_noise", &P::mag_noise, 20.0, 1e-6, 1000.0, "uT",
                     "magnetometer error per axis; heading noise mag_noise / |m horizontal|", rt),
        sdk::real<P>(13, "mag_inflation", &P::mag_inflation, 15.0, 0.0, 1000.0, "",
                     "magnetometer noise inflation k: sqrt(mag_noise^2 + (k (|m| - |m_ref|))^2)", rt),
        sdk::real<P>(14, "mag_rate_inflation", &P::mag_rate_inflation, 0.0, 0.0, 10.0, "s",
                     "heading noise added in quadrature: this times the angular rate |w| (rad)", rt),
        sdk::real<P>(15, "mag_norm_min", &P::mag_norm_min, 10.0, 0.0, 1e4, "uT", "reject |m| below this", rt),
        sdk::real<P>(16, "mag_norm_max", &P::mag_norm_max, 100.0, 0.0, 1e4, "uT", "reject |m| above this", rt),
        sdk::real<P>(17, "mag_min_angle", &P::mag_min_angle, 0.1745, 0.0, 1.5708, "rad",
                     "reject m within this angle of the vertical", rt),
        sdk::real<P>(18, "mag_norm_tol", &P::mag_norm_tol, 15.0, 0.0, 1e3, "uT",
                     "the field is disturbed while | |m| - |m_ref| | exceeds this; 0 = off", rt),
        sdk::real<P>(19, "mag_dip_tol", &P::mag_dip_tol, 0.0, 0.0, 3.2, "rad",
                     "the field is disturbed while its dip differs from the reference's by more; 0 = off", rt),
        sdk::real<P>(20, "mag_ref_tau", &P::mag_ref_tau, 20.0, 0.0, 1e5, "s",
                     "time constant of the reference's (norm, dip) adaptation to undisturbed samples; 0 = fixed", rt),
        sdk::real<P>(21, "mag_new_time", &P::mag_new_time, 5.0, 0.0, 1e4, "s",
                     "a disturbed field that stays within the tolerances of its own mean this long becomes the "
                     "reference; 0 = never",
                     rt),
        sdk::real<P>(22, "mag_clear_time", &P::mag_clear_time, 3.0, 0.0, 100.0, "s",
                     "after a disturbance, the field must stay undisturbed this long before it is used", rt),
        sdk::real<P>(23, "mag_confirm", &P::mag_confirm, 0.0, 0.0, 5.0, "s",
                     "heading measurements are applied this late; those taken in the last mag_confirm seconds "
                     "before a detected disturbance are dropped",
                     rt),
        sdk::real<P>(24, "mag_bin", &P::mag_bin, 0.05, 0.001, 1.0, "s",
                     "pending heading measurements are averaged over bins this long", rt),
        sdk::real<P>(25, "mag_delay", &P::mag_delay, 0.04, 0.0, 0.5, "s",
                     "magnetometer latency: the field is seen in the attitude of this long ago (with "
                     "mag_delay_auto: the prior, used until the online estimate is known)",
                     rt),
        sdk::real<P>(34, "mag_clip", &P::mag_clip, 0.4, 0.0, 100.0, "",
                     "the heading innovation is clipped to this many of its standard deviations (bounded "
                     "influence of one measurement); 0 = off",
                     rt),
        sdk::boolean<P>(35, "mag_ref_from_init", &P::mag_ref_from_init, false,
                        "the reference field's norm and dip start from init.mag_ref (the model field); off = "
                        "learnt from the data (their running mean, then mag_ref_tau); its declination is "
                        "always init.mag_ref's"),
        sdk::real<P>(26, "bias_max_rate", &P::bias_max_rate, 3.0, 0.0, 100.0, "rad/s",
                     "above this angular rate no update corrects the bias (faster motion's innovations carry more "
                     "latency error than bias); below it the bias is learnt in motion too, where the phones' bias "
                     "differs from the calibration's by up to 18 mrad/s; 0 = always",
                     rt),
        sdk::real<P>(53, "tilt_bias_max_rate", &P::tilt_bias_max_rate, 1.0, 0.0, 100.0, "rad/s",
                     "above this angular rate the tilt update does not correct the bias either: the "
                     "accelerometer's dynamic error (centripetal and tangential acceleration, timing) grows with "
                     "the rate, the field's does not; 0 = off",
                     rt),
        sdk::real<P>(27, "zaru_noise", &P::zaru_noise, 0.005, 0.0, 10.0, "rad/s",
                     "zero-angular-rate update at rest: noise of one gyro sample; 0 = off", rt),
        sdk::real<P>(28, "rest_rate", &P::rest_rate, 0.03, 0.0, 10.0, "rad/s", "rest: raw |w| below this ...", rt),
        sdk::real<P>(29, "rest_acc", &P::rest_acc, 0.5, 0.0, 100.0, "m/s^2", "... and | |a| - g | below this ...", rt),
        sdk::real<P>(30, "rest_time", &P::rest_time, 1.0, 0.0, 100.0, "s", "... for this long", rt),
        sdk::real<P>(31, "gravity", &P::gravity, 0.0, 0.0, 100.0, "m/s^2",
                     "g when initialize() gives none; 0 = the first accelerometer norm within [0.5, 2] x 9.80665"),
        sdk::real<P>(32, "gyro_hold", &P::gyro_hold, 0.1, 0.0, 10.0, "s",
                     "a sample without gyro propagates with the last reading up to this age", rt),
        sdk::real<P>(33, "gyro_max", &P::gyro_max, 100.0, 0.0, 1e300, "rad/s",
                     "a gyro reading beyond this norm is skipped", rt),
        sdk::real<P>(36, "gyro_delay", &P::gyro_delay, 0.0075, 0.0, 0.1, "s",
                     "gyro latency against the true motion: the output is the state extrapolated by this with the "
                     "last bias-corrected rate; 0 = off",
                     rt),
        sdk::boolean<P>(37, "mag_delay_auto", &P::mag_delay_auto, true,
                        "estimate the magnetometer latency online from dm/dt = -w x m (a grid of candidates, "
                        "the least exponentially weighted squared residual); mag_delay is used until the "
                        "estimate is known; off = mag_delay throughout"),
        sdk::real<P>(38, "mag_delay_max", &P::mag_delay_max, 0.06, 0.0, 0.2, "s", "largest candidate latency", rt),
        sdk::real<P>(39, "mag_delay_step", &P::mag_delay_step, 0.005, 0.005, 0.1, "s",
                     "spacing of the candidate latencies (at most 41 are used)", rt),
        sdk::real<P>(40, "mag_delay_memory", &P::mag_delay_memory, 30.0, 0.1, 1e5, "s",
                     "time constant of the estimator's exponential forgetting", rt),
        sdk::real<P>(41, "mag_delay_window", &P::mag_delay_window, 0.05, 0.001, 0.5, "s",
                     "length of the finite difference of the field", rt),
        sdk::real<P>(42, "mag_delay_min_rate", &P::mag_delay_min_rate, 0.5, 0.0, 100.0, "rad/s",
                     "windows with a lower mean angular rate carry no latency information and are not used", rt),
        sdk::real<P>(43, "mag_delay_norm_tol", &P::mag_delay_norm_tol, 3.0, 0.0, 1e3, "uT",
                     "windows whose field norm is farther than this from the reference are not used; 0 = no check", rt),
        sdk::real<P>(44, "mag_delay_min_info", &P::mag_delay_min_info, 2.0, 0.0, 1e4, "s",
                     "seconds of used windows (exponentially weighted) before the estimate replaces mag_delay", rt),
        sdk::real<P>(47, "mag_delay_offset", &P::mag_delay_offset, -0.012, -0.1, 0.1, "s",
                     "added to the estimated latency before it is used (the result clamped to [0, 0.2] s): the "
                     "filter's best compensation is below the kinematic estimate (see the header)",
                     rt),
        sdk::real<P>(48, "mag_delay_every", &P::mag_delay_every, 0.02, 0.0, 1.0, "s",
                     "the latency estimator evaluates a usable window at most this often (weighted by the usable "
                     "time since the last one); 0 = at every magnetometer sample",
                     rt),
        sdk::real<P>(45, "mag_clean_norm_tol", &P::mag_clean_norm_tol, 2.0, 0.0, 1e3, "uT",
                     "a heading update whose field is within this of the clean reference's norm (and within "
                     "mag_clean_dip_tol of its dip; the reference learnt from such samples) also corrects the "
                     "gyro bias above bias_max_rate; 0 = off",
                     rt),
        sdk::real<P>(46, "mag_clean_dip_tol", &P::mag_clean_dip_tol, 0.04, 0.0, 3.2, "rad",
                     "dip tolerance of the clean field (see mag_clean_norm_tol)", rt),
        sdk::real<P>(49, "held_after", &P::held_after, 0.2, 0.0, 10.0, "s",
                     "a sensor the host flags as held (ATT_S_*_HELD: no new reading since the previous sample) for "
                     "this long is taken as absent: a held accelerometer or magnetometer reading is not used, and "
                     "while the gyro is held no rate is integrated and the attitude covariance grows with "
                     "held_gyro_noise; 0 = off",
                     rt),
        sdk::real<P>(50, "held_gyro_noise", &P::held_gyro_noise, 2.0, 0.0, 100.0, "rad/sqrt(s)",
                     "attitude process noise added while the gyro is held (see held_after): the first real "
                     "accelerometer and magnetometer samples after the gap correct the attitude quickly",
                     rt),
        sdk::real<P>(51, "update_every", &P::update_every, 0.02, 0.0, 1.0, "s",
                     "the accelerometer (tilt), zero-rate and magnetometer (heading) updates run at most this often, "
                     "each on the samples folded in since the last one with its noise variance divided by their "
                     "number (the information per second unchanged); the covariance is propagated every sample; "
                     "0 = every sample",
                     rt),
        sdk::real<P>(52, "mag_reject_noise", &P::mag_reject_noise, 0.03, 0.0, 100.0, "rad/sqrt(s)",
                     "heading random walk added while a magnetometer reading is not used (disturbed, waiting "
                     "after a disturbance, out of range): the gyro's heading drifts faster than its noise says "
                     "during hand motion, so the field corrects faster when it is used again; 0 = off",
                     rt),
        sdk::real<P>(54, "hard_iron_prior", &P::hard_iron_prior, 2.0, 0.0, 1e9, "s (rad/s)^2",
                     "the magnetometer's residual hard-iron offset h is estimated online from the kinematics of "
                     "a constant field, dm/dt + w x m = w x h (no attitude or heading needed), and removed from "
                     "every field sample; its zero prior weighs as this many seconds of turning at 1 rad/s about "
                     "an axis perpendicular to it; 0 = off (no offset removed)",
                     rt),
        sdk::real<P>(55, "hard_iron_window", &P::hard_iron_window, 0.04, 0.001, 0.5, "s",
                     "length of the hard-iron estimator's finite difference of the field", rt),
        sdk::real<P>(56, "hard_iron_min_rate", &P::hard_iron_min_rate, 0.3, 0.0, 100.0, "rad/s",
                     "the hard-iron estimator uses a window whose mean rate is at least this (a slower turn "
                     "carries less of h than of the field's noise) ...",
                     rt),
        sdk::real<P>(57, "hard_iron_max_rate", &P::hard_iron_max_rate, 3.0, 0.0, 100.0, "rad/s",
                     "... and at most this (the latency's error grows with the rate) ...", rt),
        sdk::real<P>(58, "hard_iron_norm_tol", &P::hard_iron_norm_tol, 5.0, 0.0, 1e3, "uT",
                     "... and whose field norm (the offset removed) is within this of the reference's, outside a "
                     "disturbance (a local field's own gradient breaks dm/dt = -w x (m - h)); 0 = mag_norm_tol",
                     rt),
        sdk::real<P>(59, "hard_iron_speed", &P::hard_iron_speed, 0.2, 0.0, 1e3, "m/s",
                     "a hard-iron window's weight is divided by 1 + (v / this)^2, v the peak speed of the "
                     "high-passed velocity during it: a device carried on a lever arm through a field gradient "
                     "sees the gradient as an offset, in proportion to its speed; 0 = off",
                     rt),
        sdk::real<P>(60, "hard_iron_speed_tau", &P::hard_iron_speed_tau, 1.0, 0.01, 1e3, "s",
                     "high-pass time constant of that velocity (the linear acceleration integrated in the world "
                     "frame): walking's steady speed carries no lever arm and is removed",
                     rt),
    };
  }

  // A bin of pending heading measurements: weighted mean of the innovations, each shifted by the heading
  // corrections applied until it was taken (so that the mean is the innovation of any later moment).
  struct Bin {
    double t0;       // s: time of its first measurement
    double anchor;   // rad: first shifted innovation (the mean is taken about it, wrap-free)
    double sw, swz;  // Σ 1/σ², Σ (1/σ²) wrap(z + c − anchor)
    double h0, h1;   // tilt columns of the heading row
    double fold;     // samples each of its measurements stands for (update_every; 1 at every sample)
    bool clean;      // every measurement in it was in the clean field
  };

  // Everything that evolves (trivially copyable: the SDK's state extension saves and restores it). The
  // estimate (q, b, P) first.
  struct State : esk::Estimate {
    double g;                              // m/s^2
    V3 a_lp;                               // m/s^2, ENU: low-passed specific force
    esk::GyroHold gyro;                    // the last usable gyro reading
    double rate;                           // rad/s: |w - b| of the last propagation
    V3 w;                                  // rad/s, body: w - b of the last propagation
    double t;                              // s since the first attitude
    double rest_for;                       // s
    double psi_ref;                        // rad: heading of the reference field (declination)
    double psi_sin, psi_cos;               // its sine and cosine (set with it)
    double ref_norm, ref_dip;              // uT, rad: reference field
    double ref_n;                          // samples averaged into the reference (its running mean's weight)
    double cand_norm, cand_dip, cand_for;  // candidate new field while disturbed
    double clear_for;                      // s undisturbed since the last disturbance
    double heading_corr;                   // rad: sum of the heading corrections applied
    std::array<V3, kHistory> hist_r;       // body rotation vector of each propagation step
    std::array<Q, kHistory> hist_q;        // its quaternion exp(r)
    std::array<double, kHistory> hist_dt;  // its duration
    int hist_head, hist_n;
    std::array<Bin, kBins> bins;
    int bin_head, bin_n;
    double clean_norm, clean_dip, clean_n;  // uT, rad: reference of the clean field, and its samples
    bool has_clean;
    robust_latency::Estimator lat;                     // magnetometer latency estimator
    robust_hard_iron::Estimator hard_iron;             // residual hard-iron offset (hard_iron_prior)
    V3 v_hp;                                           // m/s, ENU: high-passed velocity (hard_iron_speed)
    double speed_peak;                                 // m/s: its peak norm since the last heading update
    robust_held::Track held_gyro, held_acc, held_mag;  // how long each sensor has been held (held_after)
    // Samples folded into the next measurement update (update_every): time since the last one; accelerometer
    // samples in a_lp; gyro readings at rest (their sum); magnetometer samples (their count and duration) and
    // the time since the last heading update (its own clock: a slower magnetometer's samples may all fall
    // between the accelerometer's update times).
    double since_update;
    double acc_n;
    V3 rest_sum;
    double rest_n;
    double mag_n, mag_dt, mag_since;
    bool has_attitude, has_gravity, has_a_lp, has_ref, disturbed;
  } state{};

  explicit Robust(const sdk::CreateContext &ctx) : world_(ctx.world_frame) {}

  void initialize(const Params &p, const sdk::Init &init) {
    state = State{};
    state.g = kStandardGravity;
    state.psi_cos = 1.0;  // psi_ref = 0
    init_ = init;
    if (init.has_covariance) {
      Mat3 C;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) C(i, j) = init.cov0[static_cast<std::size_t>(3 * i + j)];
      C = 0.5 * (C + C.transpose()).eval();
      if (world_.ned()) {
        const Mat3 M = rotation(pm::q_ned_from_enu());
        C = (M.transpose() * C * M).eval();
      }
      const Eigen::LLT<Mat3> llt(C);
      if (!C.allFinite() || llt.info() != Eigen::Success)
        throw sdk::Error(ATT_E_INVALID_ARG, "initial covariance is not symmetric positive definite");
      Eigen::Map<Mat3>(cov0_.data()) = C;
    }
    if (init.has_mag_ref) {
      const V3 m = world_.to_enu(pm::v3(init.mag_ref));
      const double mh = std::hypot(m.x, m.y);
      if (pm::finite(m) && mh > 0.0) {
        state.psi_ref = std::atan2(m.x, m.y);
        state.psi_sin = std::sin(state.psi_ref);
        state.psi_cos = std::cos(state.psi_ref);
        state.ref_norm = pm::norm(m);
        state.ref_dip = std::atan2(-m.z, mh);
        state.has_ref = p.mag_ref_from_init;
        state.ref_n = 1e12;
      }
    }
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
    if (acc_ok && !state.has_gravity) {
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

    const double dt = std::isfinite(s.dt) && s.dt > 0.0 ? s.dt : 0.0;
    state.t += dt;
    // Held readings (held_after): while the gyro is held the rotation is unknown (no rate is integrated, the
    // attitude covariance grows); a held accelerometer or magnetometer reading is not a measurement.
    using robust_held::flagged;
    const double after = p.held_after;
    const bool gyro_held = gyro_ok && robust_held::held(state.held_gyro, flagged(r, ATT_S_GYRO_HELD), dt, after);
    const bool acc_new = acc_ok && !robust_held::held(state.held_acc, flagged(r, ATT_S_ACCEL_HELD), dt, after);
    const bool mag_new = mag_ok && !robust_held::held(state.held_mag, flagged(r, ATT_S_MAG_HELD), dt, after);
    if (gyro_held) state.gyro.last = state.b;  // a held gyro gives no rate: the attitude holds (w - b = 0)
    predict(p, dt, gyro_ok && !gyro_held, r.gyro);
    if (gyro_held && dt > 0.0) grow_attitude_covariance(p.held_gyro_noise * p.held_gyro_noise * dt);
    if (p.mag_delay_auto && nine && dt > 0.0) {
      const robust_latency::V w{state.w.x, state.w.y, state.w.z}, m{r.mag.x, r.mag.y, r.mag.z};
      state.lat.add(latency_config(p), dt, w, mag_new ? &m : nullptr, state.has_ref ? state.ref_norm : 0.0);
    }
    if (nine && p.hard_iron_prior > 0.0 && p.hard_iron_speed > 0.0) track_speed(p, acc_ok, r.accel, dt);
    freeze_bias_ = p.bias_max_rate > 0.0 && state.rate > p.bias_max_rate;
    // The measurement updates run when due (update_every), each on the samples folded in since the last one.
    const bool due = measurement_due(p, dt);
    if (p.zaru_noise > 0.0) update_rest(p, dt, due, gyro_ok && !gyro_held, r.gyro, acc_new, r.accel);
    if (acc_ok && !acc_new) out.status |= ATT_ST_ACCEL_REJECTED;
    if (mag_ok && !mag_new) out.status |= ATT_ST_MAG_REJECTED;
    if (acc_new && !lowpass_accel(p, pm::v3(r.accel), dt)) out.status |= ATT_ST_ACCEL_REJECTED;
    const Outcome acc = due && state.acc_n > 0.0 ? update_tilt(p) : Outcome::kDone;
    if (acc == Outcome::kLost) {  // a garbage rate integrated, say: start again from this sample
      restart_from(p, r, gyro_ok, acc_ok, mag_ok);
      out.status |= ATT_ST_RECOVERED;
      write(p, out);
      return;
    }
    if (acc == Outcome::kRejected) out.status |= ATT_ST_ACCEL_REJECTED;
    if (mag_new) {
      state.mag_n += 1.0;
      state.mag_dt += dt;
    }
    if (mag_new && mag_due(p, dt)) {
      const double n = state.mag_n, mdt = state.mag_dt;
      state.mag_n = 0.0;
      state.mag_dt = 0.0;
      const V3 m = p.hard_iron_prior > 0.0 ? remove_hard_iron(p, pm::v3(r.mag), mdt) : pm::v3(r.mag);
      if (!update_mag(p, m, mdt, n)) {  // rejected: the heading drifts unobserved meanwhile
        out.status |= ATT_ST_MAG_REJECTED;
        grow_heading_covariance(p.mag_reject_noise * p.mag_reject_noise * mdt);
      }
    }
    apply_confirmed(p);

    Eigen::Map<Mat6> P(state.P.data());
    P = 0.5 * (P + P.transpose()).eval();
    // Every step keeps these finite (the quaternion is renormalised, a non-finite correction or low-passed
    // force is not applied); only an overflow of the bias or of the heading sum could end here: start again.
    if (!pm::finite(state.q) || !pm::finite(state.b) || !pm::finite(state.a_lp) || !std::isfinite(state.heading_corr)) {
      state.b = V3{};
      state.a_lp = V3{};
      state.heading_corr = 0.0;
      restart_from(p, r, gyro_ok, acc_ok, mag_ok);
      out.status |= ATT_ST_RECOVERED;
    }
    state.q = pm::normalized(state.q);
    if (!spd(P)) {
      P = initial_covariance(p, false);
      out.status |= ATT_ST_RECOVERED;
    }
    write(p, out);
  }

  // The magnetometer latency in use: the online estimate plus mag_delay_offset once known, mag_delay before (or
  // when off).
  double mag_latency(const Params &p) const { return mag_latency_plus(p, p.mag_delay_offset); }

  // The latency of the field's kinematics, without mag_delay_offset (the heading's compensation): the hard-iron
  // estimator's windows pair the field with the rotation the body made when it was measured.
  double kinematic_mag_latency(const Params &p) const { return mag_latency_plus(p, 0.0); }

 private:
  using Outcome = esk::Tilt;

  // The online latency estimate plus `offset` (s), clamped to [0, 0.2] s, once known; mag_delay before (or off).
  double mag_latency_plus(const Params &p, double offset) const {
    if (!p.mag_delay_auto) return p.mag_delay;
    const double e = state.lat.estimate(latency_config(p), -1.0);
    return e < 0.0 ? p.mag_delay : std::clamp(e + offset, 0.0, 0.2);
  }

  // Starts again from this sample (TRIAD or the tilt); the reference field and gravity stay.
  void restart_from(const Params &p, const att_sample &r, bool gyro_ok, bool acc_ok, bool mag_ok) {
    state.has_attitude = false;
    state.has_a_lp = false;
    state.rest_for = 0.0;
    state.bin_n = 0;
    state.hist_n = 0;
    state.since_update = 0.0;
    state.acc_n = 0.0;
    state.rest_n = 0.0;
    state.mag_n = 0.0;
    state.mag_dt = 0.0;
    state.mag_since = 0.0;
    start_from(p, r, gyro_ok, acc_ok, mag_ok);
  }

  static robust_latency::Config latency_config(const Params &p) {
    robust_latency::Config c;
    c.step = p.mag_delay_step;
    c.max = p.mag_delay_max;
    c.memory = p.mag_delay_memory;
    c.window = p.mag_delay_window;
    c.min_rate = p.mag_delay_min_rate;
    c.norm_tol = p.mag_delay_norm_tol;
    c.min_info = p.mag_delay_min_info;
    c.every = p.mag_delay_every;
    return c;
  }

  static robust_hard_iron::Config hard_iron_config(const Params &p) {
    robust_hard_iron::Config c;
    c.prior = p.hard_iron_prior;
    c.window = p.hard_iron_window;
    c.min_rate = p.hard_iron_min_rate;
    c.max_rate = p.hard_iron_max_rate;
    c.speed_scale = p.hard_iron_speed;
    return c;
  }

  // The field sample m (uT, body) into the hard-iron estimator, which stands for the w seconds since the last
  // one; returns it with the estimated offset removed. A window is used when the field (offset removed) is
  // undisturbed against the reference; its mean rate is that of the body's motion the field saw (the
  // magnetometer's latency undone on the propagation history).
  V3 remove_hard_iron(const Params &p, const V3 &m, double w) {
    const robust_hard_iron::Config c = hard_iron_config(p);
    auto &e = state.hard_iron;
    const double T = e.push(c, state.t, {m.x, m.y, m.z}, state.speed_peak);
    state.speed_peak = 0.0;
    const double nm = pm::norm(m - V3{e.h[0], e.h[1], e.h[2]});
    const double tol = p.hard_iron_norm_tol > 0.0 ? p.hard_iron_norm_tol : p.mag_norm_tol;
    const bool calm = state.has_ref && !state.disturbed && std::isfinite(nm) && std::fabs(nm - state.ref_norm) <= tol;
    if (T > 0.0 && calm) {
      const double delay = kinematic_mag_latency(p);
      V3 rot;
      if (rotation_between(delay, delay + T, rot)) e.add(c, {rot.x / T, rot.y / T, rot.z / T}, w);
    }
    return m - V3{e.h[0], e.h[1], e.h[2]};
  }

  // The velocity's high-pass, v' = a_lin − v / hard_iron_speed_tau (ENU, the linear acceleration the specific
  // force less gravity in the estimated attitude), and its peak speed since the last heading update. Without
  // an accelerometer reading the velocity holds.
  void track_speed(const Params &p, bool acc_ok, const att_vec3 &a, double dt) {
    if (acc_ok) {
      const V3 lin = pm::rotate(state.q, pm::v3(a)) - V3{0.0, 0.0, state.g};
      const V3 v = state.v_hp + dt * (lin - (1.0 / p.hard_iron_speed_tau) * state.v_hp);
      if (pm::finite(v)) state.v_hp = v;
    }
    state.speed_peak = std::fmax(state.speed_peak, pm::norm(state.v_hp));
  }

  // The body rotation vector (rad, summed; exact for the small steps of the window) over the propagation
  // steps between `young` and `old` seconds ago; false when the history does not reach that far.
  bool rotation_between(double young, double old, V3 &rot) const {
    rot = V3{};
    double age = 0.0;
    for (int i = 0; i < state.hist_n; ++i) {
      const auto k = static_cast<std::size_t>((state.hist_head - i + kHistory) % kHistory);
      const double d = state.hist_dt[k];
      const double lo = std::max(age, young), hi = std::min(age + d, old);
      if (hi > lo && d > 0.0) rot = rot + ((hi - lo) / d) * state.hist_r[k];
      age += d;
      if (age >= old - 1e-12) return true;
    }
    return false;
  }

  bool start_from(const Params &p, const att_sample &r, bool gyro_ok, bool acc_ok, bool mag_ok) {
    const bool nine = p.mode == Mode::k9Axis;
    Q q0;
    const double nm = sdk::norm3(r.mag);
    const bool mag_in = mag_ok && nm >= p.mag_norm_min && nm <= p.mag_norm_max;
    if (acc_ok && mag_in && pm::triad(pm::v3(r.accel), pm::v3(r.mag), ATT_FRAME_ENU, q0)) {
      const double d = state.psi_ref;  // TRIAD's north is magnetic north: to the reference's declination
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

  // Prediction: closed-form quaternion step, Φ and Farrenkopf Q (as plugins/mekf).
  void predict(const Params &p, double dt, bool gyro_ok, const att_vec3 &gyro) {
    const V3 wm = esk::measured_rate(state.gyro, state.b, dt, p.gyro_hold, gyro_ok, gyro);
    if (!(dt > 0.0)) return;
    const Vec3 w = ev(wm - state.b);
    state.rate = w.norm();
    state.w = pv(w);
    const esk::Step step = esk::propagate(state, w, dt, p.gyro_noise, p.gyro_bias_rw);
    state.hist_head = (state.hist_head + 1) % kHistory;
    state.hist_r[static_cast<std::size_t>(state.hist_head)] = step.r;
    state.hist_q[static_cast<std::size_t>(state.hist_head)] = step.q;
    state.hist_dt[static_cast<std::size_t>(state.hist_head)] = dt;
    state.hist_n = std::min(state.hist_n + 1, kHistory);
  }

  // The attitude block of P grows by v (rad²) per axis: the gyro is held, the rotation meanwhile unknown.
  void grow_attitude_covariance(double v) {
    Eigen::Map<Mat6> P(state.P.data());
    P.topLeftCorner<3, 3>().diagonal().array() += v;
  }

  // The heading (world up axis) variance grows by v (rad²): the field is not used, and the gyro's heading
  // drifts by more than its noise model says (scale factor, misalignment, bias changes in hand motion).
  void grow_heading_covariance(double v) {
    if (!(v > 0.0)) return;
    Eigen::Map<Mat6> P(state.P.data());
    P(2, 2) += v;
  }

  // Kalman update with M rows, optional gain mask, Joseph form and reset [M03] (the shared core's); the
  // heading corrections are summed (the pending bins are shifted by them) and the low-passed specific force,
  // in the estimated world frame, turns with it.
  template <int M>
  bool kalman(const Eigen::Matrix<double, M, 6> &H, const Eigen::Matrix<double, M, 1> &z,
              const Eigen::Matrix<double, M, M> &R, const Mat6 *mask) {
    esk::Correction c;
    if (!esk::kalman_update<M>(state, H, z, R, mask, freeze_bias_, 0.0, c)) return false;
    carry(c);
    return true;
  }

  void carry(const esk::Correction &c) {
    state.heading_corr += c.dx[2];
    if (state.has_a_lp) state.a_lp = pm::rotate(c.dq, state.a_lp);
  }

  // True when the tilt and zero-rate updates run at this sample: every sample with update_every 0, else once
  // at least update_every seconds (to the nearest sample) have passed since they last ran (the samples folded
  // in are kept until then). The heading update's clock runs at every sample too and is asked at the
  // magnetometer's samples (mag_due): a slower magnetometer's samples need not meet the other updates' times.
  bool measurement_due(const Params &p, double dt) {
    if (!(p.update_every > 0.0)) return true;
    state.since_update += dt;
    state.mag_since += dt;
    return due_after(p, dt, state.since_update);
  }
  bool mag_due(const Params &p, double dt) { return !(p.update_every > 0.0) || due_after(p, dt, state.mag_since); }
  static bool due_after(const Params &p, double dt, double &since) {
    if (since + 0.5 * dt < p.update_every) return false;
    since = 0.0;
    return true;
  }

  // Zero-rate update: a gyro reading at rest is folded in (summed); when due, their mean is the measurement,
  // its variance zaru_noise² divided by their number.
  void update_rest(const Params &p, double dt, bool due, bool gyro_ok, const att_vec3 &gyro, bool acc_ok,
                   const att_vec3 &acc) {
    if (esk::at_rest(state.rest_for, {p.rest_rate, p.rest_acc, p.rest_time}, state.g, dt, gyro_ok, gyro, acc_ok, acc)) {
      state.rest_sum = state.rest_n > 0.0 ? state.rest_sum + pm::v3(gyro) : pm::v3(gyro);
      state.rest_n += 1.0;
    }
    if (!due || !(state.rest_n > 0.0)) return;
    const double n = state.rest_n;
    const V3 wm = n == 1.0 ? state.rest_sum : V3{state.rest_sum.x / n, state.rest_sum.y / n, state.rest_sum.z / n};
    state.rest_n = 0.0;
    esk::Correction c;
    if (esk::zero_rate_correct(state, wm, p.zaru_noise * p.zaru_noise / n, freeze_bias_, c)) carry(c);
  }

  // One accelerometer sample into the world-frame low-pass (false: not used).
  bool lowpass_accel(const Params &p, const V3 &a, double dt) {
    const double na = pm::norm(a);
    if (!std::isfinite(na) || na < p.acc_free_fall * state.g) return false;
    const V3 aw = pm::rotate(state.q, a);
    if (!pm::finite(aw)) {  // an overflowing reading: not used, the low-pass starts again
      state.has_a_lp = false;
      state.acc_n = 0.0;
      return false;
    }
    if (!state.has_a_lp) {
      state.a_lp = aw;
      state.has_a_lp = true;
    } else {
      const V3 a_lp = state.a_lp + lowpass_gain(dt, p.acc_lowpass) * (aw - state.a_lp);
      if (!pm::finite(a_lp)) {  // an overflowing reading: not used, the low-pass starts again
        state.has_a_lp = false;
        state.acc_n = 0.0;
        return false;
      }
      state.a_lp = a_lp;
    }
    state.acc_n += 1.0;
    return true;
  }

  // The tilt update on the low-passed specific force, with the acc_n samples folded into it since the last
  // one: the variance of one sample's divided by acc_n (the lost test keeps one sample's).
  Outcome update_tilt(const Params &p) {
    const double n = state.acc_n;
    state.acc_n = 0.0;
    const double nl = pm::norm(state.a_lp);
    if (!std::isfinite(nl) || !(nl > 0.0)) {
      state.has_a_lp = false;
      return Outcome::kRejected;
    }
    const double s_norm = p.acc_noise * std::exp(p.acc_inflation * std::sqrt(std::fabs(nl - state.g))) / nl;
    const double sigma = std::hypot(s_norm, p.acc_rate_inflation * state.rate);
    if (!std::isfinite(sigma) || !(sigma > 0.0)) return Outcome::kRejected;
    const double v = sigma * sigma;
    esk::Correction c;
    const bool freeze = freeze_bias_ || (p.tilt_bias_max_rate > 0.0 && state.rate > p.tilt_bias_max_rate);
    const Outcome o = esk::tilt_update(state, (1.0 / nl) * state.a_lp, v / n, v, p.lost_sigma, freeze, c);
    if (o == Outcome::kDone) carry(c);
    return o;
  }

  // The attitude of `delay` seconds ago as now estimated: the present one with the last steps undone.
  Q past(double delay) const {
    Q q = state.q;
    double left = delay;
    for (int i = 0; i < state.hist_n && left > 1e-12; ++i) {
      const auto k = static_cast<std::size_t>((state.hist_head - i + kHistory) % kHistory);
      const double d = state.hist_dt[k];
      const double f = d > left ? left / d : 1.0;
      // A whole step is undone by the conjugate of its quaternion (bitwise exp(−r): exp_rotvec is odd).
      q = q * (f == 1.0 ? pm::conj(state.hist_q[k]) : pm::exp_rotvec(-f * state.hist_r[k]));
      left -= f * d;
    }
    return pm::normalized(q);
  }

  Bin &bin(int i) { return state.bins[static_cast<std::size_t>((state.bin_head + i) % kBins)]; }

  // A disturbance starts: the pending measurements of the last mag_confirm seconds were taken in it.
  void drop_pending_since(double since) {
    while (state.bin_n > 0 && bin(state.bin_n - 1).t0 + 1e-12 >= since) --state.bin_n;
  }

  bool disturbed_against(const Params &p, double nm, double dip, double ref_norm, double ref_dip) const {
    if (p.mag_norm_tol > 0.0 && std::fabs(nm - ref_norm) > p.mag_norm_tol) return true;
    if (p.mag_dip_tol > 0.0 && std::fabs(dip - ref_dip) > p.mag_dip_tol) return true;
    return false;
  }

  // The magnetometer's updates on the sample m, which stands for the n samples (dt seconds) since the last
  // one: gates and references stepped over dt, the heading measurement weighted n times one sample's.
  bool update_mag(const Params &p, const V3 &m, double dt, double n) {
    const double nm = pm::norm(m);
    if (!std::isfinite(nm) || nm < p.mag_norm_min || nm > p.mag_norm_max) return false;
    const double delay = mag_latency(p);
    const V3 h = pm::rotate(delay > 0.0 ? past(delay) : state.q, m);  // field in the world frame
    const double hxy = std::hypot(h.x, h.y);
    if (!(hxy > nm * std::sin(p.mag_min_angle)) || !(hxy > 0.0)) return false;
    const double dip = std::atan2(-h.z, hxy);
    bool clean = false;  // a clean field: norm and dip within tight tolerances of a reference learnt from such
    if (p.mag_clean_norm_tol > 0.0) {
      if (!state.has_clean) {
        state.clean_norm = nm;
        state.clean_dip = dip;
        state.clean_n = 0.0;
        state.has_clean = true;
      }
      clean = std::fabs(nm - state.clean_norm) <= p.mag_clean_norm_tol &&
              std::fabs(dip - state.clean_dip) <= p.mag_clean_dip_tol;
      if (clean) {
        state.clean_n += 1.0;
        const double k = std::max(lowpass_gain(dt, p.mag_ref_tau), 1.0 / state.clean_n);
        state.clean_norm += k * (nm - state.clean_norm);
        state.clean_dip += k * (dip - state.clean_dip);
      }
    }
    if (!state.has_ref) {
      state.ref_norm = nm;
      state.ref_dip = dip;
      state.ref_n = 1.0;
      state.has_ref = true;
    }
    // Disturbance detection against the reference, and a candidate new reference while disturbed.
    bool disturbed = disturbed_against(p, nm, dip, state.ref_norm, state.ref_dip);
    if (disturbed && p.mag_new_time > 0.0) {
      if (state.cand_for > 0.0 && !disturbed_against(p, nm, dip, state.cand_norm, state.cand_dip)) {
        state.cand_for += dt;
        const double k = lowpass_gain(dt, std::min(state.cand_for, std::max(p.mag_ref_tau, dt)));
        state.cand_norm += k * (nm - state.cand_norm);
        state.cand_dip += k * (dip - state.cand_dip);
      } else {
        state.cand_for = std::max(dt, 1e-9);
        state.cand_norm = nm;
        state.cand_dip = dip;
      }
      if (state.cand_for >= p.mag_new_time) {  // a new homogeneous field: it is the reference now
        state.ref_norm = state.cand_norm;
        state.ref_dip = state.cand_dip;
        disturbed = false;
        state.clear_for = p.mag_clear_time;
      }
    } else {
      state.cand_for = 0.0;
    }
    if (disturbed) {
      if (!state.disturbed) drop_pending_since(state.t - p.mag_confirm);
      state.disturbed = true;
      state.clear_for = 0.0;
      return false;
    }
    state.clear_for += dt;
    if (state.disturbed && state.clear_for < p.mag_clear_time) return false;
    state.disturbed = false;
    if (p.mag_ref_tau > 0.0) {  // running mean of the first samples, then a low-pass of time constant τ
      state.ref_n += 1.0;
      const double k = std::max(lowpass_gain(dt, p.mag_ref_tau), 1.0 / state.ref_n);
      state.ref_norm += k * (nm - state.ref_norm);
      state.ref_dip += k * (dip - state.ref_dip);
    }
    // Heading innovation and its noise; the tilt columns of H are those of the reference direction.
    const double z = wrap_pi(std::atan2(h.x, h.y) - state.psi_ref);
    const double s_m = std::hypot(p.mag_noise, p.mag_inflation * (nm - state.ref_norm)) / hxy;
    const double sigma = std::hypot(s_m, p.mag_rate_inflation * state.rate);
    const double tan_dip = std::tan(state.ref_dip);
    const double h0 = tan_dip * state.psi_sin, h1 = tan_dip * state.psi_cos;
    const double shifted = z + state.heading_corr;
    if (state.bin_n == 0 || state.t - bin(state.bin_n - 1).t0 >= p.mag_bin) {
      if (state.bin_n == kBins) apply_oldest(p);
      bin(state.bin_n) = Bin{state.t, shifted, 0.0, 0.0, h0, h1, n, true};
      ++state.bin_n;
    }
    Bin &b = bin(state.bin_n - 1);
    const double w = n / (sigma * sigma);
    b.sw += w;
    b.swz += w * wrap_pi(shifted - b.anchor);
    b.h0 = h0;
    b.h1 = h1;
    b.fold = n;
    b.clean = b.clean && clean;
    return true;
  }

  // Applies the bins whose end is older than mag_confirm.
  void apply_confirmed(const Params &p) {
    while (state.bin_n > 0 && (p.mag_confirm <= 0.0 || state.t - (bin(0).t0 + p.mag_bin) >= p.mag_confirm - 1e-9))
      apply_oldest(p);
  }

  // One bin as one heading measurement (innovation = the bin's mean shifted back by the corrections applied
  // since, variance 1/Σw), heading-only gain: tilt rows zeroed, bias rows projected on the body up axis.
  void apply_oldest(const Params &p) {
    const Bin b = bin(0);
    state.bin_head = (state.bin_head + 1) % kBins;
    --state.bin_n;
    if (!(b.sw > 0.0)) return;
    Eigen::Matrix<double, 1, 1> z, R;
    z << wrap_pi(b.anchor + b.swz / b.sw - state.heading_corr);
    R << 1.0 / b.sw;
    Eigen::Matrix<double, 1, 6> H = Eigen::Matrix<double, 1, 6>::Zero();
    H(0, 0) = b.h0;
    H(0, 1) = b.h1;
    H(0, 2) = 1.0;
    if (p.mag_clip > 0.0) {  // the clip of one sample's measurement: a folded one corrects as its samples would
      const Eigen::Map<const Mat6> P(state.P.data());
      const double sd = std::sqrt((H * P * H.transpose())(0, 0) + b.fold / b.sw);
      z(0) = std::clamp(z(0), -p.mag_clip * sd, p.mag_clip * sd);
    }
    const Vec3 up_b = ev(pm::rotate_inv(state.q, V3{0.0, 0.0, 1.0}));
    Mat6 mask = Mat6::Zero();
    mask(2, 2) = 1.0;
    mask.bottomRightCorner<3, 3>() = up_b * up_b.transpose();
    const bool frozen = freeze_bias_;
    // A clean field corrects the bias at any rate, once the magnetometer latency is known.
    if (b.clean && (!p.mag_delay_auto || state.lat.ready)) freeze_bias_ = false;
    kalman<1>(H, z, R, &mask);
    freeze_bias_ = frozen;
  }

  // The output: the state extrapolated by gyro_delay with the last rate (q ⊗ exp(ω d); the state itself,
  // and everything the measurements are compared with, stays on the gyro's clock).
  Q output_attitude(const Params &p) const {
    if (!(p.gyro_delay > 0.0)) return state.q;
    return pm::normalized(state.q * pm::exp_rotvec(p.gyro_delay * state.w));
  }

  void write(const Params &p, att_output &out) const {
    out.q = pm::to_att(world_.from_enu(output_attitude(p)));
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
    const double lim = (2.0 * kPi / 180.0) * (2.0 * kPi / 180.0);
    const bool nine = p.mode == Mode::k9Axis;
    if (P(0, 0) > lim || P(1, 1) > lim || (nine && P(2, 2) > lim)) out.status |= ATT_ST_CONVERGING;
  }

  sdk::WorldFrame world_;  // the host's world frame; the filter computes in ENU (the gyro bias is body-frame)
  sdk::Init init_{};
  bool freeze_bias_ = false;      // this sample: bias kept as a consider state
  std::array<double, 9> cov0_{};  // init.cov0 in ENU, column-major (validated)
};

}  // namespace
