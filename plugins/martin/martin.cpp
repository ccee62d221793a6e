// Martin & Salaün invariant nonlinear observer: attitude, gyro bias, and the scale factors of the
// accelerometer and of the a x m cross product.
//
// Source: P. Martin, E. Salaün, "Design and implementation of a low-cost observer-based attitude and heading
// reference system", Control Engineering Practice 18(7), 2010 (its invariant observer and gains; the
// paper's own text was not at hand, so no equation numbers are cited), as written in the seed paper (Michel
// et al. 2015, section III, Algorithm 4) with the gains of its section IV. The magnetometer enters only through c = a x m and d = c x a, both perpendicular to a, so a
// magnetic disturbance can turn the estimate about the vertical only: it never tilts it.
//
// Measurements (body, RAW magnitudes, no normalisation): a, m, c = a x m, d = c x a.
// References (world, ENU): A = [0, 0, g] (specific force at rest), B = the earth field, C = A x B, D = C x A
// (C points west and D north, with |C| = g B_h and |D| = g² B_h, B_h the horizontal field; B's vertical part
// cancels out, as the seed paper notes: only E m_y = B_h is needed). With q the previous estimate:
//
//   E_A = A - q ⊗ a ⊗ q* / â_s,  E_C = C - q ⊗ c ⊗ q* / ĉ_s,  E_D = D - q ⊗ d ⊗ q* / (â_s ĉ_s)
//   L = k_a A x E_A / |A|² + k_c C x E_C / |C|² + k_d D x E_D / |D|²      (the seed's g², (B_h g)², (B_h g²)²)
//   M = -k_σ L
//   N = k_n (k_a s_A + k_d s_D) / (k_a + k_d),  O = k_o (k_c s_C + k_d s_D) / (k_c + k_d)
//   s_R = ⟨E_R, E_R - R⟩ / |R|²  (R = A, C, D)
//   q̇ = ½ q ⊗ [0; ω - b̂] + [0; L] ⊗ q,   b̂̇ = q* ⊗ M ⊗ q,   â̇_s = â_s N,   ĉ̇_s = ĉ_s O
//
// integrated with one Euler step per sample (q normalised). For small errors L = -K φ (φ the world-frame
// error, K = k_a(I - ÂÂ^T) + k_c(I - ĈĈ^T) + k_d(I - D̂D̂^T)): the tilt about the north axis is corrected at
// the rate 2(k_a + k_c), about the west axis at 2(k_a + k_d), the heading at 2(k_c + k_d), each axis closing
// with the bias integrator the loop s² + 2k s + k_σ k = 0. The seed's extraction prints the normaliser of
// O as (k_a + k_d); this plugin uses (k_c + k_d), the weights of O's own two terms, as the authors' benchmark
// does. s_R vanishes when the scale is right and the direction too, and has the sign that moves â_s, ĉ_s
// towards the measured magnitudes.
//
// The authors' benchmark (docs/benchmark-protocol.md §4, "Martin", a port of sensbiotk's code): reference_scale
// = unit (A = sign(a_ref) = [0,0,1], B = sign(m_ref) = [0,1,-1], so C = [-1,0,0], D = [0,1,0], and â_s, ĉ_s
// start at 1 and must grow to g and g B_h), scale_error = benchmark (s_A = ‖E_A‖ - E_A,z, s_C = ‖E_C‖ - E_C,y,
// s_D = ‖E_D‖ - E_D,x: the components C and D have in NED, kept in ENU by that code), la = 0.7, lc = 0.1,
// ld = 0.01, n = o = 0.01, σ = 0.002. That code's parameter k (= 10) is never used.
//
// References from the data: g = init.gravity or |a| of the first usable accelerometer sample; B =
// init.mag_ref (its horizontal part) or, by default, |m| cos(inc) north with the inclination inc between the
// first accelerometer and magnetometer pair. â_s = ĉ_s = 1 at (re)start; b̂ = init.gyro_bias0 or 0.
#include <attitude/plugin_frame.hpp>
#include <attitude/plugin_math.hpp>
#include <attitude/plugin_sdk.hpp>

namespace {

using namespace attitude;
using pm::Q;
using pm::V3;

enum class ReferenceScale : int { kPhysical = 0, kUnit = 1 };
enum class ScaleError : int { kPaper = 0, kBenchmark = 1 };

struct Params {
  double ka;       // 1/s: accelerometer direction gain
  double kc;       // 1/s: c = a x m direction gain (heading)
  double kd;       // 1/s: d = c x a direction gain
  double kn;       // 1/s: accelerometer scale gain
  double ko;       // 1/s: cross-product scale gain
  double k_sigma;  // 1/s: gyro-bias gain (M = -k_σ L)
  ReferenceScale reference_scale;
  ScaleError scale_error;
};

class Martin {
 public:
  using Params = ::Params;

