// Fuzz target: the BROAD CSV reader with its sidecar (read_broad_csv, framework/io/src/broad.cpp). One input
// holds both files: the CSV, then the line "%%meta.json%%", then <stem>.meta.json. Without the separator the
// sidecar is absent (the reader's missing-sidecar error). Both go to one temporary folder per process.
// Seeds: corpus/broad_csv/ (BROAD trials trimmed to a few dozen rows, intervals adjusted; corpus/README.md).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/io/broad.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  static const std::string csv = attitude_fuzz::temp_dir().file("trial.csv");
  static const std::string meta = attitude_fuzz::temp_dir().file("trial.meta.json");
  const std::vector<std::string> parts = attitude_fuzz::split(attitude_fuzz::as_string(data, size), "\n%%meta.json%%\n");
  attitude_fuzz::write_file(csv, parts[0]);
  if (parts.size() > 1) attitude_fuzz::write_file(meta, parts[1]);
  else attitude_fuzz::remove_file(meta);
  try {
    const attitude::Recording r = attitude::read_broad(csv);  // dispatches on ".csv" to read_broad_csv
    (void)r;
  } catch (const attitude::Error &) {
  }
  return 0;
}
