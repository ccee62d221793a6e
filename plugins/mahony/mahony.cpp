// Mahony explicit complementary filter (ECF) with proportional and integral gyro correction.
//
// Source: R. Mahony, T. Hamel, J.-M. Pflimlin, "Nonlinear complementary filters on the special orthogonal
// group", IEEE TAC 53(5), 2008, section V ("explicit complementary filter", eq. 32 and its quaternion form
// eq. 47), as written in the seed paper (Michel et al. 2015, section III, Algorithm 1):
//
//   v̂_a = R(q)^T a_ref,  v̂_m = R(q)^T m_ref                      (estimated directions, body frame)
//   ω_mes = k_acc (a × v̂_a) + k_mag (m × v̂_m)                     (error, a and m normalised)
//   ḃ = -k_i ω_mes                                                 (bias estimate)
//   q̇ = ½ q ⊗ (ω - b + k_p ω_mes)
//
// The magnetic reference m_ref is the full 3-D earth field direction: the one given at initialize()
// (ATT_I_MAG_REF) or, by default, the measured field rotated by the initial attitude. With
// `mag_reference: measured` it is instead recomputed at every sample from the measured field as
// [0, |h_horizontal|, h_up] (the form of the widely copied C code), which makes the magnetometer act on the
// heading only through its horizontal part.
//
// The seed paper's gains are k_p = 1, k_i = 0.3; the authors' benchmark uses k_p = 1, k_acc = k_mag = 1 and
// no integral term (k_i = 0).
#include <attitude/plugin_frame.hpp>
#include <attitude/plugin_math.hpp>
#include <attitude/plugin_sdk.hpp>

namespace {

using namespace attitude;
using pm::Q;
using pm::V3;

enum class MagReference : int { kFixed = 0, kMeasured = 1 };

struct Params {
  double kp;       // rad/s: proportional gain on the vector error
  double ki;       // rad/s^2: integral gain (gyro bias)
  double k_acc;    // weight of the accelerometer direction error
  double k_mag;    // weight of the magnetometer direction error
  MagReference mag_reference;
};

class Mahony {
 public:
  using Params = ::Params;

  static sdk::FilterInfo info() {
    return {"mahony", "Mahony explicit complementary filter", "1.0.0", "attitude",
            "Explicit complementary filter on SO(3) (Mahony, Hamel, Pflimlin 2008): cross-product vector "
            "error with a proportional-integral gyro correction.",
            ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG | ATT_CAP_OUT_GYRO_BIAS |
                ATT_CAP_REALTIME_SAFE | ATT_CAP_DETERMINISTIC | ATT_CAP_FRAME_NED};
  }

  static sdk::ParamTable<Params> param_table() {
    return {
        sdk::real<Params>(1, "kp", &Params::kp, 1.0, 0.0, 100.0, "rad/s",
                          "proportional gain k_p on the vector error (the benchmark's beta)", sdk::kRuntime),
        sdk::real<Params>(2, "ki", &Params::ki, 0.3, 0.0, 100.0, "rad/s^2",
                          "integral gain k_i: gyro bias estimation; 0 disables it", sdk::kRuntime),
        sdk::real<Params>(3, "k_acc", &Params::k_acc, 1.0, 0.0, 100.0, "",
                          "weight of the accelerometer error (the benchmark's k1)", sdk::kRuntime),
        sdk::real<Params>(4, "k_mag", &Params::k_mag, 1.0, 0.0, 100.0, "",
                          "weight of the magnetometer error (the benchmark's k2)", sdk::kRuntime),
        sdk::enumeration<Params, MagReference>(
            5, "mag_reference", &Params::mag_reference, MagReference::kFixed, {"fixed", "measured"},
            "earth-field reference: fixed (from initialize or the first sample) or re-measured every sample"),
    };
  }

  struct State {
    Q q;        // q_enu_from_body
    V3 bias;    // rad/s: -(integral correction)
    V3 m_ref;   // unit earth-field direction, ENU
    bool has_attitude;
    bool has_mag_ref;
  } state{};