  static sdk::FilterInfo info() {
    return {"martin", "Martin-Salaün invariant observer", "1.0.0", "attitude",
            "Invariant nonlinear observer of Martin & Salaün 2010 (Control Eng. Practice): the magnetometer acts "
            "through a x m only, so it corrects the heading and never the tilt; estimates the gyro bias and the "
            "scales of a and a x m. The authors' benchmark variant (unit references, its scale errors, sigma "
            "0.002) by parameters.",
            ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG | ATT_CAP_OUT_GYRO_BIAS |
                ATT_CAP_REALTIME_SAFE | ATT_CAP_DETERMINISTIC | ATT_CAP_FRAME_NED};
  }

  static sdk::ParamTable<Params> param_table() {
    return {
        sdk::real<Params>(1, "ka", &Params::ka, 0.7, 0.0, 100.0, "1/s",
                          "gain of the accelerometer direction error E_A (the benchmark's la)", sdk::kRuntime),
        sdk::real<Params>(2, "kc", &Params::kc, 0.1, 0.0, 100.0, "1/s",
                          "gain of the a x m direction error E_C (the benchmark's lc)", sdk::kRuntime),
        sdk::real<Params>(3, "kd", &Params::kd, 0.01, 0.0, 100.0, "1/s",
                          "gain of the (a x m) x a direction error E_D (the benchmark's ld)", sdk::kRuntime),
        sdk::real<Params>(4, "kn", &Params::kn, 0.01, 0.0, 100.0, "1/s",
                          "gain of the accelerometer scale estimate a_s (the benchmark's n)", sdk::kRuntime),
        sdk::real<Params>(5, "ko", &Params::ko, 0.01, 0.0, 100.0, "1/s",
                          "gain of the a x m scale estimate c_s (the benchmark's o)", sdk::kRuntime),
        sdk::real<Params>(6, "k_sigma", &Params::k_sigma, 0.05, 0.0, 100.0, "1/s",
                          "gyro-bias gain, M = -k_sigma L (paper 0.05, benchmark sigma 0.002); 0 freezes the bias",
                          sdk::kRuntime),
        sdk::enumeration<Params, ReferenceScale>(
            7, "reference_scale", &Params::reference_scale, ReferenceScale::kPhysical, {"physical", "unit"},
            "references with their magnitudes (A = [0,0,g], B = earth field; the scales start right) or the "
            "benchmark's unit signs (A = [0,0,1], B = [0,1,-1])"),
        sdk::enumeration<Params, ScaleError>(
            8, "scale_error", &Params::scale_error, ScaleError::kPaper, {"paper", "benchmark"},
            "scale errors s_R = <E_R, E_R - R>/|R|^2 (paper) or the benchmark's |E_A| - E_A,z, |E_C| - E_C,y, "
            "|E_D| - E_D,x",
            sdk::kRuntime),
    };
  }

  // Everything that evolves; saved and restored by the state extension.
  struct State {
    Q q;          // q_enu_from_body
    V3 bias;      // rad/s, body frame
    double a_s;   // accelerometer scale estimate
    double c_s;   // a x m scale estimate
    V3 A, C, D;   // world references (ENU), valid with has_a_ref / has_cd_ref
    double g;     // m/s²
    V3 b_h;       // horizontal earth field, ENU (uT), valid with has_field
    bool has_attitude;
    bool has_gravity;
    bool has_field;
    bool has_a_ref;
    bool has_cd_ref;
  } state{};

  explicit Martin(const sdk::CreateContext &ctx) : world_(ctx.world_frame) {}

  void initialize(const Params &p, const sdk::Init &init) {
    state = State{};
    state.a_s = 1.0;
    state.c_s = 1.0;
    if (init.has_attitude) {
      state.q = world_.to_enu(pm::q4(init.q0));
      state.has_attitude = true;
    }
    if (init.has_gyro_bias) state.bias = pm::v3(init.gyro_bias0);
    if (init.has_gravity) {
      state.g = init.gravity;
      state.has_gravity = true;
    }
    if (init.has_mag_ref) {
      const V3 m = world_.to_enu(pm::v3(init.mag_ref));
      set_field(V3{m.x, m.y, 0.0});
    }
    make_references(p);
  }

