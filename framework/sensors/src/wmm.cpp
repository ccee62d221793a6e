// The World Magnetic Model: coefficient files and the field (see wmm.hpp for the source and conventions).
#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/core/text_fields.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/sensors/wmm.hpp>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace attitude {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// WGS84 ellipsoid (the report's Table 4 / step 1) and the geomagnetic reference radius, km.
constexpr double kSemiMajorKm = 6378.137;
constexpr double kFlattening = 1.0 / 298.257223563;
constexpr double kEcc2 = kFlattening * (2.0 - kFlattening);
constexpr double kReferenceRadiusKm = 6371.2;

std::vector<std::string> split_ws(const std::string &line) {
  return as_strings(split_words(line, kWhiteSpace));
}

bool parse_int(const std::string &s, int &v) {
  double d = 0;
  if (!parse_number(s, d) || d != std::floor(d) || std::fabs(d) > 1e6) return false;
  v = static_cast<int>(d);
  return true;
}

bool is_end_marker(const std::string &line) {
  std::size_t i = line.find_first_not_of(" \t\r");
  if (i == std::string::npos || line.compare(i, 4, "9999") != 0) return false;
  const std::size_t j = line.find_last_not_of(" \t\r");
  return line.find_first_not_of('9', i) > j;
}

}  // namespace

WmmModel parse_wmm_cof(const std::string &text, const std::string &name) {
  WmmModel m;
  m.source = name;
  std::istringstream in(text);
  std::string line;
  std::size_t lineno = 0;
  bool have_header = false, ended = false;
  struct Row {
    int n, m;
    double g, h, gd, hd;
    std::size_t line;
  };
  std::vector<Row> rows;
  auto fail = [&](const std::string &what) { throw Error(name + ":" + std::to_string(lineno) + ": " + what); };
  while (std::getline(in, line)) {
    ++lineno;
    const std::vector<std::string> f = split_ws(line);
    if (f.empty()) continue;
    if (!have_header) {
      // "    2015.0            WMM-2015        12/15/2014"
      if (f.size() < 2 || f.size() > 3 || !parse_number(f[0], m.epoch))
        fail("expected the header 'epoch model-name [release-date]', got '" + line.substr(0, 60) + "'");
      if (m.epoch < 1900.0 || m.epoch > 2200.0) fail("epoch " + f[0] + " is not a plausible decimal year");
      m.name = f[1];
      if (f.size() == 3) m.release_date = f[2];
      have_header = true;
      continue;
    }
    if (is_end_marker(line)) {
      ended = true;
      break;
    }
    if (f.size() != 6) fail(std::to_string(f.size()) + " fields, expected 6 (n m g h gdot hdot)");
    Row r{};
    r.line = lineno;
    if (!parse_int(f[0], r.n) || !parse_int(f[1], r.m)) fail("degree and order must be integers, got '" + f[0] + " " + f[1] + "'");
    if (r.n < 1 || r.n > 100 || r.m < 0 || r.m > r.n)
      fail("degree " + f[0] + " and order " + f[1] + " out of range (1 <= n <= 100, 0 <= m <= n)");
    double *vals[4] = {&r.g, &r.h, &r.gd, &r.hd};
    for (int k = 0; k < 4; ++k)
      if (!parse_number(f[static_cast<std::size_t>(2 + k)], *vals[k]))
        fail("field " + std::to_string(3 + k) + ": '" + f[static_cast<std::size_t>(2 + k)].substr(0, 30) + "' is not a number");
    rows.push_back(r);
  }
  if (!have_header) throw Error(name + ": empty file, expected a WMM coefficient file");
  if (!ended) throw Error(name + ":" + std::to_string(lineno) + ": end of file before the end marker (a line of 9s)");
  for (const Row &r : rows) m.max_degree = std::max(m.max_degree, r.n);
  if (m.max_degree == 0) throw Error(name + ": no coefficients before the end marker");
  const std::size_t count = WmmModel::index(m.max_degree, m.max_degree) + 1;
  m.g.assign(count, 0.0);
  m.h.assign(count, 0.0);
  m.gdot.assign(count, 0.0);
  m.hdot.assign(count, 0.0);
  std::vector<std::size_t> seen(count, 0);
  for (const Row &r : rows) {
    const std::size_t i = WmmModel::index(r.n, r.m);
    if (seen[i])
      throw Error(name + ":" + std::to_string(r.line) + ": coefficient n=" + std::to_string(r.n) + " m=" + std::to_string(r.m) +
                  " already given on line " + std::to_string(seen[i]));
    seen[i] = r.line;
    m.g[i] = r.g;
    m.h[i] = r.h;
    m.gdot[i] = r.gd;
    m.hdot[i] = r.hd;
  }
  for (int n = 1; n <= m.max_degree; ++n)
    for (int k = 0; k <= n; ++k)
      if (!seen[WmmModel::index(n, k)])
        throw Error(name + ": coefficient n=" + std::to_string(n) + " m=" + std::to_string(k) + " is missing (degree " +
                    std::to_string(m.max_degree) + " needs every 1 <= n <= " + std::to_string(m.max_degree) + ", 0 <= m <= n)");
  return m;
}

