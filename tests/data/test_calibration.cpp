// Sensor calibration on the benchmark's real calibration recordings (shared datasets, tyrex/): the fitted
// parameters against the values the benchmark's README publishes.
#include "support.hpp"

#include <attitude/io/text_reader.hpp>
#include <attitude/sensors/calibration.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <map>

using namespace attitude;
using namespace attitude::test;

namespace {

// t x y z from a recording's text file (Android gyroscope.txt and magnetometer.txt have 3 more columns,
// the OS's bias estimate: dropped). iOS times are seconds since boot; the calibration uses only time
// differences, so the BootTime offset of description.txt does not matter here.
Vec3Stream read_xyz(const std::string &relative, const std::string &name) {
  TextTableOptions o;
  o.delimiter = ' ';
  o.min_cols = 4;
  o.max_cols = 7;
  const TextTable t = read_text_table(dataset_file("tyrex/" + relative), o);
  Vec3Stream s;
  s.name = name;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    s.t.push_back(t.at(r, 0));
    s.v.emplace_back(t.at(r, 1), t.at(r, 2), t.at(r, 3));
  }
  return s;
}

struct Set {
  std::string folder;  // android / ios
  std::string name;    // Nexus5_d1 ...
};

Vec3Stream stream(const Set &s, const char *kind, const char *file) {
  return read_xyz(s.folder + "/calib_" + kind + "_" + s.name + "/" + file, s.name + " " + file);
}

// The README prints each expected value with a fixed number of decimals. A component matches when it is
// within 1e-3 relative, or, for components so small that 1e-3 relative is below the print's own rounding,
// within half a unit of the last printed digit (e.g. gyro b_y = 0.000107: 1e-3 relative is 1.1e-7, the
// rounding of 6 decimals is 5e-7).
double tolerance(double expected, int decimals) {
  return std::max(1e-3 * std::abs(expected), 0.5 * std::pow(10.0, -decimals));
}

void check_vec(const char *what, const Vec3 &got, const Vec3 &expected, int decimals) {
  for (int i = 0; i < 3; ++i) {
    INFO(what << "[" << i << "] = " << got(i) << ", expected " << expected(i) << " (" << decimals
              << " decimals), tolerance " << tolerance(expected(i), decimals));
    CHECK(std::abs(got(i) - expected(i)) <= tolerance(expected(i), decimals));
  }
}

void report(const char *line) { std::printf("  %s\n", line); }

}  // namespace

// The benchmark's README: "Expected values" of the Calibration bullet.
TEST_CASE("calibration: magnetometer ellipsoid fit reproduces the benchmark's published values",
          "[calibration][tyrex][magnetometer]") {
  const std::map<std::string, std::pair<Set, Vec3>> expected = {
      {"Nexus5_d1", {{"android", "Nexus5_d1"}, Vec3(58.075, -73.494, 411.611)}},
      {"Nexus5_d2", {{"android", "Nexus5_d2"}, Vec3(61.466, -52.734, 409.075)}},
      {"iPhone5_d3", {{"ios", "iPhone5_d3"}, Vec3(103.624, 289.594, 60.395)}},
  };
  // The phones' magnetometer noise (benchmark loadNoises, uT): a correct calibration leaves the noise's
  // radial part, std between the smallest and largest axis value; model error or field gradients add.
  const std::map<std::string, double> max_noise = {{"Nexus5_d1", 0.687}, {"Nexus5_d2", 0.687}, {"iPhone5_d3", 0.8}};
  for (const auto &[name, e] : expected) {
    INFO(name);
    const MagCalibration r = calibrate_magnetometer(stream(e.first, "mag", "magnetometer.txt"));
    check_vec("b", r.calibration.b, e.second, 3);
    CHECK(r.octants == 8);
    CHECK(r.rms_norm_error < 1.25 * max_noise.at(name));
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "%s mag: b = [%.4f, %.4f, %.4f] (expected [%.3f, %.3f, %.3f]); %zu samples, rms norm error %.3f uT, "
                  "max %.3f uT, coverage %.3f, %d octants, scale %.5f, radii [%.2f, %.2f, %.2f], fit rcond %.2g",
                  name.c_str(), r.calibration.b.x(), r.calibration.b.y(), r.calibration.b.z(), e.second.x(),
                  e.second.y(), e.second.z(), r.samples, r.rms_norm_error, r.max_norm_error, r.coverage, r.octants,
                  r.scale, r.radii.x(), r.radii.y(), r.radii.z(), r.fit_rcond);
    report(buf);
    if (name == "Nexus5_d1") {
      Mat3 M;
      M << 0.99528, 0.02634, -0.02542, 0.02634, 0.96889, 0.01209, -0.02542, 0.01209, 1.01955;
      for (int i = 0; i < 3; ++i) check_vec("M row", r.calibration.M.row(i).transpose(), M.row(i).transpose(), 5);
      for (int i = 0; i < 3; ++i) {
        std::snprintf(buf, sizeof buf, "%s mag: M row %d = [%.6f, %.6f, %.6f] (expected [%.5f, %.5f, %.5f])",
                      name.c_str(), i, r.calibration.M(i, 0), r.calibration.M(i, 1), r.calibration.M(i, 2), M(i, 0),
                      M(i, 1), M(i, 2));
        report(buf);
      }
    }
  }
}

