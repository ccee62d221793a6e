// Fuzz target: the BROAD MATLAB readers (read_broad_mat, framework/io/src/broad.cpp, and the packed one,
// broad_packed.cpp). libmatio reads from a path, so each input is written to one temporary file per process
// and read from there. The packed reader must give what read_broad_mat gives: the same error, or the same
// samples, ground truth and mask, bitwise (docs/streaming.md); anything else aborts.
// Seeds: corpus/broad_mat/ (BROAD trials trimmed to a few dozen rows; corpus/README.md).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/io/broad.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

std::string read_error(attitude::Recording (*read)(const std::string &), const std::string &path,
                       attitude::Recording &r) {
  try {
    r = read(path);
  } catch (const attitude::Error &e) {
    return std::string("error: ") + e.what();
  }
  return "";
}

void require(bool ok, const char *what) {
  if (ok) return;
  std::fprintf(stderr, "packed BROAD reader differs from read_broad_mat: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  static const std::string path = attitude_fuzz::temp_dir().file("trial.mat");
  attitude_fuzz::write_file(path, reinterpret_cast<const char *>(data), size);
  attitude::Recording whole, packed;
  const std::string e1 = read_error(attitude::read_broad, path, whole);  // dispatches on ".mat"
  const std::string e2 = read_error(attitude::read_broad_mat_packed, path, packed);
  require(e1 == e2, "the error");
  if (!e1.empty()) return 0;
  const attitude::Recording m = attitude::materialized(packed);
  require(m.samples.size() == whole.samples.size() && m.truth.size() == whole.truth.size(), "the sizes");
  require(std::memcmp(m.samples.data(), whole.samples.data(), whole.samples.size() * sizeof(att_sample)) == 0,
          "the samples");
  for (std::size_t i = 0; i < whole.truth.size(); ++i)
    require(std::memcmp(m.truth[i].coeffs().data(), whole.truth[i].coeffs().data(), 4 * sizeof(double)) == 0,
            "the ground truth");
  require(m.score_mask == whole.score_mask && m.rate_hz == whole.rate_hz && m.info == whole.info, "the mask");
  return 0;
}
