// Every filter of the build under the same magnet near a static device (magnet_near_static_device: the field's
// norm up to about 240 uT for 6 s, the seed paper's Fig. 11 setting). Each filter runs twice on the same noisy
// recording, with and without the magnet, from the true attitude; the table printed is the largest difference
// of yaw, pitch and roll between the two runs from the magnet's arrival to the end (20 s, 8 s after it has gone), and
// the difference left at the end (20 s). The per-filter tests hold the bounds the papers give (renaudin: yaw < 1°;
// martin: pitch and roll < 0.1°; vqf, mekf, robust: their rejection); this one is the side-by-side
// measurement, and asserts what holds for every filter: outputs stay unit and finite, and a filter that does
// not use the magnetometer is not changed by it at all (bitwise).
#include <attitude/core/synthetic.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "support.hpp"

using namespace attitude;
using namespace attitude::test;

TEST_CASE("every filter under a magnet near the static device (measured)", "[filter][disturbance]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.7, 0.2, -0.1);
  spec.duration_s = 20;
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  const Recording clean = synthesize(spec);
  spec.mag_disturbance = magnet_near_static_device;
  const Recording disturbed = synthesize(spec);
  const att_init_info init = init_with_attitude(spec.q0);

  std::printf(
      "magnet near a static device, |m| up to 240 uT from 6 s to 12 s: largest change of yaw / pitch / "
      "roll (deg) up to 20 s, and at 20 s\n");
  int measured = 0;
  for (const auto &f : plugins().filters()) {
    if (f.desc->capabilities & ATT_CAP_USES_DEVICE_ATTITUDE) continue;  // no device attitude to replay here
    const std::string id = f.desc->id;
    INFO(id);
    FilterInstance a(f), b(f);
    const auto est = run_filter(a, disturbed, &init);
    const auto ref = run_filter(b, clean, &init);
    REQUIRE(est.size() == ref.size());
    double dyaw = 0, dpitch = 0, droll = 0;
    bool identical = true;
    for (std::size_t i = 0; i < est.size(); ++i) {
      REQUIRE(is_unit(est[i], 1e-6));
      identical = identical && est[i].coeffs() == ref[i].coeffs();
      if (static_cast<double>(disturbed.samples[i].t_ns) * 1e-9 < 6.0) continue;
      const Euler e = euler_zyx(est[i]), r = euler_zyx(ref[i]);
      dyaw = std::max(dyaw, std::fabs(wrap_pi(e.yaw - r.yaw)) * kDeg);
      dpitch = std::max(dpitch, std::fabs(wrap_pi(e.pitch - r.pitch)) * kDeg);
      droll = std::max(droll, std::fabs(wrap_pi(e.roll - r.roll)) * kDeg);
    }
    if (!(f.desc->capabilities & ATT_CAP_USES_MAG)) {
      CHECK(identical);
      continue;
    }
    ++measured;
    std::printf("  %-16s %8.3f %8.3f %8.3f   at 20 s: %.3f deg\n", id.c_str(), dyaw, dpitch, droll,
                angle_deg(est.back(), ref.back()));
  }
  CHECK(measured > 0);
}
