// World Magnetic Model machinery on synthetic coefficient files (closed-form dipole fields), the
// coefficient-file errors, normal gravity against hand values, and the declination conventions of the
// reference context. The official WMM files and test values are used in tests/data/test_wmm.cpp.
#include "support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/sensors/earth_reference.hpp>
#include <attitude/sensors/gravity.hpp>
#include <attitude/sensors/wmm.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>

using namespace attitude;
using Catch::Matchers::Contains;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;

// A degree-1 model: axial dipole g10 = -30000 nT (+10 nT/yr) and an equatorial term h11 = 5000 nT.
const char *kDipole =
    "    2020.0            TEST-DIPOLE     01/01/2020\n"
    "  1  0  -30000.0       0.0       10.0        0.0\n"
    "  1  1       0.0    5000.0        0.0        0.0\n"
    "999999999999999999999999999999999999999999999999\n"
    "999999999999999999999999999999999999999999999999\n";

// For degree 1, V = a (a/r)^2 [g10 sin(phi') + (g11 cos(lambda) + h11 sin(lambda)) cos(phi')], so with
// B = -grad V, in the geocentric north/east/down frame:
//   X' = -(a/r)^3 [g10 cos(phi') - (g11 cos(lambda) + h11 sin(lambda)) sin(phi')]
//   Y' =  (a/r)^3 (g11 sin(lambda) - h11 cos(lambda))
//   Z' = -2 (a/r)^3 [g10 sin(phi') + (g11 cos(lambda) + h11 sin(lambda)) cos(phi')]
// (no Legendre recursion involved), and the geodetic components are X', Z' rotated by phi' - phi.
struct Dipole {
  double g10, g11, h11;
};
GeomagneticField dipole_field(const Dipole &d, double lat_deg, double lon_deg, double h_m) {
  const double a = 6378.137, f = 1.0 / 298.257223563, e2 = f * (2 - f), ref = 6371.2;
  const double phi = lat_deg * kRad, lam = lon_deg * kRad, h = h_m / 1000.0;
  const double rc = a / std::sqrt(1 - e2 * std::sin(phi) * std::sin(phi));
  const double p = (rc + h) * std::cos(phi), z = (rc * (1 - e2) + h) * std::sin(phi);
  const double r = std::hypot(p, z), phic = std::atan2(z, p);
  const double k = std::pow(ref / r, 3);
  const double c = d.g11 * std::cos(lam) + d.h11 * std::sin(lam);
  const double xs = -k * (d.g10 * std::cos(phic) - c * std::sin(phic));
  const double ys = k * (d.g11 * std::sin(lam) - d.h11 * std::cos(lam));
  const double zs = -2 * k * (d.g10 * std::sin(phic) + c * std::cos(phic));
  const double psi = phic - phi;
  GeomagneticField out;
  out.x = xs * std::cos(psi) - zs * std::sin(psi);
  out.y = ys;
  out.z = xs * std::sin(psi) + zs * std::cos(psi);
  return out;
}

// Same attitude (q or -q) to rounding: |<a, b>| = 1 within 1e-14 (QAD's acos cannot resolve below ~1e-6 deg).
bool same_attitude(const Quat &a, const Quat &b) { return std::fabs(std::fabs(a.normalized().dot(b.normalized())) - 1.0) < 1e-14; }

