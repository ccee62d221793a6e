// Fuzz target: the text readers of the smartphone recordings (framework/smartphone/src/readers.cpp): read_timed_table
// with the column counts the Android and iOS files use, read_ini (record.properties, description.txt) and
// read_time_alignment (timeAlignment.txt). The first byte picks the reader, the rest is the file.
// Seeds: corpus/tyrex_text/ (lines of the tyrex recordings; corpus/README.md).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/smartphone/readers.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  if (size == 0) return 0;
  static const std::string path = attitude_fuzz::temp_dir().file("input.txt");
  attitude_fuzz::write_file(path, reinterpret_cast<const char *>(data + 1), size - 1);
  try {
    switch (data[0] % 7) {
      case 0: (void)attitude::read_timed_table(path, 4); break;     // accelerometer, calibrated gyro/mag (Android, iOS)
      case 1: (void)attitude::read_timed_table(path, 7); break;     // Android gyroscope.txt, magnetometer.txt
      case 2: (void)attitude::read_timed_table(path, 5, 6); break;  // Android rotation-vector.txt
      case 3: (void)attitude::read_timed_table(path, 5); break;     // iOS attitude.txt, magnetometer-calibrated.txt
      case 4: (void)attitude::read_timed_table(path, 1, 3); break;  // a range of column counts (padding with NaN)
      case 5: (void)attitude::read_ini(path); break;
      default: (void)attitude::read_time_alignment(path); break;
    }
  } catch (const attitude::Error &) {
  }
  return 0;
}