WmmModel read_wmm_cof(const std::string &path) { return parse_wmm_cof(read_file(path), path); }

WmmModel select_wmm_model(const std::string &folder, double t) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw Error(folder + ": not a folder (expected WMM *.COF files in it)");
  std::vector<fs::path> files;
  for (const auto &e : fs::directory_iterator(folder, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".cof" && e.is_regular_file()) files.push_back(e.path());
  }
  if (ec) throw Error(folder + ": cannot list (" + ec.message() + ")");
  std::sort(files.begin(), files.end());
  if (files.empty()) throw Error(folder + ": no WMM coefficient file (*.COF)");
  std::string found;
  bool have = false;
  WmmModel best;
  for (const fs::path &p : files) {
    WmmModel m = read_wmm_cof(p.string());
    std::ostringstream s;
    s << (found.empty() ? "" : ", ") << m.name << " " << m.valid_from() << "-" << m.valid_until();
    found += s.str();
    if (t >= m.valid_from() && t <= m.valid_until() && (!have || m.epoch > best.epoch)) {
      best = std::move(m);
      have = true;
    }
  }
  if (!have) {
    std::ostringstream s;
    s << folder << ": no WMM model valid at " << t << " (found " << found << ")";
    throw Error(s.str());
  }
  return best;
}

