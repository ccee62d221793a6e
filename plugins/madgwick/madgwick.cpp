// Madgwick gradient-descent orientation filter, MARG and IMU forms, with gyro-bias compensation.
//
// Source: S. O. H. Madgwick, "An efficient orientation filter for inertial and inertial/magnetic sensor
// arrays", report, University of Bristol, 2010 (equation numbers below are that report's), as summarised in
// the seed paper (Michel et al. 2015, section III, Algorithm 2) with the parameters of its section IV.
//
// Gravity reference d = [0, 0, 1] (the accelerometer reads +g up at rest). The magnetic reference is
// recomputed at every sample from the measured field rotated into the earth frame, h = q (x) m (x) q*,
// keeping its horizontal magnitude and vertical part (eqs. 45-46) at full size.
//
// The objective uses the report's "short" forms (the unit-norm identity applied to the diagonal of R(q)),
// which makes the normalised gradient depend slightly on the earth axes the objective is written in:
//   gradient_frame: enu  b = [0, sqrt(h_x^2 + h_y^2), h_z], north along y (the seed paper's benchmark);
//   gradient_frame: nwu  b = [sqrt(h_x^2 + h_y^2), 0, h_z], north along x (the report's own axes and the
//                        widely copied C code).
// That C code also uses half of b (its "_2bx" is b_x); `mag_reference_scale: half` reproduces it for
// comparisons (with nwu it matches BROAD's published Madgwick numbers), `full` is the report's.
// The output is always rotated into the requested world frame (ENU, or NED), which is exact.
#include <attitude/plugin_frame.hpp>
#include <attitude/plugin_math.hpp>
#include <attitude/plugin_sdk.hpp>

namespace {

using namespace attitude;
using pm::Q;
using pm::V3;

enum class MagScale : int { kFull = 0, kHalf = 1 };
enum class GradientFrame : int { kEnu = 0, kNwu = 1 };

struct Params {
  double beta;          // rad/s: gyro measurement error, the gain of the gradient step (eq. 43)
  double zeta;          // rad/s^2: gyro drift rate, the gain of the bias integration (eq. 48)
  double zeta_start_s;  // s: bias integration starts this long after the first sample
  MagScale mag_scale;   // magnetic reference at full (report) or half (common C code) size
  GradientFrame gradient_frame;  // earth axes the objective is written in
};

// The objective gradient  grad = J^T f  (eqs. 25-26, 29-31) for gravity d = [0,0,1] and, if
// `use_mag`, the earth field b = [0, bh, bz] (ENU) or [bh, 0, bz] (NWU); a and m are unit body vectors.
inline Q gradient(const Q &q, const V3 &a, bool use_mag, const V3 &m, double bh, double bz, GradientFrame frame) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  // f_g = R(q)^T d - a, with the unit-norm identity used on the diagonal (eq. 25).
  const double fg1 = 2.0 * (x * z - w * y) - a.x;
  const double fg2 = 2.0 * (y * z + w * x) - a.y;
  const double fg3 = 1.0 - 2.0 * (x * x + y * y) - a.z;
  // J_g^T f_g (eq. 26).
  Q g{-2.0 * y * fg1 + 2.0 * x * fg2, 2.0 * z * fg1 + 2.0 * w * fg2 - 4.0 * x * fg3,
      -2.0 * w * fg1 + 2.0 * z * fg2 - 4.0 * y * fg3, 2.0 * x * fg1 + 2.0 * y * fg2};
  if (use_mag && frame == GradientFrame::kNwu) {
    // f_b = R(q)^T b - m with b = [bx, 0, bz] (eq. 29) and its Jacobian (eq. 30).
    const double bx = bh;
    const double fb1 = bx * (1.0 - 2.0 * (y * y + z * z)) + 2.0 * bz * (x * z - w * y) - m.x;
    const double fb2 = 2.0 * bx * (x * y - w * z) + 2.0 * bz * (y * z + w * x) - m.y;
    const double fb3 = 2.0 * bx * (x * z + w * y) + bz * (1.0 - 2.0 * (x * x + y * y)) - m.z;
    g.w += (-2.0 * bz * y) * fb1 + (-2.0 * bx * z + 2.0 * bz * x) * fb2 + (2.0 * bx * y) * fb3;
    g.x += (2.0 * bz * z) * fb1 + (2.0 * bx * y + 2.0 * bz * w) * fb2 + (2.0 * bx * z - 4.0 * bz * x) * fb3;
    g.y += (-4.0 * bx * y - 2.0 * bz * w) * fb1 + (2.0 * bx * x + 2.0 * bz * z) * fb2 + (2.0 * bx * w - 4.0 * bz * y) * fb3;
    g.z += (-4.0 * bx * z + 2.0 * bz * x) * fb1 + (-2.0 * bx * w + 2.0 * bz * y) * fb2 + (2.0 * bx * x) * fb3;
  } else if (use_mag) {
    // f_b = R(q)^T b - m (eq. 29 in the ENU form: b has components along north (y) and up (z)).
    const double by = bh;
    const double fb1 = 2.0 * by * (x * y + w * z) + 2.0 * bz * (x * z - w * y) - m.x;
    const double fb2 = by * (1.0 - 2.0 * (x * x + z * z)) + 2.0 * bz * (y * z + w * x) - m.y;
    const double fb3 = 2.0 * by * (y * z - w * x) + bz * (1.0 - 2.0 * (x * x + y * y)) - m.z;
    // J_b^T f_b (eq. 30 in the ENU form).
    g.w += (2.0 * by * z - 2.0 * bz * y) * fb1 + (2.0 * bz * x) * fb2 + (-2.0 * by * x) * fb3;
    g.x += (2.0 * by * y + 2.0 * bz * z) * fb1 + (-4.0 * by * x + 2.0 * bz * w) * fb2 +
           (-2.0 * by * w - 4.0 * bz * x) * fb3;
    g.y += (2.0 * by * x - 2.0 * bz * w) * fb1 + (2.0 * bz * z) * fb2 + (2.0 * by * z - 4.0 * bz * y) * fb3;
    g.z += (2.0 * by * w + 2.0 * bz * x) * fb1 + (-4.0 * by * z + 2.0 * bz * y) * fb2 + (2.0 * by * y) * fb3;
  }
  return g;
}