void write(const std::string &path, const std::string &text) {
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace

TEST_CASE("WMM: a dipole coefficient file gives the closed-form dipole field", "[wmm]") {
  const WmmModel m = parse_wmm_cof(kDipole, "dipole.cof");
  CHECK(m.name == "TEST-DIPOLE");
  CHECK(m.release_date == "01/01/2020");
  CHECK(m.epoch == 2020.0);
  CHECK(m.max_degree == 1);
  CHECK(m.valid_from() == 2020.0);
  CHECK(m.valid_until() == 2025.0);

  // Equator, Greenwich meridian, on the ellipsoid: phi' = phi = 0, r = 6378.137 km, so
  // X = 30000 k, Y = -5000 k, Z = 0 with k = (6371.2 / 6378.137)^3.
  const double k_eq = std::pow(6371.2 / 6378.137, 3);
  const GeomagneticField e = wmm_field(m, {0.0, 0.0, 0.0}, 2020.0);
  CHECK(e.x == Approx(30000 * k_eq).margin(1e-8));
  CHECK(e.y == Approx(-5000 * k_eq).margin(1e-8));
  CHECK(e.z == Approx(0.0).margin(1e-8));
  CHECK(e.h == Approx(std::hypot(30000, 5000) * k_eq).margin(1e-8));
  CHECK(e.declination_deg == Approx(std::atan2(-5000.0, 30000.0) / kRad).margin(1e-10));
  CHECK(e.inclination_deg == Approx(0.0).margin(1e-10));
  // 90 deg east: the h11 term now acts on Z: X = 30000 k, Y = 0, Z = -2 h11 k = -10000 k.
  const GeomagneticField e90 = wmm_field(m, {0.0, 90.0, 0.0}, 2020.0);
  CHECK(e90.x == Approx(30000 * k_eq).margin(1e-8));
  CHECK(e90.y == Approx(0.0).margin(1e-8));
  CHECK(e90.z == Approx(-10000 * k_eq).margin(1e-8));

  // North pole: r = b = a (1 - f); X = 0 and Y = -h11 k on the meridian of longitude 0, Z = 60000 k. The
  // computation must stay finite there (it never divides by cos(phi')).
  const double k_pole = std::pow(6371.2 / (6378.137 * (1 - 1 / 298.257223563)), 3);
  const GeomagneticField p = wmm_field(m, {90.0, 0.0, 0.0}, 2020.0);
  CHECK(p.x == Approx(0.0).margin(1e-8));
  CHECK(p.y == Approx(-5000 * k_pole).margin(1e-7));
  CHECK(p.z == Approx(60000 * k_pole).margin(1e-7));

  // Mid-latitudes and height: the geodetic -> geocentric conversion and the rotation back.
  for (const auto &pt : {std::array<double, 3>{45.0, 30.0, 0.0}, std::array<double, 3>{-33.0, -120.0, 5000.0},
                         std::array<double, 3>{71.5, 200.0, 100000.0}}) {
    const GeomagneticField w = wmm_field(m, {pt[0], pt[1], pt[2]}, 2020.0);
    const GeomagneticField d = dipole_field({-30000, 0, 5000}, pt[0], pt[1], pt[2]);
    CHECK(w.x == Approx(d.x).margin(1e-8));
    CHECK(w.y == Approx(d.y).margin(1e-8));
    CHECK(w.z == Approx(d.z).margin(1e-8));
    CHECK(w.f == Approx(std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z)).margin(1e-8));
  }
}

TEST_CASE("WMM: secular variation is linear in time from the epoch", "[wmm]") {
  const WmmModel m = parse_wmm_cof(kDipole, "dipole.cof");
  // g10(t) = -30000 + 10 (t - 2020): at 2022.5, -29975 nT; X = -g10 k at the equator; Xdot = -10 k.
  const double k_eq = std::pow(6371.2 / 6378.137, 3);
  const GeomagneticField e = wmm_field(m, {0.0, 0.0, 0.0}, 2022.5);
  CHECK(e.x == Approx(29975 * k_eq).margin(1e-8));
  CHECK(e.xdot == Approx(-10 * k_eq).margin(1e-10));
  CHECK(e.ydot == Approx(0.0).margin(1e-12));
  CHECK(e.zdot == Approx(0.0).margin(1e-12));
  // Hdot = (X Xdot + Y Ydot) / H, Ddot = (X Ydot - Y Xdot) / H^2 (rad/yr -> deg/yr).
  CHECK(e.hdot == Approx(e.x * e.xdot / e.h).margin(1e-10));
  CHECK(e.declination_dot_deg == Approx(-e.y * e.xdot / (e.h * e.h) / kRad).margin(1e-12));
  // Rate = finite difference of the field over a year (the field is linear in t).
  const GeomagneticField e2 = wmm_field(m, {0.0, 0.0, 0.0}, 2023.5);
  CHECK(e2.x - e.x == Approx(e.xdot).margin(1e-9));
}

