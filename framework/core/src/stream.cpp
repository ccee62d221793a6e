#include <attitude/core/stream.hpp>

#include <algorithm>

namespace attitude {

void remove_sign_jumps(std::vector<Quat> &q) {
  const Quat *prev = nullptr;
  for (Quat &x : q) {
    if (!is_finite(x)) continue;
    if (prev && (x.coeffs() - prev->coeffs()).norm() > 1.0) x.coeffs() = -x.coeffs();
    prev = &x;
  }
}

void mark_bad_interval(QuatStream &truth, double start, double end) {
  const auto &t = truth.t;
  const auto a = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), start) - t.begin());
  auto b = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), end) - t.begin());
  if (b >= t.size()) b = t.size() - 1;  // the first t >= end, inclusive, clipped to the last frame
  for (std::size_t i = a; i <= b && i < t.size(); ++i) truth.q[i] = nan_quat();
}

}  // namespace attitude