TEST_CASE("calibration: accelerometer Frosio fit reproduces the benchmark's published bias",
          "[calibration][tyrex][accelerometer]") {
  const Set set{"android", "Nexus5_d1"};
  const Vec3Stream raw = stream(set, "acc", "accelerometer.txt");
  const AccCalibration r = calibrate_accelerometer(raw);
  check_vec("b", r.calibration.b, Vec3(0.04655, 0.14128, -0.16117), 5);
  CHECK(r.converged);
  CHECK(r.segments.size() >= 9);
  CHECK((r.calibration.M - r.calibration.M.transpose()).norm() == 0.0);
  // The fit minimises (1) over a set that includes the identity: the calibrated static means are no farther
  // from g, in that cost, than the raw ones.
  const double g = AccCalibrationOptions().gravity;
  double cost_fit = 0, cost_raw = 0;
  for (const Vec3 &v : r.segment_means) {
    cost_fit += std::pow(r.calibration.apply(v).squaredNorm() - g * g, 2);
    cost_raw += std::pow(v.squaredNorm() - g * g, 2);
  }
  CHECK(cost_fit <= cost_raw);
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "Nexus5_d1 acc: b = [%.6f, %.6f, %.6f] (expected [0.04655, 0.14128, -0.16117]); %zu static segments, "
                "rms residual %.4f m/s^2 (max %.4f), %d LM iterations, rcond %.2g; M diag [%.5f, %.5f, %.5f], off "
                "[%.5f, %.5f, %.5f]",
                r.calibration.b.x(), r.calibration.b.y(), r.calibration.b.z(), r.segments.size(), r.rms_residual,
                r.max_residual, r.iterations, r.rcond, r.calibration.M(0, 0), r.calibration.M(1, 1),
                r.calibration.M(2, 2), r.calibration.M(0, 1), r.calibration.M(0, 2), r.calibration.M(1, 2));
  report(buf);

  // The benchmark's own starting point (Kumar's M = 5, off-diagonals 0.5, b = 0.5, on m/s^2 data, i.e.
  // M = 5 g in our units) reaches the same minimum: both stop once a step is below 1e-9 of |p|, and the
  // iteration converges at least linearly, so they agree to well within 1e-6.
  AccCalibrationOptions o;
  SensorCalibration init;
  init.M << 5, 0.5, 0.5, 0.5, 5, 0.5, 0.5, 0.5, 5;
  init.M *= o.gravity;
  init.b = Vec3::Constant(0.5);
  o.initial = init;
  const AccCalibration r2 = calibrate_accelerometer(raw, o);
  CHECK((r2.calibration.b - r.calibration.b).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((r2.calibration.M - r.calibration.M).cwiseAbs().maxCoeff() < 1e-6);

  // The other two sets have no published accelerometer values: report them.
  for (const Set &s : {Set{"android", "Nexus5_d2"}, Set{"ios", "iPhone5_d3"}}) {
    Vec3Stream a = stream(s, "acc", "accelerometer.txt");
    if (s.folder == "ios")
      for (Vec3 &v : a.v) v *= -9.80665;  // iOS: g with the opposite sign (README)
    const AccCalibration ra = calibrate_accelerometer(a);
    CHECK(ra.converged);
    std::snprintf(buf, sizeof buf, "%s acc: b = [%.6f, %.6f, %.6f]; %zu static segments, rms residual %.4f m/s^2",
                  s.name.c_str(), ra.calibration.b.x(), ra.calibration.b.y(), ra.calibration.b.z(),
                  ra.segments.size(), ra.rms_residual);
    report(buf);
  }
}