class Madgwick {
 public:
  using Params = ::Params;

  static sdk::FilterInfo info() {
    return {"madgwick", "Madgwick gradient descent", "1.0.0", "attitude",
            "Gradient-descent orientation filter (Madgwick 2010) in MARG and IMU form, with the gyro-bias "
            "term zeta; magnetic reference computed at full size.",
            ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG | ATT_CAP_OUT_GYRO_BIAS |
                ATT_CAP_REALTIME_SAFE | ATT_CAP_DETERMINISTIC | ATT_CAP_FRAME_NED};
  }

  static sdk::ParamTable<Params> param_table() {
    return {
        sdk::real<Params>(1, "beta", &Params::beta, 0.08, 0.0, 10.0, "rad/s",
                          "gradient step gain: the gyro measurement error expressed as a quaternion rate", sdk::kRuntime),
        sdk::real<Params>(2, "zeta", &Params::zeta, 0.003, 0.0, 1.0, "rad/s^2",
                          "gyro bias integration gain: the gyro drift rate (report eq. 48); 0 disables it",
                          sdk::kRuntime),
        sdk::real<Params>(3, "zeta_start_s", &Params::zeta_start_s, 10.0, 0.0, 1.0e6, "s",
                          "the bias is not integrated during this time after the first sample"),
        sdk::enumeration<Params, MagScale>(4, "mag_reference_scale", &Params::mag_scale, MagScale::kFull,
                                           {"full", "half"},
                                           "earth-field reference b at full size (report) or at half size "
                                           "(the widely copied C code)"),
        sdk::enumeration<Params, GradientFrame>(5, "gradient_frame", &Params::gradient_frame, GradientFrame::kEnu,
                                                {"enu", "nwu"},
                                                "earth axes of the objective: north along y (enu) or x (nwu, the "
                                                "report's and the common C code's)"),
    };
  }

  // Everything that evolves; saved and restored by the state extension.
  struct State {
    Q q;              // q_world_from_body in the gradient frame (ENU or NWU)
    V3 bias;          // rad/s
    double elapsed;   // s since the first sample
    bool has_attitude;
  } state{};

  explicit Madgwick(const sdk::CreateContext &ctx) : world_(ctx.world_frame) {}

  void initialize(const Params &p, const sdk::Init &init) {
    state = State{};
    nwu_ = p.gradient_frame == GradientFrame::kNwu;
    if (init.has_attitude) {
      state.q = to_internal(pm::q4(init.q0));
      state.has_attitude = true;
    }
    if (init.has_gyro_bias) state.bias = pm::v3(init.gyro_bias0);
  }

