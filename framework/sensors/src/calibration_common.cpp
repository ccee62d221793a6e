// Calibration helpers: applying a calibration, the benchmark's centred moving average, input checks.
#include "calibration_internal.hpp"

#include <attitude/core/error.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/sensors/calibration.hpp>

#include <algorithm>
#include <cmath>

namespace attitude {

namespace calibration_detail {

std::string stream_name(const Vec3Stream &s, const char *fallback) { return s.name.empty() ? fallback : s.name; }

void check_stream(const Vec3Stream &s, const char *fallback_name, std::size_t min_samples, bool increasing) {
  const std::string name = stream_name(s, fallback_name);
  if (s.t.size() != s.v.size())
    throw Error(name + ": " + std::to_string(s.t.size()) + " times but " + std::to_string(s.v.size()) + " values");
  if (s.size() < min_samples)
    throw Error(name + ": " + std::to_string(s.size()) + " samples, at least " + std::to_string(min_samples) +
                " needed");
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!std::isfinite(s.t[i]))
      throw Error(name + ": sample " + std::to_string(i) + ": non-finite time " + format_number(s.t[i], 6));
    if (!s.v[i].allFinite())
      throw Error(name + ": sample " + std::to_string(i) + " (t = " + format_number(s.t[i], 10) +
                  " s): non-finite value [" + format_number(s.v[i].x(), 6) + ", " + format_number(s.v[i].y(), 6) +
                  ", " + format_number(s.v[i].z(), 6) + "]");
    if (increasing && i > 0 && !(s.t[i] > s.t[i - 1]))
      throw Error(name + ": sample " + std::to_string(i) + ": time " + format_number(s.t[i], 12) +
                  " s does not increase (previous " + format_number(s.t[i - 1], 12) + " s)");
  }
}

double mean_dt(const Vec3Stream &s) {
  if (s.size() < 2) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 1; i < s.size(); ++i) sum += s.t[i] - s.t[i - 1];
  return sum / static_cast<double>(s.size() - 1);
}

}  // namespace calibration_detail

using namespace calibration_detail;

Vec3Stream apply_calibration(const Vec3Stream &raw, const SensorCalibration &c) {
  Vec3Stream out;
  out.name = raw.name;
  out.t = raw.t;
  out.v.reserve(raw.v.size());
  for (const Vec3 &x : raw.v) out.v.push_back(c.apply(x));
  return out;
}

std::size_t moving_average_half_window(const Vec3Stream &s, double window_s) {
  const double dt = mean_dt(s);
  if (!(dt > 0.0) || !(window_s > 0.0)) return 0;
  return static_cast<std::size_t>(std::floor(window_s / dt / 2.0));
}

std::vector<double> centred_moving_average_norm(const Vec3Stream &s, double window_s) {
  const std::size_t n = s.v.size(), h = moving_average_half_window(s, window_s);
  std::vector<double> norm(n), out(n);
  for (std::size_t i = 0; i < n; ++i) norm[i] = s.v[i].norm();
  // Direct sums (as the benchmark): O(n h), with h about 20 at 200 Hz; no running-sum drift.
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= h ? i - h : 0, hi = std::min(n - 1, i + h);
    double sum = 0.0;
    for (std::size_t j = lo; j <= hi; ++j) sum += norm[j];
    out[i] = sum / static_cast<double>(hi - lo + 1);
  }
  return out;
}

}  // namespace attitude
