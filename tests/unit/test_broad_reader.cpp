// BROAD readers on files written here: good ones read back exactly, bad ones give errors that name the
// file and the variable or line.
#include "support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/io/broad.hpp>

#include <catch2/catch.hpp>
#include <matio.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace attitude;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  static const fs::path d = test::temp_dir("broad-reader");
  return d;
}

void put(mat_t *m, const char *name, std::vector<double> data, std::size_t rows, std::size_t cols) {
  std::size_t dims[2] = {rows, cols};
  matvar_t *v = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data.data(), 0);
  REQUIRE(v);
  REQUIRE(Mat_VarWrite(m, v, MAT_COMPRESSION_NONE) == 0);
  Mat_VarFree(v);
}

// Writes a BROAD-like file of n samples; `skip` leaves one variable out, `bad_cols` gives imu_acc 2 columns.
std::string write_mat(const std::string &name, std::size_t n, const std::string &skip = "", bool bad_cols = false,
                      double rate = 100.0) {
  const std::string path = (temp_dir() / name).string();
  mat_t *m = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  REQUIRE(m);
  std::vector<double> g(3 * n), a(3 * n), mg(3 * n), q(4 * n), mv(n);
  for (std::size_t i = 0; i < n; ++i) {  // column-major N x 3
    g[i] = 0.01 * static_cast<double>(i);
    a[2 * n + i] = 9.81;
    mg[n + i] = 20;
    mg[2 * n + i] = -40;
    q[i] = 1;
    mv[i] = (i >= n / 2) ? 1 : 0;
  }
  q[3] = std::nan("");  // row 3 occluded
  if (skip != "imu_gyr") put(m, "imu_gyr", g, n, 3);
  if (skip != "imu_acc") put(m, "imu_acc", a, n, bad_cols ? 2 : 3);
  if (skip != "imu_mag") put(m, "imu_mag", mg, n, 3);
  if (skip != "opt_quat") put(m, "opt_quat", q, n, 4);
  if (skip != "movement") put(m, "movement", mv, n, 1);
  if (skip != "sampling_rate") put(m, "sampling_rate", {rate}, 1, 1);
  Mat_Close(m);
  return path;
}

}  // namespace

TEST_CASE("a BROAD .mat file reads into samples, truth and movement mask", "[broad][reader]") {
  const Recording r = read_broad_mat(write_mat("good.mat", 10));
  REQUIRE(r.size() == 10);
  CHECK(r.rate_hz == 100.0);
  CHECK(r.samples[7].t_ns == 70000000);
  CHECK(r.samples[7].gyro.x == Approx(0.07));
  CHECK(r.samples[2].accel.z == 9.81);
  CHECK(r.samples[4].mag.y == 20);
  CHECK(r.samples[4].valid == (ATT_S_GYRO | ATT_S_ACCEL | ATT_S_MAG));
  CHECK_FALSE(is_finite(r.truth[3]));
  CHECK(is_finite(r.truth[4]));
  CHECK(r.score_mask == std::vector<uint8_t>{0, 0, 0, 0, 0, 1, 1, 1, 1, 1});
  CHECK(r.info.at("license") == "CC-BY-4.0");
}

TEST_CASE("BROAD .mat errors name the file and the variable", "[broad][reader]") {
  for (const char *v : {"imu_gyr", "imu_acc", "imu_mag", "opt_quat", "movement", "sampling_rate"}) {
    const std::string p = write_mat(std::string("missing_") + v + ".mat", 10, v);
    INFO(v);
    CHECK_THROWS_WITH(read_broad_mat(p), Contains(p) && Contains(std::string("'") + v + "'") && Contains("missing"));
  }
  const std::string shape = write_mat("shape.mat", 10, "", true);
  CHECK_THROWS_WITH(read_broad_mat(shape), Contains("'imu_acc'") && Contains("shape 10x2, expected N x 3"));
  const std::string rate = write_mat("rate.mat", 10, "", false, std::nan(""));
  CHECK_THROWS_WITH(read_broad_mat(rate), Contains("'sampling_rate'") && Contains("expected a value in [1, 10000]"));
  const std::string zero = write_mat("zero.mat", 10, "", false, 0.0);
  CHECK_THROWS_WITH(read_broad_mat(zero), Contains("'sampling_rate'"));
}

