// The "os" pseudo-filter (the device's own attitude replayed) through the ABI on a synthetic stream whose
// samples carry device_q.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A moving recording whose samples carry the true attitude as device_q, in the forms a device may report
// it: scaled by a random factor in [0.5, 2] and with the sign flipped on every other sample. Samples 0-9
// and 100-149 carry none; 200 a NaN one, 201 a zero one (both unusable), 202 one with huge components
// (usable once scaled). `usable[k]` says whether sample k's device_q is usable.
Recording device_recording(std::vector<bool> &usable) {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.8, -0.3, 0.2);
  spec.segments = {{1, Vec3::Zero()}, {3, Vec3(0.4, -0.9, 1.3)}, {2, Vec3(-1.5, 0.2, 0.6)}};
  Recording r = synthesize(spec);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> scale(0.5, 2.0);
  usable.assign(r.size(), true);
  for (std::size_t k = 0; k < r.size(); ++k) {
    const Quat q = r.truth[k];
    const double s = (k % 2 ? -1.0 : 1.0) * scale(rng);
    r.samples[k].device_q = {s * q.w(), s * q.x(), s * q.y(), s * q.z()};
    r.samples[k].valid |= ATT_S_DEVICE_ATTITUDE;
  }
  for (std::size_t k = 0; k < 10; ++k) r.samples[k].valid &= ~uint32_t{ATT_S_DEVICE_ATTITUDE}, usable[k] = false;
  for (std::size_t k = 100; k < 150; ++k) r.samples[k].valid &= ~uint32_t{ATT_S_DEVICE_ATTITUDE}, usable[k] = false;
  r.samples[200].device_q = {std::nan(""), 0, 0, 1}, usable[200] = false;
  r.samples[201].device_q = {0, 0, 0, 0}, usable[201] = false;
  const Quat q = r.truth[202];
  r.samples[202].device_q = {1e300 * q.w(), 1e300 * q.x(), 1e300 * q.y(), 1e300 * q.z()};
  return r;
}

double dot(const att_quat &a, const att_quat &b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }

}  // namespace

// The output is the device attitude normalised (equal to the truth up to sign, to rounding), with the sign
// continuous: consecutive outputs never have a negative dot product, and between two usable samples it is
// at least cos(|ω| dt / 2) with |ω| ≤ 1.7 rad/s here (the input flips its sign every other sample). A sample
// without a usable device_q repeats the previous output exactly; before the first one there is no output
// and the status says uninitialised.
TEST_CASE("os replays the device attitude, normalised and sign-continuous", "[os][filter]") {
  const FilterEntry &e = filter("os");
  CHECK((e.desc->capabilities & ATT_CAP_USES_DEVICE_ATTITUDE));
  CHECK(!(e.desc->capabilities & (ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG)));
  CHECK((e.desc->capabilities & ATT_CAP_REALTIME_SAFE));
  std::vector<bool> usable;
  const Recording r = device_recording(usable);
  FilterInstance f = make_filter("os");
  std::vector<att_output> outs;
  run_filter(f, r, nullptr, &outs);
  for (std::size_t k = 0; k < r.size(); ++k) {
    INFO("sample " << k);
    const att_output &o = outs[k];
    if (k < 10) {
      CHECK(o.valid == 0u);
      CHECK(o.status == uint32_t{ATT_ST_UNINITIALIZED});
      continue;
    }
    REQUIRE((o.valid & ATT_O_ATTITUDE));
    CHECK(o.status == 0u);
    if (usable[k]) {
      const Quat q = to_quat(o.q);
      CHECK(std::fabs(q.norm() - 1.0) < 1e-14);
      const double d = q.dot(r.truth[k]);
      CHECK(std::fabs(std::fabs(d) - 1.0) < 1e-12);
    } else {
      const att_output &p = outs[k - 1];
      CHECK(o.q.w == p.q.w);
      CHECK(o.q.x == p.q.x);
      CHECK(o.q.y == p.q.y);
      CHECK(o.q.z == p.q.z);
    }
    if (k > 10) CHECK(dot(o.q, outs[k - 1].q) > 0.0);
    if (k > 10 && usable[k] && usable[k - 1]) CHECK(dot(o.q, outs[k - 1].q) >= std::cos(0.5 * 1.7 * 0.01));
  }
}

// The yaw offset is a rotation about the world up axis applied on the left: q_out = q_z(ψ) ⊗ q_device. For
// ψ = 0.3 rad every output is rot_z(0.3) times the truth (up to sign); ψ = 2π is the identity rotation,
// represented by −1, which the sign continuity absorbs: the same output as ψ = 0 up to sign.
TEST_CASE("os applies its yaw offset on the left", "[os][filter]") {
  std::vector<bool> usable;
  const Recording r = device_recording(usable);
  FilterInstance f = make_filter("os", {{"yaw_offset", 0.3}});
  const auto est = run_filter(f, r);
  FilterInstance g = make_filter("os", {{"yaw_offset", 2 * kPi}});
  const auto est2 = run_filter(g, r);
  double worst = 0, worst2 = 0;
  for (std::size_t k = 10; k < r.size(); ++k) {
    if (!usable[k]) continue;
    worst = std::max(worst, 1.0 - std::fabs(est[k].dot(rot_z(0.3) * r.truth[k])));
    worst2 = std::max(worst2, 1.0 - std::fabs(est2[k].dot(r.truth[k])));
  }
  CHECK(worst < 1e-12);
  CHECK(worst2 < 1e-12);
  // yaw of a level device: exactly the offset added
  const Euler a = euler_zyx(est[10]), b = euler_zyx(r.truth[10]);
  CHECK(wrap_pi(a.yaw - b.yaw) == Approx(0.3).margin(1e-9));
  CHECK(a.pitch == Approx(b.pitch).margin(1e-9));
}

// With an attitude given at initialize() that attitude is the output until the first device attitude.
TEST_CASE("os starts from the attitude given at initialize", "[os][filter]") {
  std::vector<bool> usable;
  const Recording r = device_recording(usable);
  FilterInstance f = make_filter("os");
  const Quat q0 = from_euler_zyx(-2.0, 0.1, 0.4);
  const att_init_info init = init_with_attitude(q0);
  std::vector<att_output> outs;
  const auto est = run_filter(f, r, &init, &outs);
  for (std::size_t k = 0; k < 10; ++k) {
    INFO("sample " << k);
    REQUIRE((outs[k].valid & ATT_O_ATTITUDE));
    CHECK(outs[k].status == 0u);
    CHECK(std::fabs(est[k].dot(q0)) == Approx(1.0).margin(1e-15));
  }
  CHECK(std::fabs(est[10].dot(r.truth[10])) == Approx(1.0).margin(1e-12));
}
