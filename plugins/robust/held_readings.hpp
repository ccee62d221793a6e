// Readings held by the input across a gap: a recording without a new sample for a while, resampled onto a
// fixed grid by holding (or extrapolating) the last reading, as the smartphone benchmark's "gaps: hold" does.
// The host says so per sample with the ATT_S_GYRO_HELD / ATT_S_ACCEL_HELD / ATT_S_MAG_HELD bits (no new
// reading of that sensor since the previous sample). A sensor held for at least `after` seconds is taken as
// absent: its value is not a new measurement. A host that does not set the bits gets the plain filter, and a
// reading that happens to repeat (a noise-free simulation, a coarse quantiser at rest) is never mistaken for
// a held one.
#pragma once
#include <attitude/plugin_sdk.hpp>

namespace robust_held {

// How long one sensor has been held (trivially copyable).
struct Track {
  double held_for;  // s
};

// Feeds one usable reading (flagged: the sample's ATT_S_*_HELD bit for it; dt: the sample's step, s). True
// when the sensor has been held for at least `after` seconds; `after` <= 0 is off (the track is not touched).
inline bool held(Track &t, bool flagged, double dt, double after) {
  if (!(after > 0.0)) return false;
  if (!flagged) {
    t.held_for = 0.0;
    return false;
  }
  t.held_for += dt;
  return t.held_for >= after - 1e-9;  // tolerance: `after` as a sum of grid steps
}

// The sample's held bit for one sensor (ATT_S_GYRO_HELD, ATT_S_ACCEL_HELD or ATT_S_MAG_HELD).
inline bool flagged(const att_sample &s, uint32_t held_bit) { return (s.valid & held_bit) != 0; }

}  // namespace robust_held
