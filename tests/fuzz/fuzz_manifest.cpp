// Fuzz target: the smartphone benchmark's manifest (read_tyrex_manifest, framework/smartphone/src/manifest.cpp,
// with parse_time_intervals for its bad_intervals column), then a look-up by name.
// Seeds: corpus/manifest/ (lines of the tyrex manifest.csv; corpus/README.md).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/smartphone/readers.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  static const std::string path = attitude_fuzz::temp_dir().file("manifest.csv");
  attitude_fuzz::write_file(path, reinterpret_cast<const char *>(data), size);
  try {
    const std::vector<attitude::ManifestEntry> m = attitude::read_tyrex_manifest(path);
    if (!m.empty()) (void)attitude::find_manifest_entry(m, m.back().recording);
    (void)attitude::find_manifest_entry(m, "no such recording");
  } catch (const attitude::Error &) {
  }
  return 0;
}