TEST_CASE("WMM: the date must lie in the model's five-year validity, errors name file and line 1", "[wmm]") {
  const WmmModel m = parse_wmm_cof(kDipole, "dipole.cof");
  CHECK_NOTHROW(wmm_field(m, {10, 10, 0}, 2020.0));
  CHECK_NOTHROW(wmm_field(m, {10, 10, 0}, 2025.0));
  CHECK_THROWS_WITH(wmm_field(m, {10, 10, 0}, 2025.01),
                    Contains("dipole.cof:1:") && Contains("outside the validity of TEST-DIPOLE") && Contains("2020 to 2025"));
  CHECK_THROWS_WITH(wmm_field(m, {10, 10, 0}, 2019.99), Contains("dipole.cof:1:"));
  CHECK_THROWS_WITH(wmm_field(m, {90.5, 10, 0}, 2021.0), Contains("dipole.cof") && Contains("latitude"));
  CHECK_THROWS_WITH(wmm_field(m, {10, std::nan(""), 0}, 2021.0), Contains("not finite"));
}

TEST_CASE("WMM coefficient file errors name the file and line", "[wmm]") {
  const std::string head = "    2020.0            TEST        01/01/2020\n";
  const std::string c10 = "  1  0  -30000.0       0.0       10.0        0.0\n";
  const std::string c11 = "  1  1       0.0    5000.0        0.0        0.0\n";
  const std::string end = "999999999999999999999999999999999999999999999999\n";
  CHECK_THROWS_WITH(parse_wmm_cof("", "x.cof"), Contains("x.cof: empty file"));
  CHECK_THROWS_WITH(parse_wmm_cof("WMM 2015.0\n" + c10 + c11 + end, "x.cof"),
                    Contains("x.cof:1: expected the header 'epoch model-name [release-date]'"));
  CHECK_THROWS_WITH(parse_wmm_cof(head + c10 + "  1  1  0.0 5000.0 0.0\n" + end, "x.cof"),
                    Contains("x.cof:3: 5 fields, expected 6"));
  CHECK_THROWS_WITH(parse_wmm_cof(head + "  1  0  -3e4 0.0 1O.0 0.0\n" + c11 + end, "x.cof"),
                    Contains("x.cof:2: field 5: '1O.0' is not a number"));
  CHECK_THROWS_WITH(parse_wmm_cof(head + c10 + "  1  2  0.0 0.0 0.0 0.0\n" + end, "x.cof"),
                    Contains("x.cof:3: degree 1 and order 2 out of range"));
  CHECK_THROWS_WITH(parse_wmm_cof(head + "  1.5  0  0.0 0.0 0.0 0.0\n" + end, "x.cof"),
                    Contains("x.cof:2: degree and order must be integers"));
  CHECK_THROWS_WITH(parse_wmm_cof(head + c10 + c11 + c10 + end, "x.cof"),
                    Contains("x.cof:4: coefficient n=1 m=0 already given on line 2"));
  CHECK_THROWS_WITH(parse_wmm_cof(head + c10 + c11 + "  2  0  1.0 0.0 0.0 0.0\n  2  2  1.0 0.0 0.0 0.0\n" + end, "x.cof"),
                    Contains("x.cof: coefficient n=2 m=1 is missing"));
  CHECK_THROWS_WITH(parse_wmm_cof(head + c10 + c11, "x.cof"), Contains("x.cof:3: end of file before the end marker"));
  CHECK_THROWS_WITH(parse_wmm_cof(head + end, "x.cof"), Contains("x.cof: no coefficients"));
  CHECK_THROWS_WITH(read_wmm_cof("/nonexistent/WMM.COF"), Contains("/nonexistent/WMM.COF: cannot read"));
}

