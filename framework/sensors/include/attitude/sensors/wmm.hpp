// The World Magnetic Model (NOAA NCEI / BGS; coefficients in the public domain): reading the official
// coefficient files and computing the main field and its secular variation.
//
// Source: A. Chulliat et al., "The US/UK World Magnetic Model for 2015-2020: Technical Report", NOAA NGDC,
// 2015, doi:10.7289/V5TB14V7, section 1.2 "Equations" (the 2020 and 2025 reports repeat them), whose steps
// are followed in order (they are cited by step, not by equation number, in the code):
//   1. geodetic (WGS84: a = 6378.137 km, 1/f = 298.257223563) -> geocentric spherical (r, phi', lambda),
//   2. time-adjusted Gauss coefficients g(t) = g(t0) + (t - t0) gdot,
//   3. X', Y', Z' in the geocentric frame from the Schmidt semi-normalised associated Legendre functions
//      (reference radius 6371.2 km), 4. the same sums with gdot, hdot for the secular variation,
//   5. rotation of X', Z' by (phi' - phi) back to the geodetic frame,
//   6. H, F, I, D and their rates.
//
// Units: degrees for angles, metres above the WGS84 ellipsoid for height (the official test files give km),
// decimal years for time, nT for the field, nT/yr and deg/yr for the rates. X points to geographic
// (true) north, Y east, Z down; D is positive east of true north, I positive below the horizontal.
#pragma once

#include <string>
#include <vector>

namespace attitude {

// A WMM coefficient set (one .COF file).
struct WmmModel {
  std::string name;          // e.g. "WMM-2015" (second field of the first line)
  std::string release_date;  // e.g. "12/15/2014" (third field, may be empty)
  std::string source;        // the file it was read from (used in messages)
  double epoch = 0;          // decimal year, e.g. 2015.0
  int max_degree = 0;        // 12 for the official files
  // Gauss coefficients (nT) and their secular variation (nT/yr), index n (n + 1) / 2 + m, 0 <= m <= n
  // (n = 0 is unused and zero).
  std::vector<double> g, h, gdot, hdot;

  // The official validity interval of a model is five years from its epoch: [epoch, epoch + 5].
  double valid_from() const { return epoch; }
  double valid_until() const { return epoch + 5.0; }
  static std::size_t index(int n, int m) { return static_cast<std::size_t>(n * (n + 1) / 2 + m); }
};

// Reads an official .COF file: a header line "epoch name [release-date]", then one line "n m g h gdot hdot"
// per coefficient (every 1 <= n <= N, 0 <= m <= n exactly once; h = hdot = 0 for m = 0 are not checked),
// then the end marker, a line of 9s (anything after it is ignored). Throws Error "<path>:<line>: ..." on a
// malformed line, a duplicate or missing coefficient, a missing end marker, and "<path>: ..." if the file
// cannot be read.
WmmModel read_wmm_cof(const std::string &path);
// The same on text in memory (`name` is used in messages as the path).
WmmModel parse_wmm_cof(const std::string &text, const std::string &name);

// The model of `folder` (all *.COF files in it, case-insensitive extension) whose validity interval holds
// `decimal_year`; when two hold it (2020.0 is the end of WMM2015 and the start of WMM2020) the newer one.
// Throws Error naming the folder and the intervals it found if none does.
WmmModel select_wmm_model(const std::string &folder, double decimal_year);

// A point on or above the WGS84 ellipsoid.
struct GeodeticPoint {
  double latitude_deg = 0;   // geodetic latitude, [-90, 90]
  double longitude_deg = 0;  // east positive
  double height_m = 0;       // above the WGS84 ellipsoid
};

// The geomagnetic field and its secular variation at a point and date.
struct GeomagneticField {
  double x = 0, y = 0, z = 0;  // nT: north, east, down (geodetic frame)
  double h = 0, f = 0;         // nT: horizontal intensity sqrt(X^2 + Y^2), total intensity
  double inclination_deg = 0;  // atan2(Z, H)
  double declination_deg = 0;  // atan2(Y, X), east positive
  // Secular variation (per year).
  double xdot = 0, ydot = 0, zdot = 0, hdot = 0, fdot = 0;  // nT/yr
  double inclination_dot_deg = 0, declination_dot_deg = 0;  // deg/yr
};

// The field of `model` at `point` and `decimal_year` (the report's steps 1-6). Throws Error
// "<model.source>:1: ..." if the date lies outside [valid_from, valid_until] or the point is not finite or
// its latitude is outside [-90, 90]. At the geographic poles, X and Y are those of the meridian of
// `longitude_deg` (the computation has no division by cos(latitude)).
GeomagneticField wmm_field(const WmmModel &model, const GeodeticPoint &point, double decimal_year);

// The decimal year of a calendar date and time of day (UTC), as MATLAB's decyear: year + (day of year - 1 +
// hours / 24) / (365 or 366). Throws Error on an invalid date.
double decimal_year(int year, int month, int day, double hours = 0.0);

}  // namespace attitude