TEST_CASE("calibration: gyroscope static bias reproduces the benchmark's published values",
          "[calibration][tyrex][gyroscope]") {
  const std::map<std::string, std::pair<Set, Vec3>> expected = {
      {"Nexus5_d1", {{"android", "Nexus5_d1"}, Vec3(0.011635, 0.000107, 0.074814)}},
      {"Nexus5_d2", {{"android", "Nexus5_d2"}, Vec3(0.015423, -0.005332, 0.07014)}},
      {"iPhone5_d3", {{"ios", "iPhone5_d3"}, Vec3(0.103838, -0.021444, 0.019351)}},
  };
  for (const auto &[name, e] : expected) {
    INFO(name);
    const GyroCalibration r = calibrate_gyroscope(stream(e.first, "gyr", "gyroscope.txt"));
    // Printed decimals: 6, except Nexus5_d2's z (0.07014, 5 decimals): the 1e-3 relative bound applies to
    // every component but Nexus5_d1's y (0.000107), where the half-unit of 6 decimals does.
    check_vec("b", r.calibration.b, e.second, 6);
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "%s gyro: b = [%.7f, %.7f, %.7f] (expected [%.6f, %.6f, %.6f]); %zu segment(s), %zu static samples "
                  "(%.2f s), std [%.5f, %.5f, %.5f] rad/s",
                  name.c_str(), r.calibration.b.x(), r.calibration.b.y(), r.calibration.b.z(), e.second.x(),
                  e.second.y(), e.second.z(), r.segments.size(), r.static_samples, r.static_duration_s, r.stddev.x(),
                  r.stddev.y(), r.stddev.z());
    report(buf);
  }
}

// The three fits as one calibration set, written and read back.
TEST_CASE("calibration: the Nexus5_d1 calibration set round-trips through a YAML file", "[calibration][tyrex][yaml]") {
  const Set s{"android", "Nexus5_d1"};
  CalibrationSet set;
  set.name = s.name;
  set.magnetometer = calibrate_magnetometer(stream(s, "mag", "magnetometer.txt")).calibration;
  set.accelerometer = calibrate_accelerometer(stream(s, "acc", "accelerometer.txt")).calibration;
  set.gyroscope = calibrate_gyroscope(stream(s, "gyr", "gyroscope.txt")).calibration;
  const std::string path = std::string(ATTITUDE_BINARY_DIR) + "/calibration_Nexus5_d1.yaml";
  write_calibration_set(path, set);
  const CalibrationSet back = read_calibration_set(path);
  CHECK(back.name == "Nexus5_d1");
  CHECK(back.magnetometer.M == set.magnetometer.M);
  CHECK(back.magnetometer.b == set.magnetometer.b);
  CHECK(back.accelerometer.M == set.accelerometer.M);
  CHECK(back.accelerometer.b == set.accelerometer.b);
  CHECK(back.gyroscope.b == set.gyroscope.b);
  std::remove(path.c_str());
}
