#include <attitude/core/error.hpp>
#include <attitude/sensors/align.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace attitude {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Vec3 nan_vec() { return Vec3(kNaN, kNaN, kNaN); }

// Index of the last sample with t <= g, or -1.
std::ptrdiff_t last_at_or_before(const std::vector<double> &t, double g) {
  const auto it = std::upper_bound(t.begin(), t.end(), g);
  return (it - t.begin()) - 1;
}

Quat slerp_ext(const Quat &a, const Quat &b, double u) {
  // a (x) (a* (x) b)^u, along the shorter arc; valid for u outside [0, 1] too (extrapolation).
  Quat d = a.conjugate() * b;
  if (d.w() < 0) d.coeffs() = -d.coeffs();
  const Eigen::AngleAxisd aa(d);
  return (a * Quat(Eigen::AngleAxisd(aa.angle() * u, aa.axis()))).normalized();
}

}  // namespace

Span common_span(const std::vector<const Vec3Stream *> &streams) {
  Span s{-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  for (const Vec3Stream *st : streams) {
    if (!st || st->empty()) throw Error("alignment: stream '" + (st ? st->name : std::string("?")) + "' is empty");
    s.first = std::max(s.first, st->t.front());
    s.last = std::min(s.last, st->t.back());
  }
  if (!(s.last > s.first)) throw Error("alignment: the streams do not overlap in time");
  return s;
}

std::vector<double> uniform_grid(double first, double last, double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) throw Error("alignment: rate must be positive and finite");
  if (!(last >= first)) return {};
  const double step = 1.0 / rate_hz;
  // MATLAB's colon: n = floor((last - first) / step) with a relative tolerance, values first + k * step.
  const double span = (last - first) / step;
  const double tol = 3.0 * std::numeric_limits<double>::epsilon() * std::max(std::fabs(first), std::fabs(last)) / step;
  // 2^32 samples (497 days at 100 Hz): beyond it the timestamps are damaged (and the count would not fit the cast).
  if (!(span + tol < 4294967296.0))
    throw Error("alignment: " + std::to_string(first) + " s to " + std::to_string(last) + " s at " +
                std::to_string(rate_hz) + " Hz is more than 2^32 samples (damaged timestamps?)");
  const auto n = static_cast<std::size_t>(std::floor(span + tol)) + 1;
  std::vector<double> g(n);
  for (std::size_t k = 0; k < n; ++k) g[k] = first + static_cast<double>(k) * step;
  return g;
}

std::vector<Vec3> hold(const Vec3Stream &s, const std::vector<double> &grid, double max_age_s, std::size_t *stale) {
  std::vector<Vec3> out(grid.size());
  if (stale) *stale = 0;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const std::ptrdiff_t j = last_at_or_before(s.t, grid[k]);
    if (j >= 0 && max_age_s > 0 && grid[k] - s.t[static_cast<std::size_t>(j)] > max_age_s) {
      out[k] = nan_vec();
      if (stale) ++*stale;
      continue;
    }
    out[k] = j < 0 ? nan_vec() : s.v[static_cast<std::size_t>(j)];
  }
  return out;
}

std::vector<uint8_t> held_mask(const Vec3Stream &s, const std::vector<double> &grid) {
  std::vector<uint8_t> held(grid.size(), 0);
  std::ptrdiff_t previous = -1;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const std::ptrdiff_t j = last_at_or_before(s.t, grid[k]);
    held[k] = (k > 0 && j >= 0 && j == previous) ? 1 : 0;
    previous = j;
  }
  return held;
}

std::size_t count_stale(const Vec3Stream &s, const std::vector<double> &grid, double max_age_s) {
  std::size_t n = 0;
  if (!(max_age_s > 0)) return 0;
  for (const double g : grid) {
    const std::ptrdiff_t j = last_at_or_before(s.t, g);
    if (j >= 0 && g - s.t[static_cast<std::size_t>(j)] > max_age_s) ++n;
  }
  return n;
}

std::vector<Vec3> extrapolate_linear(const Vec3Stream &s, const std::vector<double> &grid, double max_age_s,
                                     std::size_t *stale) {
  std::vector<Vec3> out(grid.size());
  if (stale) *stale = 0;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const std::ptrdiff_t j = last_at_or_before(s.t, grid[k]);
    if (j >= 0 && max_age_s > 0 && grid[k] - s.t[static_cast<std::size_t>(j)] > max_age_s) {
      out[k] = nan_vec();
      if (stale) ++*stale;
    } else if (j < 0) {
      out[k] = nan_vec();
    } else if (j == 0) {
      out[k] = s.v[0];
    } else {
      const auto b = static_cast<std::size_t>(j), a = b - 1;
      const double dt = s.t[b] - s.t[a];
      out[k] = s.v[b] + (s.v[b] - s.v[a]) * ((grid[k] - s.t[b]) / dt);
    }
  }
  return out;
}

std::vector<Quat> slerp_truth(const QuatStream &truth, const std::vector<double> &times, double max_extrapolation_s) {
  std::vector<Quat> out(times.size(), nan_quat());
  const auto &t = truth.t;
  if (t.size() < 2) return out;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double x = times[k];
    if (!std::isfinite(x)) continue;
    // Segment (i-1, i) with t[i-1] < x <= t[i]; before the first frame segment (0, 1), after the last the
    // last segment (extrapolation).
    std::size_t i = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), x) - t.begin());
    if (i == 0) i = 1;
    if (i >= t.size()) i = t.size() - 1;
    const double limit = max_extrapolation_s < 0 ? t[i] - t[i - 1] : max_extrapolation_s;
    if (x > t.back() + limit || x < t.front() - limit) continue;  // too far outside the ground truth
    const Quat &a = truth.q[i - 1], &b = truth.q[i];
    if (x == t[i] && is_finite(b)) {
      out[k] = b;
      continue;
    }
    if (!is_finite(a) || !is_finite(b)) continue;
    out[k] = slerp_ext(a, b, (x - t[i - 1]) / (t[i] - t[i - 1]));
  }
  return out;
}

}  // namespace attitude
