// Normal gravity formulas (see gravity.hpp for the sources).
#include <attitude/core/error.hpp>
#include <attitude/sensors/gravity.hpp>

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>

namespace attitude {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

void check(double latitude_deg, double height_m, const char *who) {
  if (!std::isfinite(latitude_deg) || !std::isfinite(height_m) || std::fabs(latitude_deg) > 90.0) {
    std::ostringstream s;
    s << who << ": latitude " << latitude_deg << " deg, height " << height_m
      << " m: expected finite values and a latitude in [-90, 90]";
    throw Error(s.str());
  }
}

}  // namespace

double normal_gravity_benchmark(double latitude_deg, double height_m) {
  check(latitude_deg, height_m, "normal_gravity_benchmark");
  const double phi = latitude_deg * kDeg;
  const double s1 = std::sin(phi), s2 = std::sin(2.0 * phi);
  return 9.780327 * (1.0 + 0.0053024 * s1 * s1 - 0.0000058 * s2 * s2) - 3.086e-6 * height_m;
}

double normal_gravity_wgs84(double latitude_deg, double height_m) {
  check(latitude_deg, height_m, "normal_gravity_wgs84");
  // NIMA TR8350.2, Tables 3.1-3.4 (defining and derived constants).
  constexpr double a = 6378137.0;
  constexpr double f = 1.0 / 298.257223563;
  constexpr double m = 0.00344978650684;
  constexpr double gamma_e = 9.7803253359;
  constexpr double k = 0.00193185265241;
  constexpr double e2 = 6.69437999014e-3;
  const double s = std::sin(latitude_deg * kDeg), s2 = s * s;
  const double gamma = gamma_e * (1.0 + k * s2) / std::sqrt(1.0 - e2 * s2);                          // eq. 4-1
  return gamma * (1.0 - 2.0 / a * (1.0 + f + m - 2.0 * f * s2) * height_m + 3.0 * height_m * height_m / (a * a));  // eq. 4-3
}

double normal_gravity(GravityModel model, double latitude_deg, double height_m) {
  return model == GravityModel::wgs84 ? normal_gravity_wgs84(latitude_deg, height_m)
                                      : normal_gravity_benchmark(latitude_deg, height_m);
}

const char *gravity_model_name(GravityModel model) { return model == GravityModel::wgs84 ? "wgs84" : "benchmark"; }

GravityModel parse_gravity_model(const char *name) {
  if (name && std::strcmp(name, "benchmark") == 0) return GravityModel::benchmark;
  if (name && std::strcmp(name, "wgs84") == 0) return GravityModel::wgs84;
  throw Error(std::string("gravity model '") + (name ? name : "") + "': expected 'benchmark' or 'wgs84'");
}

}  // namespace attitude
