// The packed BROAD reader (a long recording never held whole, docs/streaming.md) gives bitwise what the
// whole reader gives, on the shipped trial and on files written here, and the same errors on damaged ones;
// a run over packed recordings scores bitwise as one over whole recordings.
#include <matio.h>

#include <attitude/core/error.hpp>
#include <attitude/io/broad.hpp>
#include <attitude/io/packed_columns.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "support.hpp"

using namespace attitude;
namespace fs = std::filesystem;

namespace {

std::string shipped_trial() {
  return test::source_dir() + "/datasets/broad/01_undisturbed_slow_rotation_A.mat";
}

bool same_bits(const Quat &a, const Quat &b) {
  return std::memcmp(a.coeffs().data(), b.coeffs().data(), 4 * sizeof(double)) == 0;
}

void require_same(const Recording &whole, const Recording &packed) {
  REQUIRE(packed.stream);
  REQUIRE(packed.samples.empty());
  REQUIRE(packed.size() == whole.size());
  const Recording m = materialized(packed);
  REQUIRE_FALSE(m.stream);
  REQUIRE(m.samples.size() == whole.samples.size());
  CHECK(std::memcmp(m.samples.data(), whole.samples.data(), whole.samples.size() * sizeof(att_sample)) == 0);
  REQUIRE(m.truth.size() == whole.truth.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < whole.truth.size(); ++i) differ += same_bits(m.truth[i], whole.truth[i]) ? 0 : 1;
  CHECK(differ == 0);
  CHECK(packed.score_mask == whole.score_mask);
  CHECK(packed.rate_hz == whole.rate_hz);
  CHECK(packed.name == whole.name);
  CHECK(packed.info == whole.info);
}

void put(mat_t *m, const char *name, const std::vector<double> &data, std::size_t rows, std::size_t cols) {
  std::size_t dims[2] = {rows, cols};
  std::vector<double> copy = data;
  matvar_t *v = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, copy.data(), 0);
  REQUIRE(v);
  REQUIRE(Mat_VarWrite(m, v, MAT_COMPRESSION_ZLIB) == 0);
  Mat_VarFree(v);
}

struct Columns {
  std::size_t n;
  std::vector<double> g, a, mg, q, mv;
  double rate = 100.0;
  explicit Columns(std::size_t rows) : n(rows), g(3 * n), a(3 * n), mg(3 * n), q(4 * n), mv(n) {
    for (std::size_t i = 0; i < n; ++i) {
      g[i] = 0.001 * static_cast<double>(i);
      a[2 * n + i] = 9.81;
      mg[n + i] = 20;
      mg[2 * n + i] = -40;
      q[i] = std::cos(1e-4 * static_cast<double>(i));
      q[3 * n + i] = std::sin(1e-4 * static_cast<double>(i));
      mv[i] = (i % 1000) < 600 ? 1 : 0;
    }
  }
  std::string write(const std::string &name) const {
    const std::string path = test::temp_dir("broad-packed-" + name) + "/" + name + ".mat";
    mat_t *m = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    REQUIRE(m);
    put(m, "imu_gyr", g, n, 3);
    put(m, "imu_acc", a, n, 3);
    put(m, "imu_mag", mg, n, 3);
    put(m, "opt_quat", q, n, 4);
    put(m, "movement", mv, n, 1);
    put(m, "sampling_rate", {rate}, 1, 1);
    Mat_Close(m);
    return path;
  }
};

