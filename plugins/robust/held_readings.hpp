// Readings held by the input across a gap: a recording without a new sample for a while, resampled onto a
// fixed grid by holding the last value (the smartphone benchmark's "gaps: hold"), repeats that value bitwise.
// A reading that has repeated bitwise for at least `after` seconds is taken as held: not a new measurement.
// A real sensor's noise makes such a run of identical three-axis readings implausible at that length.
#pragma once
#include <attitude/plugin_sdk.hpp>
#include <cstring>

namespace robust_held {

// The last distinct reading of one sensor and how long it has been repeated (trivially copyable).
struct Track {
  att_vec3 last;
  double repeated_for;  // s
  bool has;
};

// Feeds one usable reading (dt: the sample's step, s). True when it repeats the previous one bitwise and the
// repetition has lasted at least `after` seconds; `after` <= 0 is off (the track is not touched).
inline bool held(Track &t, const att_vec3 &v, double dt, double after) {
  if (!(after > 0.0)) return false;
  const bool same = t.has && std::memcmp(&t.last, &v, sizeof v) == 0;
  if (same) {
    t.repeated_for += dt;
    return t.repeated_for >= after - 1e-9;  // tolerance: `after` as a sum of grid steps
  }
  t.last = v;
  t.repeated_for = 0.0;
  t.has = true;
  return false;
}

}  // namespace robust_held
