// attitude/plugin_quaternion_kf.hpp: what a Kalman filter on the four quaternion components needs around
// its own prediction and measurement equations (the state, its start and its output), so that the filter
// file holds only those equations. Used by the ekf (Sabatini 2011) and choukroun (Choukroun et al. 2006)
// plugins; header-only, needs Eigen (see attitude/plugin_eigen.hpp).
//
// The state is the quaternion q = q_enu_from_body and its 4×4 covariance P, the filter computing in ENU.
// Its output is the attitude and the 3×3 attitude-error covariance in rad², EARTH frame: with
// q_true = [1, δφ/2] ⊗ q, q_true − q = ½ Ψ(q) δφ (ΨᵀΨ = I₃, Ψᵀ q = 0), so δφ = 2 Ψᵀ (q_true − q) and
//     cov(δφ) = 4 Ψᵀ P Ψ                                         (output)
// (the radial part of P, along q, carries no attitude). Conversely ATT_I_COVARIANCE C₀ gives
//     P₀ = ¼ Ψ C₀ Ψᵀ + p0 q qᵀ                                    (start; C₀ = 4 p0 I₃ is P₀ = p0 I₄)
// P is capped at the trace of a uniformly random attitude (I₄/4, trace 1), and a non-finite or non-PSD P
// is reset to p0 I₄ (ATT_ST_RECOVERED).
//
// A filter class holds `QuaternionKf::State state` (its public state, saved by the SDK) and a
// `QuaternionKf kf_`, and its update() reads:
//   const auto in = kf_.begin(state, p.p0, *s.raw, out);   // usable sensors, first attitude, field
//   if (!in.proceed) return;
//   ... prediction on x = pe::vec4(state.q) and P = QuaternionKf::covariance(state) ...
//   const bool corrected = QuaternionKf::correct_vectors(state, *s.raw, in, p.sigma_acc, p.sigma_mag,
//                                                        [&](const auto &y, const auto &ref, const auto &sigma) {
//                                                          return my_measurement_update(x, P, y, ref, sigma);
//                                                        });
//   kf_.finish(state, p.p0, x, in, corrected, out);
#ifndef ATTITUDE_PLUGIN_QUATERNION_KF_HPP
#define ATTITUDE_PLUGIN_QUATERNION_KF_HPP

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <attitude/plugin_eigen.hpp>
#include <attitude/plugin_frame.hpp>
#include <attitude/plugin_math.hpp>
#include <attitude/plugin_sdk.hpp>
#include <cmath>

namespace attitude::sdk {

class QuaternionKf {
 public:
  static constexpr double kMaxTrace = 1.0;  // trace of the covariance of a uniformly random unit quaternion

  // Everything that evolves (trivially copyable: the SDK saves and restores it).
  struct State {
    pm::Q q;                   // q_enu_from_body, unit
    std::array<double, 16> P;  // 4x4 quaternion covariance, column-major
    pm::V3 m_ref;              // unit earth-field direction, ENU
    bool has_attitude;
    bool has_mag_ref;
  };

  // What begin() found in the sample.
  struct Inputs {
    bool proceed;  // false: update() is done (no attitude yet, or the first one just written)
    bool gyro_ok, acc_ok, mag_ok;
    bool use_mag;  // mag_ok and a field reference to compare it with
  };

  explicit QuaternionKf(uint32_t world_frame) : world_(world_frame) {}

  static Eigen::Map<pe::Mat4> covariance(State &st) { return Eigen::Map<pe::Mat4>(st.P.data()); }

  // Finite, positive semi-definite (to rounding) and not beyond the meaningful size.
  static bool healthy(const pe::Mat4 &P) {
    if (!P.allFinite()) return false;
    const double tr = P.trace();
    if (!(tr > 0.0) || tr > 1.0001 * kMaxTrace) return false;
    const Eigen::LLT<pe::Mat4> llt(P + (1e-12 * tr) * pe::Mat4::Identity());
    return llt.info() == Eigen::Success;
  }
  // P scaled down to the trace cap.
  static void cap(Eigen::Map<pe::Mat4> &P) {
    const double tr = P.trace();
    if (tr > kMaxTrace) P *= kMaxTrace / tr;
  }

  // initialize(): a fresh state, the given field (unit, ENU) and the given attitude and covariance.
  void initialize(State &st, double p0, const Init &init) {
    st = State{};
    init_ = init;
    if (init.has_mag_ref) {
      st.m_ref = world_.to_enu(pm::normalized(pm::v3(init.mag_ref)));
      st.has_mag_ref = true;
    }
    if (init.has_attitude) start(st, p0, world_.to_enu(pm::q4(init.q0)));
  }

