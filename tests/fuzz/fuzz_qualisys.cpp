// Fuzz target: the Qualisys (QTM) MAT-file reader (read_qualisys, framework/io/src/qualisys.cpp), then the
// hand-listed bad intervals on what it read (apply_bad_intervals). The input is written to one temporary
// file per process (libmatio reads from a path).
// Seeds: corpus/qualisys/ (tyrex ground-truth files trimmed to a few frames; corpus/README.md).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/io/qualisys.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  static const std::string path = attitude_fuzz::temp_dir().file("Thibaud_Phone_NoDist_Texting.mat");
  attitude_fuzz::write_file(path, reinterpret_cast<const char *>(data), size);
  try {
    attitude::MocapRecording m = attitude::read_qualisys(path);
    (void)attitude::apply_bad_intervals(m, {{0.05, 0.1}, {0.2, 0.2}, {1e3, 2e3}});
    (void)attitude::read_qualisys(path, m.name, 1);  // a second rigid body (usually absent: an Error)
  } catch (const attitude::Error &) {
  }
  return 0;
}