TEST_CASE("WMM: the model of a folder is picked by date, the newer one at a boundary", "[wmm]") {
  const std::string dir = test::temp_dir("wmm-select");
  write(dir + "/A.COF", kDipole);  // 2020-2025
  std::string later = kDipole;
  later.replace(later.find("2020.0"), 6, "2025.0");
  later.replace(later.find("TEST-DIPOLE"), 11, "TEST-LATER ");
  write(dir + "/b.cof", later);  // 2025-2030
  write(dir + "/notes.txt", "not a coefficient file");
  CHECK(select_wmm_model(dir, 2021.3).name == "TEST-DIPOLE");
  CHECK(select_wmm_model(dir, 2025.0).name == "TEST-LATER");
  CHECK(select_wmm_model(dir, 2029.9).name == "TEST-LATER");
  CHECK_THROWS_WITH(select_wmm_model(dir, 2019.0),
                    Contains("no WMM model valid at 2019") && Contains("TEST-DIPOLE 2020-2025") && Contains("TEST-LATER 2025-2030"));
  CHECK_THROWS_WITH(select_wmm_model(dir + "/none", 2021.0), Contains("/none: not a folder"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("decimal years as MATLAB's decyear", "[wmm]") {
  CHECK(decimal_year(2015, 1, 1) == 2015.0);
  CHECK(decimal_year(2016, 5, 31) == Approx(2016.0 + 151.0 / 366.0).epsilon(1e-15));  // 2016 is a leap year
  CHECK(decimal_year(2015, 12, 31, 12.0) == Approx(2015.0 + 364.5 / 365.0).epsilon(1e-15));
  CHECK(decimal_year(2000, 3, 1) == Approx(2000.0 + 60.0 / 366.0).epsilon(1e-15));  // 2000: divisible by 400
  CHECK(decimal_year(2100, 3, 1) == Approx(2100.0 + 59.0 / 365.0).epsilon(1e-15));  // 2100: not a leap year
  CHECK_THROWS_WITH(decimal_year(2015, 2, 29), Contains("invalid date 2015-2-29"));
  CHECK_THROWS(decimal_year(2015, 13, 1));
  CHECK_THROWS(decimal_year(2015, 1, 1, 24.0));
}

// The benchmark's formula, g = 9.780327 (1 + 0.0053024 sin^2 phi - 0.0000058 sin^2 2phi) - 3.086e-6 h:
//   equator: 9.780327; pole (sin 2phi = 0): 9.780327 x 1.0053024 = 9.8321862059...;
//   45 deg (sin^2 = 1/2, sin^2 2phi = 1): 9.780327 x 1.0026454 = 9.806199877...;
//   every metre of height: -3.086e-6 m/s^2; Grenoble (45.187778 deg, 200 m): 9.805753 (docs/benchmark-protocol.md 3.2).
TEST_CASE("normal gravity: the benchmark's formula against hand values and the stated 9.805753", "[gravity]") {
  CHECK(normal_gravity_benchmark(0.0, 0.0) == Approx(9.780327).margin(1e-12));
  CHECK(normal_gravity_benchmark(90.0, 0.0) == Approx(9.780327 * 1.0053024).margin(1e-12));
  CHECK(normal_gravity_benchmark(-90.0, 0.0) == Approx(9.780327 * 1.0053024).margin(1e-12));
  CHECK(normal_gravity_benchmark(45.0, 0.0) == Approx(9.780327 * 1.0026454).margin(1e-12));
  CHECK(normal_gravity_benchmark(45.0, 1000.0) - normal_gravity_benchmark(45.0, 0.0) == Approx(-3.086e-3).margin(1e-12));
  CHECK(normal_gravity_benchmark(45.187778, 200.0) == Approx(9.805753).margin(5e-7));  // stated to 6 decimals
  CHECK(normal_gravity(GravityModel::benchmark, 45.187778, 200.0) == normal_gravity_benchmark(45.187778, 200.0));
}

// WGS84 (NIMA TR8350.2): on the ellipsoid gamma(0) = gamma_e = 9.7803253359 and gamma(90) = gamma_p =
// 9.8321849378 (Table 3.4, given to 10 decimals); above it, at the equator,
// gamma_h = gamma_e [1 - 2h/a (1 + f + m) + 3 h^2 / a^2].
TEST_CASE("normal gravity: WGS84 Somigliana with height correction against TR8350.2 values", "[gravity]") {
  CHECK(normal_gravity_wgs84(0.0, 0.0) == Approx(9.7803253359).margin(1e-12));
  CHECK(normal_gravity_wgs84(90.0, 0.0) == Approx(9.8321849378).margin(1e-10));
  CHECK(normal_gravity_wgs84(-90.0, 0.0) == Approx(9.8321849378).margin(1e-10));
  const double a = 6378137.0, f = 1 / 298.257223563, m = 0.00344978650684, h = 1000.0;
  CHECK(normal_gravity_wgs84(0.0, h) == Approx(9.7803253359 * (1 - 2 * h / a * (1 + f + m) + 3 * h * h / (a * a))).margin(1e-12));
  CHECK(normal_gravity(GravityModel::wgs84, 10.0, 0.0) == normal_gravity_wgs84(10.0, 0.0));
  // The benchmark's series on the ellipsoid differs from WGS84 by the equatorial constants (9.780327 vs
  // 9.7803253359: 1.7e-6) plus the rounding of its 7-digit coefficients (each < 5e-8 x 9.78 = 5e-7): < 3e-6.
  for (double lat = -90.0; lat <= 90.0; lat += 2.5)
    CHECK(std::fabs(normal_gravity_benchmark(lat, 0.0) - normal_gravity_wgs84(lat, 0.0)) < 3e-6);
  CHECK_THROWS_WITH(normal_gravity_wgs84(91.0, 0.0), Contains("latitude 91"));
  CHECK_THROWS(normal_gravity_benchmark(0.0, std::nan("")));
  CHECK(parse_gravity_model("wgs84") == GravityModel::wgs84);
  CHECK(std::string(gravity_model_name(parse_gravity_model("benchmark"))) == "benchmark");
  CHECK_THROWS_WITH(parse_gravity_model("grs67"), Contains("'grs67'") && Contains("'benchmark' or 'wgs84'"));
}

// A phone lying flat with its y axis along magnetic north has q_mag = identity. Magnetic north lies D east
// of true north, so in true-north ENU the phone's y axis is [sin D, cos D, 0]: east positive for D > 0.
TEST_CASE("declination: q_true = q_z(-D) q_mag takes magnetic-frame vectors to true north", "[wmm]") {
  const double D = 1.4751 * kRad;
  const Quat qt = to_true_north(Quat::Identity(), D);
  const Vec3 y = qt * Vec3::UnitY();
  CHECK(y.x() == Approx(std::sin(D)).margin(1e-15));
  CHECK(y.y() == Approx(std::cos(D)).margin(1e-15));
  CHECK(y.z() == Approx(0.0).margin(1e-15));
  CHECK(same_attitude(true_from_magnetic(D), rot_z(-D)));
  // Any attitude: round trip, and the yaw (ZYX) decreases by D.
  const Quat q = from_euler_zyx(0.7, -0.2, 0.4);
  CHECK(same_attitude(to_magnetic_north(to_true_north(q, D), D), q));
  CHECK(euler_zyx(to_true_north(q, D)).yaw == Approx(0.7 - D).margin(1e-12));
  CHECK(!is_finite(to_true_north(nan_quat(), D)));
}

TEST_CASE("earth reference: m_ref is (0, H, -Z) in the magnetic frame, (Y, X, -Z) in the true frame", "[wmm][gravity]") {
  const WmmModel m = parse_wmm_cof(kDipole, "dipole.cof");
  const EarthReference r = earth_reference(m, {0.0, 0.0, 0.0}, 2020.0, GravityModel::wgs84);
  const double k = std::pow(6371.2 / 6378.137, 3);  // X = 30000 k, Y = -5000 k, Z = 0 (first test)
  CHECK(r.model == "TEST-DIPOLE");
  CHECK(r.mag_ref_uT.x() == 0.0);
  CHECK(r.mag_ref_uT.y() == Approx(std::hypot(30.0, 5.0) * k).margin(1e-12));
  CHECK(r.mag_ref_uT.z() == Approx(0.0).margin(1e-12));
  CHECK(r.mag_true_enu_uT.x() == Approx(-5.0 * k).margin(1e-12));
  CHECK(r.mag_true_enu_uT.y() == Approx(30.0 * k).margin(1e-12));
  CHECK(r.declination_rad == Approx(std::atan2(-5.0, 30.0)).margin(1e-13));
  // The declination rotation maps one onto the other.
  CHECK((true_from_magnetic(r.declination_rad) * r.mag_ref_uT - r.mag_true_enu_uT).norm() < 1e-12);
  CHECK(r.gravity == normal_gravity_wgs84(0.0, 0.0));
  CHECK(r.acc_ref == Vec3(0, 0, r.gravity));
  const att_init_info info = init_info_magnetic_frame(r);
  CHECK(info.valid == (ATT_I_MAG_REF | ATT_I_GRAVITY));
  CHECK(info.mag_ref.y == r.mag_ref_uT.y());
  CHECK(info.gravity == r.gravity);
}