  // The opening of update(): which sensors are usable (their skipped bits in out.status), the first
  // attitude (TRIAD, else tilt: pm::first_attitude) written to out, and the field reference taken from the
  // first accelerometer + magnetometer pair when none was given (pm::dip_reference).
  Inputs begin(State &st, double p0, const att_sample &r, att_output &out) {
    Inputs in{};
    in.gyro_ok = usable_gyro(r) && std::isfinite(norm3(r.gyro));
    in.acc_ok = usable(r, ATT_S_ACCEL, r.accel);
    in.mag_ok = usable(r, ATT_S_MAG, r.mag);
    out.status = skipped_bits(in.gyro_ok, in.acc_ok, in.mag_ok);
    if (!st.has_attitude) {
      pm::Q q0;
      if (!pm::first_attitude(r, in.acc_ok, in.mag_ok, ATT_FRAME_ENU, q0)) {
        out.status |= ATT_ST_UNINITIALIZED;
        return in;
      }
      start(st, p0, q0);
      learn_field(st, r, in);
      write(st, out);
      return in;
    }
    learn_field(st, r, in);
    in.use_mag = in.mag_ok && st.has_mag_ref;
    if (in.mag_ok && !in.use_mag) out.status |= ATT_ST_MAG_SKIPPED;  // no reference field yet
    in.proceed = true;
    return in;
  }

  // The measurement update with whichever vectors are usable, the magnetometer's rows first:
  // correct(y, ref, sigma) with std::array<pm::V3, N> y (unit, body), ref (unit, ENU: the field, then up)
  // and std::array<double, N> sigma, N = 2 or 1. Returns what correct() returned (true with nothing to do).
  template <class Correct>
  static bool correct_vectors(const State &st, const att_sample &r, const Inputs &in, double sigma_acc,
                              double sigma_mag, Correct &&correct) {
    const pm::V3 up{0.0, 0.0, 1.0};
    if (in.acc_ok && in.use_mag)
      return correct(std::array<pm::V3, 2>{pm::normalized(pm::v3(r.mag)), pm::normalized(pm::v3(r.accel))},
                     std::array<pm::V3, 2>{st.m_ref, up}, std::array<double, 2>{sigma_mag, sigma_acc});
    if (in.acc_ok)
      return correct(std::array<pm::V3, 1>{pm::normalized(pm::v3(r.accel))}, std::array<pm::V3, 1>{up},
                     std::array<double, 1>{sigma_acc});
    if (in.use_mag)
      return correct(std::array<pm::V3, 1>{pm::normalized(pm::v3(r.mag))}, std::array<pm::V3, 1>{st.m_ref},
                     std::array<double, 1>{sigma_mag});
    return true;
  }

  // The close of update(): the rejection bits when the measurement update failed, the corrected x
  // normalised into q, an unhealthy P reset to p0 I₄, and the output.
  void finish(State &st, double p0, const pe::Vec4 &x, const Inputs &in, bool corrected, att_output &out) const {
    if (!corrected) out.status |= bit_if(in.acc_ok, ATT_ST_ACCEL_REJECTED) | bit_if(in.use_mag, ATT_ST_MAG_REJECTED);
    const double n = x.norm();
    if (std::isfinite(n) && n > 1e-6) st.q = pe::quat(x / n);
    Eigen::Map<pe::Mat4> P = covariance(st);
    if (!healthy(P)) {
      P = p0 * pe::Mat4::Identity();
      out.status |= ATT_ST_RECOVERED;
    }
    write(st, out);
  }

 private:
  // The first attitude q and P₀ (from the given covariance C₀ where one was given and is usable).
  void start(State &st, double p0, const pm::Q &q) const {
    st.q = pm::normalized(q);
    Eigen::Map<pe::Mat4> P = covariance(st);
    P = p0 * pe::Mat4::Identity();
    if (init_.has_covariance) {
      const pe::Mat3 c = pe::cov_to_enu(world_, Eigen::Map<const pe::Mat3Row>(init_.cov0.data()));
      const pe::Mat43 S = pe::psi(st.q);
      const pe::Vec4 x = pe::vec4(st.q);
      const pe::Mat4 P_init = 0.25 * S * (0.5 * (c + c.transpose())) * S.transpose() + p0 * x * x.transpose();
      if (healthy(P_init)) P = P_init;
    }
    st.has_attitude = true;
  }

  static void learn_field(State &st, const att_sample &r, const Inputs &in) {
    if (!(in.acc_ok && in.mag_ok) || st.has_mag_ref) return;
    st.m_ref = pm::dip_reference(pm::v3(r.accel), pm::v3(r.mag));
    st.has_mag_ref = true;
  }

  void write(const State &st, att_output &out) const {
    out.q = pm::to_att(world_.from_enu(st.q));
    out.valid = ATT_O_ATTITUDE;
    const pe::Mat43 S = pe::psi(st.q);
    pe::Mat3 c = 4.0 * S.transpose() * Eigen::Map<const pe::Mat4>(st.P.data()) * S;  // earth-frame δφ, rad²
    c = pe::cov_from_enu(world_, c);
    c = 0.5 * (c + c.transpose());
    if (c.allFinite()) {
      Eigen::Map<pe::Mat3Row>(out.cov) = c;
      out.valid |= ATT_O_COVARIANCE;
    }
  }

  WorldFrame world_;
  Init init_{};
};

}  // namespace attitude::sdk

#endif  // ATTITUDE_PLUGIN_QUATERNION_KF_HPP