  void update(const Params &p, const sdk::Sample &s, att_output &out) {
    const att_sample &r = *s.raw;
    const bool gyro_ok = sdk::usable_gyro(r);
    const bool acc_ok = sdk::usable(r, ATT_S_ACCEL, r.accel);
    const bool mag_ok = sdk::usable(r, ATT_S_MAG, r.mag);
    out.status = sdk::skipped_bits(gyro_ok, acc_ok, mag_ok);

    if (!state.has_attitude) {
      // Initial attitude from the first accelerometer + magnetometer sample (TRIAD), or from the
      // accelerometer alone when the sample carries no magnetometer at all (IMU use).
      Q q0;
      if (!pm::first_attitude(r, acc_ok, mag_ok, ATT_FRAME_ENU, q0)) {
        out.status |= ATT_ST_UNINITIALIZED;
        return;
      }
      state.q = nwu_ ? pm::conj(q_enu_from_nwu()) * q0 : q0;
      state.has_attitude = true;
      write(out, p);
      return;
    }
    state.elapsed += s.dt;
    if (gyro_ok) step(p, s.dt, pm::v3(r.gyro), acc_ok, pm::v3(r.accel), mag_ok, pm::v3(r.mag));
    else if (acc_ok) step(p, s.dt, state.bias, acc_ok, pm::v3(r.accel), mag_ok, pm::v3(r.mag));  // zero rate
    write(out, p);
  }

 private:
  void step(const Params &p, double dt, V3 omega, bool acc_ok, V3 a, bool mag_ok, V3 m) {
    Q &q = state.q;
    omega = omega - state.bias;                  // eq. 49: compensated rate
    Q qdot = 0.5 * (q * pm::pure(omega));        // eq. 11: rate of change from the gyro
    if (acc_ok) {
      a = pm::normalized(a);
      double bh = 0.0, bz = 0.0;
      if (mag_ok) {
        m = pm::normalized(m);
        const V3 h = pm::rotate(q, m);           // eq. 45: measured field in the earth frame
        bh = std::sqrt(h.x * h.x + h.y * h.y);   // eq. 46: horizontal part along north, vertical part
        bz = h.z;
        if (p.mag_scale == MagScale::kHalf) {
          bh *= 0.5;
          bz *= 0.5;
        }
      }
      Q grad = gradient(q, a, mag_ok, m, bh, bz, p.gradient_frame);
      const double gn = pm::norm(grad);
      if (gn > 0.0 && std::isfinite(gn)) {
        grad = (1.0 / gn) * grad;                // eq. 44: normalised step direction
        if (p.zeta > 0.0 && state.elapsed >= p.zeta_start_s) {
          const V3 w_err = 2.0 * pm::vec(pm::conj(q) * grad);  // eq. 47: angular error
          state.bias = state.bias + (p.zeta * dt) * w_err;      // eqs. 48-49
        }
        qdot = qdot - p.beta * grad;             // eq. 43: fused rate of change
      }
    }
    q = pm::normalized(q + dt * qdot);           // eq. 42 integrated, then normalised
  }

  // q_ENU = q_enu_from_nwu (x) q_NWU: a +90 deg rotation about up.
  static Q q_enu_from_nwu() { return {std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)}; }
  // Requested world frame (ENU or NED) <-> the internal gradient frame (ENU or NWU).
  Q to_internal(const Q &q) const {
    const Q enu = world_.to_enu(q);
    return nwu_ ? pm::conj(q_enu_from_nwu()) * enu : enu;
  }
  Q from_internal(const Q &q) const {
    const Q enu = nwu_ ? q_enu_from_nwu() * q : q;
    return world_.from_enu(enu);
  }

  void write(att_output &out, const Params &p) const {
    out.q = pm::to_att(from_internal(state.q));
    out.valid = ATT_O_ATTITUDE;
    if (p.zeta > 0.0) {
      out.gyro_bias = pm::to_att(state.bias);
      out.valid |= ATT_O_GYRO_BIAS;
    }
  }

  sdk::WorldFrame world_;
  bool nwu_ = false;  // derived from Params::gradient_frame at initialize()
};

}  // namespace

ATTITUDE_PLUGIN_LIBRARY(Madgwick)