std::string error_of(Recording (*read)(const std::string &), const std::string &path) {
  try {
    read(path);
  } catch (const Error &e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("packed BROAD: the shipped trial reads bitwise as read_broad_mat reads it", "[broad][packed]") {
  const Recording whole = read_broad_mat(shipped_trial()), packed = read_broad_mat_packed(shipped_trial());
  require_same(whole, packed);
  // Any rows, across the blocks: [4000, 4200) spans blocks 0 and 1.
  std::vector<att_sample> s(200);
  std::vector<Quat> q(200);
  packed.stream->read(4000, 200, s.data(), q.data());
  CHECK(std::memcmp(s.data(), whole.samples.data() + 4000, 200 * sizeof(att_sample)) == 0);
  for (std::size_t k = 0; k < 200; ++k) CHECK(same_bits(q[k], whole.truth[4000 + k]));
}

TEST_CASE("packed BROAD: a file of several blocks and a partial last one", "[broad][packed]") {
  Columns c(3 * PackedColumns::kBlockRows + 17);
  c.q[5] = std::nan("");     // no ground truth at row 6
  c.q[c.n - 1] = 1.005;  // the last row's w: within 1 % of unit, normalised
  c.q[4 * c.n - 1] = 0.0;
  const std::string p = c.write("blocks");
  require_same(read_broad_mat(p), read_broad_mat_packed(p));
}

TEST_CASE("packed BROAD: a damaged file gives read_broad_mat's error", "[broad][packed][damaged]") {
  const std::size_t n = 5000;
  std::vector<std::pair<std::string, Columns>> cases;
  auto add = [&](const std::string &name, auto change) {
    Columns c(n);
    change(c);
    cases.emplace_back(name, c);
  };
  add("nan-gyro", [](Columns &c) { c.g[4500] = std::nan(""); });
  add("inf-mag-and-bad-truth-later", [](Columns &c) {
    c.mg[c.n + 4800] = INFINITY;
    c.q[4100] = 5.0;
  });
  add("truth-norm", [](Columns &c) { c.q[4200] = 1e154; });
  add("truth-before-gyro", [](Columns &c) {
    c.q[100] = 2.0;
    c.g[200] = std::nan("");
  });
  add("movement-value", [](Columns &c) { c.mv[4999] = 2.0; });
  add("rate", [](Columns &c) { c.rate = 1e6; });
  for (const auto &[name, c] : cases) {
    INFO(name);
    const std::string p = c.write(name);
    const std::string expected = error_of(read_broad_mat, p);
    REQUIRE_FALSE(expected.empty());
    CHECK(error_of(read_broad_mat_packed, p) == expected);
  }
  const std::string absent = test::temp_dir("broad-packed-absent") + "/absent.mat";
  CHECK(error_of(read_broad_mat_packed, absent) == error_of(read_broad_mat, absent));
}

TEST_CASE("packed BROAD: a run scores bitwise as over the whole recording", "[broad][packed][runner]") {
  // Alone, the metrics sink lets the run pack the recording; an estimates sink makes it read it whole.
  const std::string head = "experiment: packed\ninputs:\n  - name: broad\n    type: broad\n    paths: [\"" +
                           shipped_trial() +
                           "\"]\nfilters:\n  - plugin: madgwick\n    params: {beta: 0.12, zeta: 0.0}\n"
                           "  - vqf\n  - plugin: madgwick\n    name: madgwick-gated\n"
                           "    gate: {threshold_uT: 15, wait_s: 2, replay_s: 3, buffer: before}\n  - robust-smoother\n"
                           "sinks:\n  - type: metrics\n    metrics: [total_rmse, heading_rmse, inclination_rmse]\n";
  const RunSummary packed = test::run_graph_text("packed-run", head);
  const RunSummary whole = test::run_graph_text("whole-run", head + "  - type: estimates\n");
  REQUIRE(packed.jobs.size() == 4);
  REQUIRE(whole.jobs.size() == 4);
  for (std::size_t k = 0; k < packed.jobs.size(); ++k) {
    INFO(packed.jobs[k].filter_label << ": " << packed.jobs[k].error);
    REQUIRE(packed.jobs[k].ok);
    REQUIRE(whole.jobs[k].ok);
    CHECK(packed.jobs[k].scores.n > 35000);  // the movement phase: 36,006 samples, 152 without ground truth
    CHECK(std::memcmp(&packed.jobs[k].scores, &whole.jobs[k].scores, sizeof(Scores)) == 0);
  }
  REQUIRE(packed.recordings.size() == 1);
  CHECK(std::memcmp(&packed.recordings[0].stats, &whole.recordings[0].stats, sizeof(RecordingStats)) == 0);
}