TEST_CASE("a truncated or foreign .mat file is an error, not a crash", "[broad][reader]") {
  const std::string good = write_mat("whole.mat", 2000);
  const auto size = fs::file_size(good);
  const std::string cut = (temp_dir() / "cut.mat").string();
  fs::copy_file(good, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, size / 2);
  CHECK_THROWS_AS(read_broad_mat(cut), Error);
  const std::string text = (temp_dir() / "text.mat").string();
  std::ofstream(text) << "this is not a MATLAB file\n";
  CHECK_THROWS_WITH(read_broad_mat(text), Contains(text) && Contains("cannot open"));
  CHECK_THROWS_WITH(read_broad_mat((temp_dir() / "absent.mat").string()), Contains("absent.mat"));
}

TEST_CASE("BROAD CSV errors name the file and line", "[broad][reader]") {
  const fs::path d = temp_dir();
  const std::string header = "t,gx,gy,gz,ax,ay,az,mx,my,mz,qw,qx,qy,qz\n";
  const std::string row = "0,0,0,0,0,0,9.8,0,20,-40,1,0,0,0\n";
  auto write = [&](const std::string &name, const std::string &body, bool meta = true) {
    const std::string p = (d / (name + ".csv")).string();
    std::ofstream(p) << body;
    if (meta)
      std::ofstream((d / (name + ".meta.json")).string())
          << R"({"sampling_rate_hz": 100, "movement_intervals_samples_half_open": [[1, 3]]})";
    return p;
  };
  const Recording r = read_broad_csv(write("ok", header + row + "0.01" + row.substr(1) + "0.02" + row.substr(1)));
  CHECK(r.size() == 3);
  CHECK(r.score_mask == std::vector<uint8_t>{0, 1, 1});
  CHECK_THROWS_WITH(read_broad_csv(write("cols", header + row + "0,1,2\n")), Contains("cols.csv:3: 3 columns, expected 14"));
  CHECK_THROWS_WITH(read_broad_csv(write("text", header + row + "0,x,0,0,0,0,9.8,0,20,-40,1,0,0,0\n")),
                    Contains("text.csv:3: column 2: 'x' is not a number"));
  CHECK_THROWS_WITH(read_broad_csv(write("hdr", "t,gx\n" + row)), Contains("hdr.csv:1: header has 2 columns"));
  CHECK_THROWS_WITH(read_broad_csv(write("nometa", header + row + row, false)), Contains("nometa.meta.json: cannot read"));
  CHECK_THROWS_WITH(read_broad_csv(write("inf", header + row + "0.01,inf,0,0,0,0,9.8,0,20,-40,1,0,0,0\n" + row)),
                    Contains("inf.csv:3: column 'gx' is not finite"));
}

// Damaged values (docs/robustness.md, "Damaged values"): refused with the file, the variable or line, and
// what was expected.
TEST_CASE("BROAD: an integer class where measurements are expected is refused", "[broad][reader][damaged]") {
  const std::string path = (temp_dir() / "int8.mat").string();
  const std::size_t n = 4;
  mat_t *m = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  REQUIRE(m);
  std::vector<int8_t> g(3 * n, 7);
  std::size_t dims[2] = {n, 3};
  matvar_t *v = Mat_VarCreate("imu_gyr", MAT_C_INT8, MAT_T_INT8, 2, dims, g.data(), 0);
  REQUIRE(v);
  REQUIRE(Mat_VarWrite(m, v, MAT_COMPRESSION_NONE) == 0);
  Mat_VarFree(v);
  std::vector<double> a(3 * n, 1.0), q(4 * n, 0.0), mv(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) q[i] = 1;
  put(m, "imu_acc", a, n, 3);
  put(m, "imu_mag", a, n, 3);
  put(m, "opt_quat", q, n, 4);
  put(m, "movement", mv, n, 1);
  put(m, "sampling_rate", {100.0}, 1, 1);
  Mat_Close(m);
  CHECK_THROWS_WITH(
      read_broad_mat(path),
      Contains(path + ": variable 'imu_gyr': integer class int8, expected real values (double or single)"));
}