  void update(const Params &p, const sdk::Sample &s, att_output &out) {
    const att_sample &r = *s.raw;
    const bool gyro_ok = sdk::usable_gyro(r);
    const bool acc_ok = sdk::usable(r, ATT_S_ACCEL, r.accel);
    bool mag_ok = sdk::usable(r, ATT_S_MAG, r.mag);
    out.status = sdk::skipped_bits(gyro_ok, acc_ok, mag_ok);
    const V3 a = pm::v3(r.accel), m = pm::v3(r.mag);
    if (acc_ok && !state.has_gravity) {
      state.g = pm::norm(a);  // gravity from the first usable accelerometer sample
      state.has_gravity = true;
    }
    if (acc_ok && mag_ok && !state.has_field) {
      // No reference given: the horizontal field |m| cos(inc) towards north, inc measured between the first
      // a, m pair (independent of the current estimate).
      set_field(V3{0.0, pm::norm(m) * pm::dip_reference(a, m).y, 0.0});
    }
    make_references(p);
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

    // The magnetometer acts through c = a x m: it needs the accelerometer, a field reference, and a, m not
    // parallel. Otherwise its correction is skipped.
    V3 c{}, d{};
    if (mag_ok) {
      c = pm::cross(a, m);
      d = pm::cross(c, a);
      const double nc = pm::norm(c), nd = pm::norm(d);
      mag_ok = acc_ok && state.has_cd_ref && nc > 1e-9 * pm::norm(a) * pm::norm(m) && std::isfinite(nd) && nd > 0.0;
      if (!mag_ok) out.status |= ATT_ST_MAG_SKIPPED;
    }

    // Output errors, correction L and scale innovations N, O.
    V3 L{};
    double sa = 0.0, sc = 0.0, sd = 0.0;
    const bool use_a = acc_ok && state.has_a_ref;
    if (use_a) {
      const V3 ea = state.A - (1.0 / state.a_s) * pm::rotate(state.q, a);
      L = L + (p.ka / pm::dot(state.A, state.A)) * pm::cross(state.A, ea);
      sa = scale_error(p, ea, state.A, 2);
    }
    if (mag_ok) {
      const V3 ec = state.C - (1.0 / state.c_s) * pm::rotate(state.q, c);
      const V3 ed = state.D - (1.0 / (state.a_s * state.c_s)) * pm::rotate(state.q, d);
      L = L + (p.kc / pm::dot(state.C, state.C)) * pm::cross(state.C, ec) +
          (p.kd / pm::dot(state.D, state.D)) * pm::cross(state.D, ed);
      sc = scale_error(p, ec, state.C, 1);
      sd = scale_error(p, ed, state.D, 0);
    }
    const double n = (use_a && p.ka + p.kd > 0.0) ? p.kn * (p.ka * sa + p.kd * sd) / (p.ka + p.kd) : 0.0;
    const double o = (mag_ok && p.kc + p.kd > 0.0) ? p.ko * (p.kc * sc + p.kd * sd) / (p.kc + p.kd) : 0.0;

    // One Euler step of the observer, every derivative taken at the previous state.
    const double dt = s.dt;
    const V3 w = (gyro_ok ? pm::v3(r.gyro) : state.bias) - state.bias;  // zero rate without a gyro
    const Q qdot = 0.5 * (state.q * pm::pure(w)) + pm::pure(L) * state.q;
    const V3 bias_dot = -p.k_sigma * pm::rotate_inv(state.q, L);  // b̂̇ = q* ⊗ (-k_σ L) ⊗ q
    state.q = pm::normalized(state.q + dt * qdot);
    const V3 bias = state.bias + dt * bias_dot;
    if (pm::finite(bias)) state.bias = bias;
    state.a_s = positive_step(state.a_s, dt * n);
    state.c_s = positive_step(state.c_s, dt * o);
    write(out);
  }

 private:
  // s_R: the paper's <E, E - R> / |R|², or the benchmark's |E| - E_i (i the component R has in NED).
  static double scale_error(const Params &p, const V3 &e, const V3 &ref, int component) {
    if (p.scale_error == ScaleError::kPaper) return pm::dot(e, e - ref) / pm::dot(ref, ref);
    const double ei = component == 0 ? e.x : component == 1 ? e.y : e.z;
    return pm::norm(e) - ei;
  }

  // x (1 + rate): the Euler step of ẋ = x N, kept positive and finite (a step that would not be keeps x).
  static double positive_step(double x, double rate) {
    const double y = x * (1.0 + rate);
    return (std::isfinite(y) && y > 1e-12 && y < 1e12) ? y : x;
  }

  void set_field(const V3 &b_h) {
    if (!(pm::norm(b_h) > 0.0) || !pm::finite(b_h)) return;
    state.b_h = b_h;
    state.has_field = true;
  }

  // A, C = A x B, D = C x A from g and the horizontal field, physical or unit (the benchmark's signs).
  void make_references(const Params &p) {
    const bool unit = p.reference_scale == ReferenceScale::kUnit;
    if (!state.has_a_ref && (unit || state.has_gravity)) {
      state.A = V3{0.0, 0.0, unit ? 1.0 : state.g};
      state.has_a_ref = true;
    }
    if (!state.has_cd_ref && state.has_a_ref && state.has_field) {
      const V3 bh = unit ? pm::normalized(state.b_h) : state.b_h;
      state.C = pm::cross(state.A, bh);
      state.D = pm::cross(state.C, state.A);
      state.has_cd_ref = true;
    }
  }

  void write(att_output &out) const {
    out.q = pm::to_att(world_.from_enu(state.q));
    out.gyro_bias = pm::to_att(state.bias);
    out.valid = ATT_O_ATTITUDE | ATT_O_GYRO_BIAS;
  }

  sdk::WorldFrame world_;
};

}  // namespace

ATTITUDE_PLUGIN_LIBRARY(Martin)
