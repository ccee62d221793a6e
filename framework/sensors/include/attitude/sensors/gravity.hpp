// Normal gravity (the magnitude of the reference specific force a_ref = [0, 0, g] in ENU) at a geodetic
// latitude and height. Two formulas:
//
// - normal_gravity_benchmark: the formula of the smartphone benchmark (docs/benchmark-protocol.md section 3.2),
//   the GRS80 closed-form series for gravity on the ellipsoid with the linear free-air term (the form the
//   NPL gravity calculator publishes):
//     g = 9.780327 (1 + 0.0053024 sin^2(phi) - 0.0000058 sin^2(2 phi)) - 3.086e-6 h      [m/s^2, h in m]
//   It gives 9.805753 m/s^2 at Grenoble (45.187778 N, 200 m), the benchmark's a_ref. The series is
//   truncated: on the ellipsoid it differs from the exact WGS84 value below by up to 2.1e-6 m/s^2.
// - normal_gravity_wgs84: the WGS84 ellipsoidal gravity of NIMA TR8350.2 (3rd ed., 2000): Somigliana's
//   closed formula (eq. 4-1)
//     gamma = gamma_e (1 + k sin^2 phi) / sqrt(1 - e^2 sin^2 phi),
//   gamma_e = 9.7803253359 m/s^2, k = 0.00193185265241, e^2 = 6.69437999014e-3, and the second-order
//   height correction above the ellipsoid (eq. 4-3)
//     gamma_h = gamma [1 - 2/a (1 + f + m - 2 f sin^2 phi) h + 3 h^2 / a^2],
//   a = 6378137 m, f = 1/298.257223563, m = omega^2 a^2 b / GM = 0.00344978650684. Meant for heights of a
//   few km at most (TR8350.2: the series holds near the ellipsoid).
//
// Latitude in degrees (geodetic, [-90, 90]), height in metres above the ellipsoid. Both throw Error on a
// non-finite input or a latitude outside [-90, 90].
#pragma once

namespace attitude {

enum class GravityModel {
  benchmark,  // the benchmark's formula (above)
  wgs84,      // WGS84 Somigliana with height correction
};

double normal_gravity_benchmark(double latitude_deg, double height_m);
double normal_gravity_wgs84(double latitude_deg, double height_m);
double normal_gravity(GravityModel model, double latitude_deg, double height_m);

// The name used in configurations and messages: "benchmark" or "wgs84"; parse_gravity_model throws Error
// listing the accepted names.
const char *gravity_model_name(GravityModel model);
GravityModel parse_gravity_model(const char *name);

}  // namespace attitude