TEST_CASE("BROAD: ground truth far from unit norm is refused, missing truth is not", "[broad][reader][damaged]") {
  const fs::path d = temp_dir();
  const std::string header = "t,gx,gy,gz,ax,ay,az,mx,my,mz,qw,qx,qy,qz\n";
  auto csv = [&](const std::string &name, const std::string &q2) {
    const std::string p = (d / (name + ".csv")).string();
    std::ofstream(p) << header << "0,0,0,0,0,0,9.8,0,20,-40,1,0,0,0\n0.01,0,0,0,0,0,9.8,0,20,-40," << q2
                     << "\n0.02,0,0,0,0,0,9.8,0,20,-40,1,0,0,0\n";
    std::ofstream((d / (name + ".meta.json")).string())
        << R"({"sampling_rate_hz": 100, "movement_intervals_samples_half_open": [[0, 3]]})";
    return p;
  };
  CHECK_THROWS_WITH(
      read_broad_csv(csv("huge", "1e154,1e154,0,0")),
      Contains("huge.csv:3: ground-truth quaternion of norm inf, expected a unit quaternion (within 1 %)"));
  CHECK_THROWS_WITH(read_broad_csv(csv("double", "2,0,0,0")),
                    Contains("double.csv:3: ground-truth quaternion of norm 2,"));
  CHECK_THROWS_WITH(read_broad_csv(csv("small", "0.3,0,0,0")),
                    Contains("small.csv:3: ground-truth quaternion of norm 0.3,"));
  // Within 1 %: normalised. NaN or all zeros: no ground truth at that sample.
  const Recording ok = read_broad_csv(csv("near", "0,1.005,0,0"));
  CHECK(ok.truth[1].x() == 1.0);
  CHECK(ok.truth[1].norm() == 1.0);
  CHECK_FALSE(is_finite(read_broad_csv(csv("nan", "nan,nan,nan,nan")).truth[1]));
  CHECK_FALSE(is_finite(read_broad_csv(csv("zero", "0,0,0,0")).truth[1]));
  // The .mat reader applies the same rule.
  const std::string path = (temp_dir() / "norm.mat").string();
  mat_t *m = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  REQUIRE(m);
  const std::size_t n = 4;
  std::vector<double> a(3 * n, 1.0), q(4 * n, 0.0), mv(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) q[i] = 1;
  q[2] = 1e154;  // row 3's w
  put(m, "imu_gyr", a, n, 3);
  put(m, "imu_acc", a, n, 3);
  put(m, "imu_mag", a, n, 3);
  put(m, "opt_quat", q, n, 4);
  put(m, "movement", mv, n, 1);
  put(m, "sampling_rate", {100.0}, 1, 1);
  Mat_Close(m);
  CHECK_THROWS_WITH(read_broad_mat(path),
                    Contains(path + ": variable 'opt_quat': row 3: ground-truth quaternion of norm 1e+154"));
}

TEST_CASE("BROAD: implausible sampling rates are refused", "[broad][reader][damaged]") {
  for (const auto &[rate, text] : {std::pair{1e-6, "1e-06"}, std::pair{0.5, "0.5"}, std::pair{1e6, "1e+06"}}) {
    const std::string p = write_mat("rate-" + std::string(text) + ".mat", 10, "", false, rate);
    CHECK_THROWS_WITH(read_broad_mat(p), Contains(std::string("'sampling_rate': sampling rate ") + text +
                                                  " Hz, expected a value in [1, 10000]"));
  }
  CHECK(read_broad_mat(write_mat("rate-1.mat", 10, "", false, 1.0)).rate_hz == 1.0);
  CHECK(read_broad_mat(write_mat("rate-10k.mat", 10, "", false, 1e4)).rate_hz == 1e4);
}

TEST_CASE("BROAD CSV: times that contradict the declared rate are refused", "[broad][reader][damaged]") {
  const fs::path d = temp_dir();
  const std::string header = "t,gx,gy,gz,ax,ay,az,mx,my,mz,qw,qx,qy,qz\n", rest = ",0,0,0,0,0,9.8,0,20,-40,1,0,0,0\n";
  auto csv = [&](const std::string &name, const std::vector<std::string> &times) {
    const std::string p = (d / (name + ".csv")).string();
    std::ofstream f(p);
    f << header;
    for (const auto &t : times) f << t << rest;
    std::ofstream((d / (name + ".meta.json")).string())
        << R"({"sampling_rate_hz": 100, "movement_intervals_samples_half_open": [[0, 1]]})";
    return p;
  };
  // At 50 Hz where 100 Hz is declared: line 3 is at 0.02 s, sample 1 at 0.01 s.
  CHECK_THROWS_WITH(read_broad_csv(csv("half", {"0", "0.02", "0.04"})),
                    Contains("half.csv:3: column 't' is 0.02 s, but sample 1 at the declared 100 Hz is at 0.01 s "
                             "(the times contradict sampling_rate_hz)"));
  CHECK_THROWS_WITH(read_broad_csv(csv("back", {"5", "5.01", "4"})), Contains("back.csv:4: column 't' is 4 s"));
  CHECK_THROWS_WITH(read_broad_csv(csv("nan", {"0", "nan", "0.02"})), Contains("nan.csv:3: column 't' is nan s"));
  // An offset start and a jitter under a quarter of a period are accepted; the times still come from the rate.
  const Recording r = read_broad_csv(csv("jitter", {"12.5", "12.512", "12.5195"}));
  CHECK(r.samples[2].t_ns == 20000000);
}
