// The World Magnetic Model against the official test values published with WMM2015, WMM2020 and WMM2025
// (../shared/datasets/wmm), and the smartphone benchmark's reference vectors (docs/benchmark-protocol.md 3.2).
#include "support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/sensors/earth_reference.hpp>
#include <attitude/sensors/wmm.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

using namespace attitude;
using Catch::Matchers::Contains;

namespace {

std::string wmm_dir() { return test::dataset_file("wmm"); }

// One published value as text: its value and half a unit of its last printed digit (its precision).
struct Published {
  double value;
  double half_ulp;
};
Published published(const std::string &s) {
  const std::size_t dot = s.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(s.size() - dot - 1);
  return {std::stod(s), 0.5 * std::pow(10.0, -decimals)};
}

// The columns of each file, by the names of GeomagneticField (the files order them differently; see the
// '# Field n:' comments of WMM2020_test_values.txt and the header of WMM2015_test_values.csv).
enum Col { kX, kY, kZ, kH, kF, kI, kD, kXd, kYd, kZd, kHd, kFd, kId, kDd, kCount };
const char *kNames[kCount] = {"X", "Y", "Z", "H", "F", "I", "D", "Xdot", "Ydot", "Zdot", "Hdot", "Fdot", "Idot", "Ddot"};

double value_of(const GeomagneticField &f, int c) {
  const double v[kCount] = {f.x,    f.y,    f.z,    f.h,    f.f,    f.inclination_deg,     f.declination_deg,
                            f.xdot, f.ydot, f.zdot, f.hdot, f.fdot, f.inclination_dot_deg, f.declination_dot_deg};
  return v[c];
}

struct Result {
  std::size_t points = 0;
  double worst_ratio = 0;  // worst |error| / half_ulp over every value
  double worst_abs[kCount] = {};
};

// Checks every point of `file`: date, height (km), latitude, longitude, then the columns listed in `cols`
// (file column index of each of X..Ddot).
Result check_file(const std::string &cof, const std::string &file, const int (&cols)[kCount]) {
  const WmmModel m = read_wmm_cof(wmm_dir() + "/" + cof);
  const std::string text = read_file(wmm_dir() + "/" + file);
  std::istringstream in(text);
  std::string line;
  std::size_t lineno = 0;
  Result r;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ';', ' ');
    std::istringstream ls(line);
    std::vector<std::string> tok;
    for (std::string w; ls >> w;) tok.push_back(w);
    if (tok.empty() || !(std::isdigit(static_cast<unsigned char>(tok[0][0])))) continue;  // the CSV header
    REQUIRE(tok.size() > static_cast<std::size_t>(*std::max_element(std::begin(cols), std::end(cols))));
    const double t = std::stod(tok[0]), h_m = std::stod(tok[1]) * 1000.0;
    const GeodeticPoint p{std::stod(tok[2]), std::stod(tok[3]), h_m};
    const GeomagneticField f = wmm_field(m, p, t);
    ++r.points;
    for (int c = 0; c < kCount; ++c) {
      const Published want = published(tok[static_cast<std::size_t>(cols[c])]);
      double err = std::fabs(value_of(f, c) - want.value);
      if (c == kD) err = std::min(err, std::fabs(err - 360.0));
      INFO(file << ":" << lineno << " " << kNames[c] << ": computed " << value_of(f, c) << ", published "
                << tok[static_cast<std::size_t>(cols[c])]);
      // Published values are rounded: the exact value lies within half a unit of the last digit
      // (the 1e-9 covers the binary representation of the decimal text).
      CHECK(err <= want.half_ulp * (1.0 + 1e-9));
      r.worst_ratio = std::max(r.worst_ratio, err / want.half_ulp);
      r.worst_abs[c] = std::max(r.worst_abs[c], err);
    }
  }
  return r;
}

}  // namespace

// WMM2015_test_values.csv: Date;Height;Lat;Lon;X;Y;Z;H;F;I;D;GV;Xdot;Ydot;Zdot;Hdot;Fdot;Idot;Ddot
// WMM2020_test_values.txt: Date Height Lat Lon D I H X Y Z F Ddot Idot Hdot Xdot Ydot Zdot Fdot
// WMM2025_test_values.txt: Date Height Lat Lon X Y Z H F I D GV Xdot Ydot Zdot Hdot Fdot Idot Ddot
TEST_CASE("WMM reproduces every official test value of WMM2015, WMM2020 and WMM2025 to its published precision",
          "[wmm]") {
  const int c2015[kCount] = {4, 5, 6, 7, 8, 9, 10, 12, 13, 14, 15, 16, 17, 18};
  const int c2020[kCount] = {7, 8, 9, 6, 10, 5, 4, 14, 15, 16, 13, 17, 12, 11};
  const int c2025[kCount] = {4, 5, 6, 7, 8, 9, 10, 12, 13, 14, 15, 16, 17, 18};
  const Result a = check_file("WMM2015.COF", "WMM2015_test_values.csv", c2015);
  const Result b = check_file("WMM2020.COF", "WMM2020_test_values.txt", c2020);
  const Result c = check_file("WMM2025.COF", "WMM2025_test_values.txt", c2025);
  CHECK(a.points == 12);
  CHECK(b.points == 100);
  CHECK(c.points == 12);
  for (const Result *r : {&a, &b, &c}) {
    std::ostringstream s;
    s << r->points << " points, worst error / half-ulp " << r->worst_ratio << "; worst |error|:";
    for (int k = 0; k < kCount; ++k) s << " " << kNames[k] << " " << r->worst_abs[k];
    INFO(s.str());
    CHECK(r->worst_ratio <= 1.0 + 1e-9);
  }
}

