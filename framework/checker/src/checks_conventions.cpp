// Frame and sign conventions (ENU against NED, the device attitude), determinism, and a synthetic
// recording's accuracy.
#include <algorithm>
#include <attitude/core/rotation.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "checks_support.hpp"

namespace attitude::check_detail {

namespace {

// q_ned_from_enu: NED = (north, east, down) = (y, x, -z) of ENU, the half turn about (1, 1, 0) / sqrt(2).
Quat ned_from_enu() {
  return Quat(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
}

// Started at the true attitude, the estimate stays within 10 deg of the truth. The bound: on this recording
// plain gyro integration drifts by at most |gyro bias| * duration = 0.0054 rad/s * 11 s = 3.4 deg (the
// white noise adds ~0.01 deg), and accelerometer / magnetometer corrections only reduce that; a convention
// error (conjugated quaternion, body/world increment order, ENU/NED swap) is of the order of the rotations
// (two 3 s turns of about 0.8 rad/s: ~135 deg each).

}  // namespace

std::string check_conventions(Ctx &c) {
  const Recording &r = data();
  const auto &s = r.samples;
  std::string summary;
  for (uint32_t frame : {uint32_t{ATT_FRAME_ENU}, uint32_t{ATT_FRAME_NED}}) {
    if (frame == ATT_FRAME_NED && !(c.d->capabilities & ATT_CAP_FRAME_NED)) continue;
    const char *fname = frame == ATT_FRAME_NED ? "NED" : "ENU";
    const Quat rot = frame == ATT_FRAME_NED ? ned_from_enu() : Quat::Identity();
    Instance f(c.L, c.d, frame);
    att_init_info in = make_init_info();
    in.valid = ATT_I_ATTITUDE;
    in.q0 = to_att((rot * r.truth[0]).normalized());
    f.init(&in);
    const Run run = run_updates(f, s);
    double worst = 0.0;
    std::size_t worst_i = 0, with = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (run.rc[i] < 0 || !(run.out[i].valid & ATT_O_ATTITUDE)) continue;
      ++with;
      const Quat want = rot * r.truth[i];
      const att_quat &q = run.out[i].q;
      const double dot = std::fabs(q.w * want.w() + q.x * want.x() + q.y * want.y() + q.z * want.z());
      const double err = 2.0 * std::acos(std::min(1.0, dot)) * 180.0 / 3.14159265358979323846;
      if (err > worst) {
        worst = err;
        worst_i = i;
      }
    }
    if (with == 0) fail(std::string("no attitude output at all (") + fname + ")");
    char b[200];
    if (worst > 10.0) {
      std::snprintf(b, sizeof b, "%s: the estimate is %.1f deg from the true attitude at ", fname, worst);
      fail(b + at(s[worst_i], worst_i) + " (expected < 10 deg: Hamilton, scalar first, q_world_from_body, " + fname +
           " world; see attitude/plugin.h)");
    }
    std::snprintf(b, sizeof b, "%s%s max %.2f deg", summary.empty() ? "" : ", ", fname, worst);
    summary += b;
  }
  return "started at the truth, the estimate stays within 10 deg of it over the synthetic recording (" + summary + ")";
}

std::string check_determinism(Ctx &c) {
  const auto &s = data().samples;
  const auto &s2 = other_data().samples;
  const bool bits = deterministic(*c.d);
  Instance ref(c.L, c.d), ref2(c.L, c.d);
  ref.init();
  ref2.init();
  const Run want = run_updates(ref, s);
  const Run want2 = run_updates(ref2, s2);
  Instance a(c.L, c.d), b(c.L, c.d), o(c.L, c.d);
  a.init();
  b.init();
  o.init();
  Run ra, rb, ro;
  const std::size_t n = std::min(s.size(), s2.size());
  for (Run *r : {&ra, &rb, &ro}) {
    r->out.assign(n, make_output());
    r->rc.assign(n, ATT_OK);
  }
  for (std::size_t i = 0; i < n; ++i) {
    ra.rc[i] = a.update(s[i], ra.out[i]);
    ro.rc[i] = o.update(s2[i], ro.out[i]);
    rb.rc[i] = b.update(s[i], rb.out[i]);
  }
  Run w{std::vector<att_output>(want.out.begin(), want.out.begin() + static_cast<std::ptrdiff_t>(n)),
        std::vector<att_result>(want.rc.begin(), want.rc.begin() + static_cast<std::ptrdiff_t>(n))};
  Run w2{std::vector<att_output>(want2.out.begin(), want2.out.begin() + static_cast<std::ptrdiff_t>(n)),
         std::vector<att_result>(want2.rc.begin(), want2.rc.begin() + static_cast<std::ptrdiff_t>(n))};
  require_same(ra, w, s, 0, bits, "instance A (interleaved with others) differs from an instance run alone");
  require_same(rb, w, s, 0, bits, "instance B (interleaved with others) differs from an instance run alone");
  require_same(ro, w2, s2, 0, bits, "the instance on other data (interleaved) differs from one run alone");
  return std::string("interleaved instances match instances run alone, ") + (bits ? "bitwise" : "within 1e-9") +
         " (no shared mutable state)";
}

std::string check_synthetic(Ctx &c) {
  const auto &s = data().samples;
  std::string frames = "ENU";
  for (uint32_t frame : {uint32_t{ATT_FRAME_ENU}, uint32_t{ATT_FRAME_NED}}) {
    if (frame == ATT_FRAME_NED && !(c.d->capabilities & ATT_CAP_FRAME_NED)) continue;
    if (frame == ATT_FRAME_NED) frames += " and NED";
    const std::string fr = frame == ATT_FRAME_NED ? " (NED)" : "";
    Instance f(c.L, c.d, frame);
    f.init();
    const Run r = run_updates(f, s);
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (r.rc[i] < 0) fail(at(s[i], i) + fr + ": returned " + code(r.rc[i]) + " on clean data: " + f.error());
      if ((r.out[i].valid & ATT_O_ATTITUDE) && !unit_finite(r.out[i].q))
        fail(at(s[i], i) + fr + ": attitude " + quat_text(r.out[i].q) + " is not finite and unit");
    }
    if (!(r.out.back().valid & ATT_O_ATTITUDE)) fail("no attitude at the last sample of an 11 s recording" + fr);
  }
  return std::to_string(s.size()) + " samples at 100 Hz (" + frames +
         "): every call succeeded, every attitude finite and unit";
}

}  // namespace attitude::check_detail
