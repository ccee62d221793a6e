// Online estimate of the magnetometer's residual hard-iron offset from the kinematics of a constant field,
// without the attitude or the heading (gyro-aided, attitude-independent). A field constant in the world and
// an offset h constant in the body give m(t) = R(t)ᵀ B + h, so that
//   dm/dt + ω × m = ω × h                                        (ω: the body rate)
// is linear in h. Over a window between two field samples m₀ (at t − T) and m₁ (at t), with ω̄ the mean body
// rate over the same stretch of the body's motion (the magnetometer's latency undone by the caller),
//   y = (m₁ − m₀) / T + ω̄ × (m₀ + m₁) / 2 = [ω̄×] h + e.
// The estimate is the regularised least squares over every window so far,
//   h = (Σₖ wₖ [ω̄ₖ×]ᵀ[ω̄ₖ×] + λ I)⁻¹ Σₖ wₖ [ω̄ₖ×]ᵀ yₖ,
// with [ω×]ᵀ[ω×] = |ω|² I − ω ωᵀ and [ω×]ᵀ y = y × ω. One window says nothing about h along ω; turns about
// different axes make it observable. The prior weight λ (s (rad/s)²) keeps the offset at zero along an axis
// the device has not yet turned about for λ seconds at 1 rad/s.
//
// The error e. A device carried through a field gradient G sees dB/dt = Rᵀ G v on top of its rotation. Carried
// on a lever arm r about a pivot (a hand, an arm), v = ω × r follows the rate, and the gradient term is then
// linear in ω like the offset's: it is read as an offset (−½ Rᵀ G R r, several uT in a laboratory's field).
// Nothing in the kinematics tells the two apart, but the gradient term grows with the speed and the offset's
// does not: a window's weight wₖ (its seconds) is divided by 1 + (v / speed_scale)², v the peak speed of the
// window's high-passed velocity (the caller's). Windows in a disturbed field (the caller's gate) or outside
// [min_rate, max_rate] are not used. Dependency-free and trivially copyable (it lives in the plugin's saved
// state); no allocation.
#pragma once
#include <array>
#include <cmath>

namespace robust_hard_iron {

constexpr int kRing = 32;  // field samples kept (one per heading update: 0.64 s at 20 ms)

using V = std::array<double, 3>;

struct Config {
  double prior = 2.0;        // s (rad/s)²: λ, the zero prior's weight; 0 = off (h stays zero)
  double window = 0.04;      // s: T, the finite difference's length
  double min_rate = 0.3;     // rad/s: windows whose mean rate is below are not used
  double max_rate = 3.0;     // rad/s: nor those above (latency errors grow with the rate)
  double speed_scale = 0.2;  // m/s: a window's weight is divided by 1 + (v / speed_scale)²; 0 = off
};

struct Estimator {
  std::array<double, kRing> t;      // s: time of each kept field sample
  std::array<V, kRing> m;           // uT, body: the field (raw: the offset included)
  std::array<double, kRing> speed;  // m/s: peak speed since the previous kept sample
  int head, n;
  int old;         // samples back to the window's first sample; −1 if none is old enough
  double info[6];  // Σ w [ω×]ᵀ[ω×], upper triangle (xx, xy, xz, yy, yz, zz), s (rad/s)²
  V rhs;           // Σ w [ω×]ᵀ y, s (rad/s) uT/s
  V h;             // uT, body: the estimate
  double used;     // s: weighted seconds of windows used

  // The newest field sample (uT, body) at time now (s), with the peak speed (m/s) since the previous one.
  // Returns the length (s) of the window it closes, or a negative value if no kept sample is old enough.
  double push(const Config &c, double now, const V &field, double peak_speed) {
    head = (head + 1) % kRing;
    n = n < kRing ? n + 1 : kRing;
    t[at(0)] = now;
    m[at(0)] = field;
    speed[at(0)] = peak_speed;
    old = -1;
    for (int i = 1; i < n; ++i) {
      const double age = now - t[at(i)];
      if (age >= c.window - 1e-9) {
        old = i;
        return age;
      }
    }
    return -1.0;
  }

  // The window closed by the last push: wbar (rad/s, body) the mean rate over the body's motion it saw,
  // seconds (s) its weight before the speed's. Updates the estimate.
  void add(const Config &c, const V &wbar, double seconds) {
    if (old < 0 || !(c.prior > 0.0) || !(seconds > 0.0)) return;
    const double rate = std::sqrt(dot(wbar, wbar));
    if (!(rate >= c.min_rate) || !(rate <= c.max_rate)) return;
    const V &m1 = m[at(0)];
    const V &m0 = m[at(old)];
    const double T = t[at(0)] - t[at(old)];
    if (!(T > 0.0)) return;
    double w = seconds;
    if (c.speed_scale > 0.0) {
      double peak = 0.0;
      for (int i = 0; i < old; ++i) peak = std::fmax(peak, speed[at(i)]);
      const double s = peak / c.speed_scale;
      w /= 1.0 + s * s;
    }
    const V mc{0.5 * (m0[0] + m1[0]), 0.5 * (m0[1] + m1[1]), 0.5 * (m0[2] + m1[2])};
    const V wxm = cross(wbar, mc);
    const V y{(m1[0] - m0[0]) / T + wxm[0], (m1[1] - m0[1]) / T + wxm[1], (m1[2] - m0[2]) / T + wxm[2]};
    const V r = cross(y, wbar);
    if (!std::isfinite(r[0] + r[1] + r[2]) || !std::isfinite(w)) return;
    const double w2 = rate * rate;
    info[0] += w * (w2 - wbar[0] * wbar[0]);
    info[1] -= w * wbar[0] * wbar[1];
    info[2] -= w * wbar[0] * wbar[2];
    info[3] += w * (w2 - wbar[1] * wbar[1]);
    info[4] -= w * wbar[1] * wbar[2];
    info[5] += w * (w2 - wbar[2] * wbar[2]);
    for (std::size_t i = 0; i < 3; ++i) rhs[i] += w * r[i];
    used += w;
    solve(c.prior);
  }

 private:
  std::size_t at(int back) const { return static_cast<std::size_t>((head - back + kRing) % kRing); }
  static double dot(const V &a, const V &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  static V cross(const V &a, const V &b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  }

  // h = (info + λ I)⁻¹ rhs by the adjugate (symmetric positive definite for λ > 0); kept if not finite.
  void solve(double lambda) {
    const double a = info[0] + lambda, b = info[1], c = info[2], d = info[3] + lambda, e = info[4],
                 f = info[5] + lambda;
    const double A = d * f - e * e, B = c * e - b * f, C = b * e - c * d;
    const double det = a * A + b * B + c * C;
    if (!(det > 0.0) || !std::isfinite(det)) return;
    const double D = a * f - c * c, E = b * c - a * e, F = a * d - b * b;
    const V x{(A * rhs[0] + B * rhs[1] + C * rhs[2]) / det, (B * rhs[0] + D * rhs[1] + E * rhs[2]) / det,
              (C * rhs[0] + E * rhs[1] + F * rhs[2]) / det};
    if (std::isfinite(x[0] + x[1] + x[2])) h = x;
  }
};

}  // namespace robust_hard_iron