namespace {

// The date inside the model's validity, the point finite with its latitude in [-90, 90]; throws Error.
void check_field_inputs(const WmmModel &model, const GeodeticPoint &p, double t) {
  if (!(t >= model.valid_from() && t <= model.valid_until())) {
    std::ostringstream s;
    s << model.source << ":1: date " << t << " outside the validity of " << model.name << " (" << model.valid_from() << " to "
      << model.valid_until() << ")";
    throw Error(s.str());
  }
  if (!std::isfinite(p.latitude_deg) || !std::isfinite(p.longitude_deg) || !std::isfinite(p.height_m) ||
      std::fabs(p.latitude_deg) > 90.0) {
    std::ostringstream s;
    s << model.source << ": point (" << p.latitude_deg << ", " << p.longitude_deg << ", " << p.height_m
      << " m) is not finite or its latitude is outside [-90, 90]";
    throw Error(s.str());
  }
}

// Step 1: geodetic -> geocentric spherical. Radius of curvature in the prime vertical
// Rc = A / sqrt(1 - e^2 sin^2 phi); p = (Rc + h) cos phi; z = (Rc (1 - e^2) + h) sin phi;
// r = sqrt(p^2 + z^2); phi' = asin(z / r).
struct Geocentric {
  double phi, lambda;  // geodetic latitude and longitude, rad
  double r;            // km
  double phic;         // geocentric latitude phi', rad
};

Geocentric geocentric(const GeodeticPoint &p) {
  Geocentric g;
  g.phi = p.latitude_deg * kDeg;
  g.lambda = p.longitude_deg * kDeg;
  const double h_km = p.height_m / 1000.0;
  const double sphi = std::sin(g.phi), cphi = std::cos(g.phi);
  const double rc = kSemiMajorKm / std::sqrt(1.0 - kEcc2 * sphi * sphi);
  const double pp = (rc + h_km) * cphi, zz = (rc * (1.0 - kEcc2) + h_km) * sphi;
  g.r = std::sqrt(pp * pp + zz * zz);
  g.phic = std::asin(zz / g.r);
  return g;
}

// Step 3: Schmidt semi-normalised associated Legendre functions P_n^m(mu), mu = sin phi' (the cosine of
// the geocentric colatitude theta), without the Condon-Shortley phase, by the standard recurrences
//   P_0^0 = 1, P_1^1 = s, P_n^n = sqrt((2n - 1) / (2n)) s P_{n-1}^{n-1} (n >= 2),
//   P_n^m = [(2n - 1) mu P_{n-1}^m - sqrt((n - 1)^2 - m^2) P_{n-2}^m] / sqrt(n^2 - m^2) (n > m),
// with s = cos phi' = sin theta; dP/dtheta by differentiating the same recurrences (dmu/dtheta = -s,
// ds/dtheta = mu), and dP/dphi' = -dP/dtheta. For Y' the report divides by cos phi'; here Q_n^m = P_n^m / s
// (m >= 1) obeys the same linear recurrence with Q_1^1 = 1, so nothing is divided and the poles are regular.
struct Legendre {
  std::vector<double> P, dP, Q;  // by WmmModel::index(n, m)
};

Legendre legendre(int N, double mu, double s) {
  const std::size_t count = WmmModel::index(N, N) + 1;
  Legendre L{std::vector<double>(count, 0.0), std::vector<double>(count, 0.0), std::vector<double>(count, 0.0)};
  std::vector<double> &P = L.P, &dP = L.dP, &Q = L.Q;
  P[0] = 1.0;
  for (int n = 1; n <= N; ++n) {
    const std::size_t nn = WmmModel::index(n, n), pn = WmmModel::index(n - 1, n - 1);
    if (n == 1) {
      P[nn] = s;
      dP[nn] = mu;
      Q[nn] = 1.0;
    } else {
      const double k = std::sqrt((2.0 * n - 1.0) / (2.0 * n));
      P[nn] = k * s * P[pn];
      dP[nn] = k * (mu * P[pn] + s * dP[pn]);
      Q[nn] = k * s * Q[pn];
    }
    for (int m = 0; m < n; ++m) {
      const std::size_t i = WmmModel::index(n, m), i1 = WmmModel::index(n - 1, m);
      const double a1 = (2.0 * n - 1.0) / std::sqrt(static_cast<double>(n * n - m * m));
      const double a2 = (n - 1 > m) ? std::sqrt(static_cast<double>((n - 1) * (n - 1) - m * m)) / std::sqrt(static_cast<double>(n * n - m * m)) : 0.0;
      const std::size_t i2 = (n - 1 > m) ? WmmModel::index(n - 2, m) : 0;
      const double p2 = (n - 1 > m) ? P[i2] : 0.0, dp2 = (n - 1 > m) ? dP[i2] : 0.0, q2 = (n - 1 > m) ? Q[i2] : 0.0;
      P[i] = a1 * mu * P[i1] - a2 * p2;
      dP[i] = a1 * (mu * dP[i1] - s * P[i1]) - a2 * dp2;
      Q[i] = a1 * mu * Q[i1] - a2 * q2;
    }
  }
  return L;
}

// Step 3 (sums):  X' = -sum (a/r)^(n+2) sum (g cos m lambda + h sin m lambda) dP_n^m/dphi'
//                 Y' =  sum (a/r)^(n+2) sum m (g sin m lambda - h cos m lambda) P_n^m / cos phi'
//                 Z' = -sum (n+1) (a/r)^(n+2) sum (g cos m lambda + h sin m lambda) P_n^m
// and step 4, the same with gdot, hdot; the Gauss coefficients (step 2) at dt years after the epoch.
struct Spherical {
  double X = 0, Y = 0, Z = 0, Xd = 0, Yd = 0, Zd = 0;  // nT and nT/yr, geocentric
};

Spherical spherical_field(const WmmModel &model, const Legendre &L, double r, double lambda, double dt) {
  Spherical f;
  const double ar = kReferenceRadiusKm / r;
  double arn = ar * ar;  // (a/r)^(n+2), n = 0
  for (int n = 1; n <= model.max_degree; ++n) {
    arn *= ar;
    for (int m = 0; m <= n; ++m) {
      const std::size_t i = WmmModel::index(n, m);
      const double g = model.g[i] + dt * model.gdot[i], h = model.h[i] + dt * model.hdot[i];
      const double gd = model.gdot[i], hd = model.hdot[i];
      const double cm = std::cos(m * lambda), sm = std::sin(m * lambda);
      const double dPdphi = -L.dP[i];
      f.X += -arn * (g * cm + h * sm) * dPdphi;
      f.Xd += -arn * (gd * cm + hd * sm) * dPdphi;
      if (m > 0) {
        f.Y += arn * m * (g * sm - h * cm) * L.Q[i];
        f.Yd += arn * m * (gd * sm - hd * cm) * L.Q[i];
      }
      f.Z += -(n + 1) * arn * (g * cm + h * sm) * L.P[i];
      f.Zd += -(n + 1) * arn * (gd * cm + hd * sm) * L.P[i];
    }
  }
  return f;
}

// Step 5: rotate by psi = phi' - phi into the geodetic frame: X = X' cos psi - Z' sin psi, Y = Y',
// Z = X' sin psi + Z' cos psi (the same for the rates). Step 6: H = sqrt(X^2 + Y^2), F = sqrt(H^2 + Z^2),
// I = atan2(Z, H), D = atan2(Y, X); Hdot = (X Xdot + Y Ydot) / H, Fdot = (X Xdot + Y Ydot + Z Zdot) / F,
// Idot = (H Zdot - Z Hdot) / F^2, Ddot = (X Ydot - Y Xdot) / H^2 (rad/yr, converted to deg/yr).
GeomagneticField geodetic_field(const Spherical &f, double psi) {
  const double cps = std::cos(psi), sps = std::sin(psi);
  GeomagneticField out;
  out.x = f.X * cps - f.Z * sps;
  out.y = f.Y;
  out.z = f.X * sps + f.Z * cps;
  out.xdot = f.Xd * cps - f.Zd * sps;
  out.ydot = f.Yd;
  out.zdot = f.Xd * sps + f.Zd * cps;
  out.h = std::hypot(out.x, out.y);
  out.f = std::hypot(out.h, out.z);
  out.inclination_deg = std::atan2(out.z, out.h) / kDeg;
  out.declination_deg = std::atan2(out.y, out.x) / kDeg;
  out.hdot = out.h > 0 ? (out.x * out.xdot + out.y * out.ydot) / out.h : 0.0;
  out.fdot = out.f > 0 ? (out.x * out.xdot + out.y * out.ydot + out.z * out.zdot) / out.f : 0.0;
  out.inclination_dot_deg = out.f > 0 ? (out.h * out.zdot - out.z * out.hdot) / (out.f * out.f) / kDeg : 0.0;
  out.declination_dot_deg = out.h > 0 ? (out.x * out.ydot - out.y * out.xdot) / (out.h * out.h) / kDeg : 0.0;
  return out;
}

}  // namespace

GeomagneticField wmm_field(const WmmModel &model, const GeodeticPoint &p, double t) {
  check_field_inputs(model, p, t);
  const Geocentric g = geocentric(p);
  const Legendre L = legendre(model.max_degree, std::sin(g.phic), std::cos(g.phic));
  const Spherical f = spherical_field(model, L, g.r, g.lambda, t - model.epoch);
  return geodetic_field(f, g.phic - g.phi);
}

double decimal_year(int year, int month, int day, double hours) {
  static const int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  auto days_in = [&](int mo) { return kDays[mo - 1] + ((mo == 2 && leap) ? 1 : 0); };
  if (month < 1 || month > 12 || day < 1 || day > days_in(month) || !(hours >= 0.0 && hours < 24.0))
    throw Error("decimal_year: invalid date " + std::to_string(year) + "-" + std::to_string(month) + "-" + std::to_string(day) +
                " " + std::to_string(hours) + " h");
  int doy = day;
  for (int mo = 1; mo < month; ++mo) doy += days_in(mo);
  return year + (doy - 1 + hours / 24.0) / (leap ? 366.0 : 365.0);
}

}  // namespace attitude
