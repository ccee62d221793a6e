// Fuzz target: the BROAD MATLAB reader (read_broad_mat, framework/io/src/broad.cpp). libmatio reads from a
// path, so each input is written to one temporary file per process and read from there.
// Seeds: corpus/broad_mat/ (BROAD trials trimmed to a few dozen rows; corpus/README.md).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/io/broad.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  static const std::string path = attitude_fuzz::temp_dir().file("trial.mat");
  attitude_fuzz::write_file(path, reinterpret_cast<const char *>(data), size);
  try {
    const attitude::Recording r = attitude::read_broad(path);  // dispatches on ".mat" to read_broad_mat
    (void)r;
  } catch (const attitude::Error &) {
  }
  return 0;
}
