// Fuzz target: World Magnetic Model coefficient files (parse_wmm_cof, framework/sensors/src/wmm.cpp) and the field
// of what was read (wmm_field) at a few points and dates: the poles, the equator, a high altitude, the
// start, middle and end of the validity interval and one date outside it.
// Seeds: corpus/wmm/ (the official WMM2015/2020/2025 .COF files, public domain; corpus/README.md).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/sensors/wmm.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  try {
    const attitude::WmmModel m = attitude::parse_wmm_cof(attitude_fuzz::as_string(data, size), "fuzz.COF");
    const attitude::GeodeticPoint points[] = {{45.19, 5.77, 212.0}, {90.0, 0.0, 0.0}, {-90.0, 135.0, 0.0},
                                              {0.0, -180.0, 0.0},   {-33.9, 18.4, 6e5}};
    const double years[] = {m.valid_from(), 0.5 * (m.valid_from() + m.valid_until()), m.valid_until(),
                            m.valid_until() + 1.0};
    for (const auto &p : points)
      for (double y : years) {
        try {
          (void)attitude::wmm_field(m, p, y);
        } catch (const attitude::Error &) {
        }
      }
  } catch (const attitude::Error &) {
  }
  return 0;
}