// The benchmark's reference (docs/benchmark-protocol.md 3.2 and the wmm README), published to 0.01 nT and
// 0.001 deg: X = 22774.81, Y = 586.47, Z = 41173.01, F = 47055.85 nT, I = 61.043, D = +1.475 deg, with
// WMM2015 at Grenoble 45.187778 N, 5.726945 E, 200 m on 2016-05-31 (as t = 2016 + 151/365).
TEST_CASE("WMM2015 gives the benchmark's Grenoble field", "[wmm]") {
  const WmmModel m = read_wmm_cof(wmm_dir() + "/WMM2015.COF");
  const GeomagneticField f = wmm_field(m, tyrex_location(), tyrex_decimal_year());
  CHECK(f.x == Approx(22774.81).margin(0.005));
  CHECK(f.y == Approx(586.47).margin(0.005));
  CHECK(f.z == Approx(41173.01).margin(0.005));
  CHECK(f.f == Approx(47055.85).margin(0.005));
  CHECK(f.inclination_deg == Approx(61.043).margin(0.0005));
  CHECK(f.declination_deg == Approx(1.475).margin(0.0005));
  // MATLAB's decyear(2016, 5, 31) is 2016 + 151/366, 0.00113 yr earlier: each component moves by its
  // secular variation times that, plus the 0.005 of rounding.
  const double dt = 151.0 / 365.0 - 151.0 / 366.0;
  const GeomagneticField g = wmm_field(m, tyrex_location(), decimal_year(2016, 5, 31));
  CHECK(std::fabs(g.x - 22774.81) <= std::fabs(f.xdot) * dt + 0.005);
  CHECK(std::fabs(g.y - 586.47) <= std::fabs(f.ydot) * dt + 0.005);
  CHECK(std::fabs(g.z - 41173.01) <= std::fabs(f.zdot) * dt + 0.005);
  CHECK(std::fabs(g.x - f.x) > 0.01);  // ... and it is a different date: the published values pin t
}

TEST_CASE("WMM: the official folder's model is picked by date, a date outside every model names them", "[wmm]") {
  CHECK(select_wmm_model(wmm_dir(), 2016.41).name == "WMM-2015");
  CHECK(select_wmm_model(wmm_dir(), 2020.0).name == "WMM-2020");  // the end of WMM2015, the start of WMM2020
  CHECK(select_wmm_model(wmm_dir(), 2024.99).name == "WMM-2020");
  CHECK(select_wmm_model(wmm_dir(), 2027.5).name == "WMM-2025");
  CHECK_THROWS_WITH(select_wmm_model(wmm_dir(), 2031.0), Contains("no WMM model valid at 2031") && Contains("WMM-2015 2015-2020") &&
                                                            Contains("WMM-2025 2025-2030"));
  const WmmModel m = read_wmm_cof(wmm_dir() + "/WMM2015.COF");
  CHECK(m.epoch == 2015.0);
  CHECK(m.max_degree == 12);
  CHECK(m.release_date == "12/15/2014");
  CHECK_THROWS_WITH(wmm_field(m, tyrex_location(), 2021.0),
                    Contains("WMM2015.COF:1: date 2021 outside the validity of WMM-2015 (2015 to 2020)"));
}

// docs/benchmark-protocol.md 3.2: MagRef (magnetic frame) = [0, 22.78236, -41.17301] uT, |m| = 47.0559 uT; the true
// ENU field [0.58647, 22.77481, -41.17301] uT; declination +1.475 deg (delta_ENU = -1.4751 deg); AccRef =
// [0, 0, 9.805753] m/s^2.
TEST_CASE("the benchmark's reference vectors: m_ref = (0, 22.78236, -41.17301) uT, D = 1.4751 deg, g = 9.805753",
          "[wmm][gravity]") {
  const EarthReference r = tyrex_reference(wmm_dir());
  CHECK(r.model == "WMM-2015");
  CHECK(r.mag_ref_uT.x() == 0.0);
  CHECK(r.mag_ref_uT.y() == Approx(22.78236).margin(5e-6));
  CHECK(r.mag_ref_uT.z() == Approx(-41.17301).margin(5e-6));
  CHECK(r.mag_ref_uT.norm() == Approx(47.0559).margin(5e-5));
  CHECK(r.mag_true_enu_uT.x() == Approx(0.58647).margin(5e-6));
  CHECK(r.mag_true_enu_uT.y() == Approx(22.77481).margin(5e-6));
  CHECK(r.mag_true_enu_uT.z() == Approx(-41.17301).margin(5e-6));
  CHECK(r.declination_rad * test::kDeg == Approx(1.4751).margin(5e-5));
  CHECK(r.acc_ref.x() == 0.0);
  CHECK(r.acc_ref.y() == 0.0);
  CHECK(r.acc_ref.z() == Approx(9.805753).margin(5e-7));
  // q_true = q_z(-1.4751 deg) (x) q_mag: the magnetic-frame reference lands on the true-frame field.
  CHECK((to_true_north(Quat::Identity(), r.declination_rad) * r.mag_ref_uT - r.mag_true_enu_uT).norm() < 1e-12);
}