  explicit Mahony(const sdk::CreateContext &ctx) : world_(ctx.world_frame) {}

  void initialize(const Params &, const sdk::Init &init) {
    state = State{};
    if (init.has_attitude) {
      state.q = world_.to_enu(pm::q4(init.q0));
      state.has_attitude = true;
    }
    if (init.has_gyro_bias) state.bias = pm::v3(init.gyro_bias0);
    if (init.has_mag_ref) {
      state.m_ref = world_.to_enu(pm::normalized(pm::v3(init.mag_ref)));
      state.has_mag_ref = true;
    }
  }

  void update(const Params &p, const sdk::Sample &s, att_output &out) {
    const att_sample &r = *s.raw;
    const bool gyro_ok = sdk::usable_gyro(r);
    const bool acc_ok = sdk::usable(r, ATT_S_ACCEL, r.accel);
    const bool mag_ok = sdk::usable(r, ATT_S_MAG, r.mag);
    out.status = sdk::skipped_bits(gyro_ok, acc_ok, mag_ok);
    if (!state.has_attitude) {
      if (!pm::first_attitude(r, acc_ok, mag_ok, ATT_FRAME_ENU, state.q)) {
        out.status |= ATT_ST_UNINITIALIZED;
        return;
      }
      state.has_attitude = true;
      if (mag_ok && !state.has_mag_ref) {
        state.m_ref = pm::dip_reference(pm::v3(r.accel), pm::v3(r.mag));  // = R(q0) m / |m| for the TRIAD q0
        state.has_mag_ref = true;
      }
      write(out, p);
      return;
    }

    // Vector error (Algorithm 1 / Mahony eq. 32): measured × estimated, unit vectors in the body frame.
    V3 e{};
    if (acc_ok) {
      const V3 a = pm::normalized(pm::v3(r.accel));
      const V3 va = pm::rotate_inv(state.q, V3{0.0, 0.0, 1.0});
      e = e + p.k_acc * pm::cross(a, va);
    }
    if (mag_ok && acc_ok && !state.has_mag_ref && p.mag_reference == MagReference::kFixed) {
      // No reference given: take it from the data, independently of the current (possibly wrong) estimate:
      // north-horizontal with the dip the first accelerometer + magnetometer pair shows.
      state.m_ref = pm::dip_reference(pm::v3(r.accel), pm::v3(r.mag));
      state.has_mag_ref = true;
    }
    if (mag_ok && (state.has_mag_ref || p.mag_reference == MagReference::kMeasured)) {
      const V3 m = pm::normalized(pm::v3(r.mag));
      V3 ref = state.m_ref;
      if (p.mag_reference == MagReference::kMeasured) {
        const V3 h = pm::rotate(state.q, m);
        ref = V3{0.0, std::sqrt(h.x * h.x + h.y * h.y), h.z};
      }
      const V3 vm = pm::rotate_inv(state.q, ref);
      e = e + p.k_mag * pm::cross(m, vm);
    }
    const double dt = s.dt;
    if (p.ki > 0.0) state.bias = state.bias - (p.ki * dt) * e;  // ḃ = -k_i ω_mes
    const V3 omega = (gyro_ok ? pm::v3(r.gyro) : state.bias) - state.bias + p.kp * e;
    // q̇ = ½ q ⊗ ω, integrated with the first-order step q ⊗ [1, ½ ω dt] and normalised (eq. 7).
    state.q = pm::normalized(state.q * Q{1.0, 0.5 * dt * omega.x, 0.5 * dt * omega.y, 0.5 * dt * omega.z});
    write(out, p);
  }

 private:
  void write(att_output &out, const Params &p) const {
    out.q = pm::to_att(world_.from_enu(state.q));
    out.valid = ATT_O_ATTITUDE;
    if (p.ki > 0.0) {
      out.gyro_bias = pm::to_att(state.bias);
      out.valid |= ATT_O_GYRO_BIAS;
    }
  }

  sdk::WorldFrame world_;
};

}  // namespace

ATTITUDE_PLUGIN_LIBRARY(Mahony)
