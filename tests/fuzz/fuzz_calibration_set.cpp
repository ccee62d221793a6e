// Fuzz target: the calibration set YAML reader (calibration_set_from_yaml, framework/sensors/src/calibration_set.cpp).
// A set it accepts is written again (to_yaml) and re-read: calibration.hpp promises an exact round trip
// (17 significant digits), so any difference aborts.
// Seeds: corpus/calibration_set/ (sets written by to_yaml from the tyrex calibration recordings, and
// hand-written variants of the documented form).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/sensors/calibration.hpp>

namespace {

bool same(const attitude::SensorCalibration &a, const attitude::SensorCalibration &b) { return a.M == b.M && a.b == b.b; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  attitude::CalibrationSet set;
  try {
    set = attitude::calibration_set_from_yaml(attitude_fuzz::as_string(data, size), "fuzz.yaml");
  } catch (const attitude::Error &) {
    return 0;
  }
  const std::string yaml = attitude::to_yaml(set);
  const attitude::CalibrationSet back = attitude::calibration_set_from_yaml(yaml, "round trip");  // must not throw
  if (back.name != set.name || !same(back.accelerometer, set.accelerometer) || !same(back.gyroscope, set.gyroscope) ||
      !same(back.magnetometer, set.magnetometer))
    std::abort();
  return 0;
}
