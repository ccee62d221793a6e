// "OS": the attitude the device itself reported (Android TYPE_ROTATION_VECTOR, iOS CoreMotion, ...) replayed
// as a filter's output, so that the phone's own estimate is scored like any filter (the seed paper's "OS"
// baseline; docs/benchmark-protocol.md §3.3 and §4 "OS": a black box).
//
// Per sample: if it carries a usable device attitude (ATT_S_DEVICE_ATTITUDE, finite, non-zero norm), the
// output is
//     q_out = q_z(yaw_offset) ⊗ q_device / |q_device|,   q_z(ψ) = [cos(ψ/2), 0, 0, sin(ψ/2)],
// a constant rotation about the world up axis applied on the left, which expresses the OS's frame
// convention in ours (e.g. a magnetic-to-true-north declination correction, as the authors' benchmark
// applies; or +90° for a reference frame with x towards magnetic north). Its sign is chosen so that
// ⟨q_out, q_previous⟩ ≥ 0 (q and −q are the same attitude; the output stays continuous). A sample without
// one holds the last output. Until the first one (and without an attitude given to initialize()) there is
// no output and the status is ATT_ST_UNINITIALIZED.
//
// device_q is taken to be in the ABI's default world frame (ENU): the filter offers ENU only. There is no
// status bit for an unusable device attitude; such a sample simply holds the last output.
#include <attitude/plugin_math.hpp>
#include <attitude/plugin_sdk.hpp>

#include <algorithm>
#include <cmath>

namespace {

using namespace attitude;
using pm::Q;

constexpr double kPi = 3.14159265358979323846;

struct Params {
  double yaw_offset;  // rad: rotation about the world up axis applied on the left of the device attitude
};

class Os {
 public:
  using Params = ::Params;

  static sdk::FilterInfo info() {
    return {"os", "Device (OS) attitude", "1.0.0", "attitude",
            "The attitude the device reported with each sample (e.g. Android's rotation vector), normalised, "
            "sign-continuous and rotated about the world up axis by a constant yaw offset; the seed paper's "
            "\"OS\" baseline.",
            ATT_CAP_USES_DEVICE_ATTITUDE | ATT_CAP_REALTIME_SAFE | ATT_CAP_DETERMINISTIC};
  }

  static sdk::ParamTable<Params> param_table() {
    return {
        sdk::real<Params>(1, "yaw_offset", &Params::yaw_offset, 0.0, -2.0 * kPi, 2.0 * kPi, "rad",
                          "constant rotation about the world up axis applied on the left: q_out = q_z(yaw) (x) "
                          "q_device (e.g. a declination correction)",
                          sdk::kRuntime),
    };
  }

  struct State {
    Q q;  // last output, q_enu_from_body
    bool has_attitude;
  } state{};

  explicit Os(const sdk::CreateContext &) {}

  void initialize(const Params &, const sdk::Init &init) {
    state = State{};
    if (init.has_attitude) {
      state.q = pm::normalized(pm::q4(init.q0));
      state.has_attitude = true;
    }
  }

  void update(const Params &p, const sdk::Sample &s, att_output &out) {
    out.status = 0;
    if (s.has_device_q) {
      Q d = pm::q4(s.raw->device_q);
      const double scale = std::max({std::fabs(d.w), std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
      if (pm::finite(d) && scale > 0.0) d = (1.0 / scale) * d;  // no overflow in the norm below
      const double n = pm::norm(d);
      if (pm::finite(d) && std::isfinite(n) && n > 1e-12) {
        const Q yaw{std::cos(0.5 * p.yaw_offset), 0.0, 0.0, std::sin(0.5 * p.yaw_offset)};
        Q q = pm::normalized(yaw * ((1.0 / n) * d));
        if (state.has_attitude && pm::dot(q, state.q) < 0.0) q = -1.0 * q;
        state.q = q;
        state.has_attitude = true;
      }
    }
    if (!state.has_attitude) {
      out.status = ATT_ST_UNINITIALIZED;
      return;
    }
    out.q = pm::to_att(state.q);
    out.valid = ATT_O_ATTITUDE;
  }
};

}  // namespace

ATTITUDE_PLUGIN_LIBRARY(Os)
