// Every calibration set of the development set (Nexus 5 d1-d4, iPhone 4S d2-d4, iPhone 5 d3-d4) against the
// reference pipeline's parameters (tyrex-dev/reference_calibration.txt, printed to the digits shown). Among
// them N5d4, whose accelerometer recording steps back 0.9 s in time (read in file order, as the reference
// does). Without the development set, the sets of the six unpacked recordings.
#include "support.hpp"

#include <attitude/io/text_reader.hpp>
#include <attitude/sensors/calibration.hpp>
#include <attitude/sensors/earth_reference.hpp>
#include <attitude/smartphone/pipeline.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <regex>
#include <sstream>

using namespace attitude;

namespace {

struct RefSet {
  Vec3 mag_b, acc_b, gyr_b;
  Mat3 mag_M, acc_M;
};

// "[a, b, c]" -> values; "[[..], [..], [..]]" -> 9 values, row by row.
std::vector<double> numbers(const std::string &s) {
  std::vector<double> v;
  static const std::regex num(R"([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), num); it != std::sregex_iterator(); ++it)
    v.push_back(std::stod(it->str()));
  return v;
}

std::map<std::string, RefSet> reference_calibration(const std::string &path) {
  std::map<std::string, RefSet> out;
  std::istringstream in(read_file(path));
  std::string line, current;
  static const std::regex field(R"((mag_bias|mag_M|acc_bias|acc_M|gyr_bias)=(\[\[[^=]*\]\]|\[[^\]]*\]))");
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] != ' ') current = line.substr(0, line.find(':'));
    for (auto it = std::sregex_iterator(line.begin(), line.end(), field); it != std::sregex_iterator(); ++it) {
      const std::string key = (*it)[1];
      const std::vector<double> v = numbers((*it)[2]);
      RefSet &r = out[current];
      if (key == "mag_bias") r.mag_b = Vec3(v.at(0), v.at(1), v.at(2));
      else if (key == "acc_bias") r.acc_b = Vec3(v.at(0), v.at(1), v.at(2));
      else if (key == "gyr_bias") r.gyr_b = Vec3(v.at(0), v.at(1), v.at(2));
      else (key == "mag_M" ? r.mag_M : r.acc_M) = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v.data());
    }
  }
  return out;
}

}  // namespace

TEST_CASE("every calibration set matches the reference pipeline's parameters", "[calibration][tyrex]") {
  const std::string dev = test::tyrex_dev();
  if (dev.empty()) {
    WARN("the development set is not unpacked (tools/dev-datasets.sh): nothing to compare");
    return;
  }
  const auto ref = reference_calibration(test::dataset_file("tyrex-dev/reference_calibration.txt"));
  REQUIRE(ref.size() == 9);  // N5d1-d4, i4d2-d4, i5d3-d4
  TyrexOptions o;
  o.root = dev;
  std::vector<std::string> notices;
  const auto entries = tyrex_selection(o, notices);
  const EarthReference earth = tyrex_reference(test::dataset_file("wmm"));
  TyrexCalibrationCache cache;
  std::map<std::string, bool> seen;
  std::ostringstream table;
  for (const ManifestEntry &e : entries) {
    if (seen[e.calib_set]) continue;
    seen[e.calib_set] = true;
    INFO(e.calib_set);
    const auto it = ref.find(e.calib_set);
    REQUIRE(it != ref.end());
    const RefSet &r = it->second;
    std::vector<std::string> warnings;
    const auto set = cache.get(read_tyrex_trial(dev, e), earth.mag_ref_uT.norm(), earth.gravity, &warnings);
    const SensorCalibration &m = set->magnetometer, &a = set->accelerometer, &g = set->gyroscope;
    const double dmb = (m.b - r.mag_b).cwiseAbs().maxCoeff(), dmM = (m.M - r.mag_M).cwiseAbs().maxCoeff();
    const double dab = (a.b - r.acc_b).cwiseAbs().maxCoeff(), daM = (a.M - r.acc_M).cwiseAbs().maxCoeff();
    const double dgb = (g.b - r.gyr_b).cwiseAbs().maxCoeff();
    char buf[200];
    std::snprintf(buf, sizeof buf, "%-5s mag b %.2e M %.2e  acc b %.2e M %.2e  gyr b %.2e  (%zu warnings)\n",
                  e.calib_set.c_str(), dmb, dmM, dab, daM, dgb, warnings.size());
    table << buf;
    // The reference prints 3 decimals for the magnetometer bias (uT), 5 for the matrices and the accelerometer
    // bias, 6 for the gyroscope bias: each value within half a unit of its last digit, plus 1e-9 for the
    // decimal conversion.
    CHECK(dmb <= 0.5e-3 + 1e-9);
    CHECK(dmM <= 0.5e-5 + 1e-9);
    CHECK(dab <= 0.5e-5 + 1e-9);
    CHECK(daM <= 0.5e-5 + 1e-9);
    CHECK(dgb <= 0.5e-6 + 1e-9);
    if (e.calib_set == "N5d4") {
      // The backward step is reported, naming the file and its line.
      bool named = false;
      for (const auto &w : warnings) named = named || w.find("calib_acc_Nexus5_d4/accelerometer.txt:17998") != std::string::npos;
      CHECK(named);
    }
  }
  INFO(table.str());
  CHECK(seen.size() == ref.size());
  SUCCEED(table.str());
}
