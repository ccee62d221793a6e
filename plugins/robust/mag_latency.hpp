// Online estimate of the magnetometer's latency relative to the gyro, from the kinematics of a constant
// field alone (no attitude, no heading): in the body frame a constant world field obeys dm/dt = −ω × m. If
// the magnetometer lags by d, the measured field is m(t) = m_body(t − d), so
//   m(t) − m(t − T) = −∫_{t−T}^{t} ω(s − d) × m(s) ds
// holds at the true d and not at the others. For each candidate d_k of a grid (0, step, ..., max) the squared
// residual of this relation over a window T, normalised by (|m| T)², is accumulated in an exponentially
// weighted sum (memory τ); the estimate is the argmin with a parabolic interpolation between grid points.
// Only windows that carry information (mean |ω| above min_rate) and whose field looks homogeneous (|m| within
// norm_tol of the reference norm at both ends) are used. The gyro samples are placed at the middle of the
// propagation step they are integrated over (the sample at t_i propagates [t_{i−1}, t_i]), so that the
// estimate is the latency on the filter's own clock, the one its history undoes. Magnetometer noise enters the
// residual of every candidate alike (it adds a common term and spread, not a bias). Dependency-free and
// trivially copyable (it lives in the plugin's saved state); no allocation.
#pragma once
#include <array>
#include <cmath>

namespace robust_latency {

constexpr int kGrid = 41;   // candidate delays at most
constexpr int kRing = 256;  // samples kept (the window plus the largest delay, with margin)
static_assert((kRing & (kRing - 1)) == 0, "kRing is a power of two (at() masks the index)");

using V = std::array<double, 3>;

struct Config {
  double step = 0.005;    // s: grid spacing
  double max = 0.06;      // s: largest candidate
  double memory = 30.0;   // s: time constant of the exponential forgetting
  double window = 0.05;   // s: T, length of the finite difference of the field
  double min_rate = 0.5;  // rad/s: mean |ω| over the window below which it is not used
  double norm_tol = 3.0;  // uT: | |m| − ref_norm | above which it is not used; 0 = no check
  double min_info = 2.0;  // s: weight (seconds of used windows) before the estimate is valid
  double every = 0.0;     // s: a usable window is evaluated at most this often, weighted by the usable
                          // time since the last one; 0 = every magnetometer sample
};

struct Estimator {
  std::array<double, kRing> t;   // s: time the gyro sample is attributed to (middle of its step)
  std::array<double, kRing> tm;  // s: time of the magnetometer sample (the sample's time)
  std::array<V, kRing> w;        // rad/s, body: bias-corrected rate
  std::array<double, kRing> wn;  // rad/s: |w|
  std::array<V, kRing> m;        // uT, body: field (valid where has_m)
  std::array<unsigned char, kRing> has_m;
  std::array<double, kGrid> cost;
  double info;  // s: exponentially weighted seconds of used windows
  bool ready;   // info has reached min_info once (the argmin stands until new windows move it)
  double now;
  int head, n;
  int ordered;                     // newest samples whose gyro times t do not decrease (all of them in practice)
  double since;                    // s: usable time since the last evaluated window
  double last_dt, memory_of_f, f;  // the forgetting factor f of step last_dt and memory memory_of_f

  static int candidates(const Config &c) {
    if (!(c.step > 0.0) || !(c.max >= 0.0)) return 1;
    const int k = static_cast<int>(std::floor(c.max / c.step + 1e-9)) + 1;
    return k < 1 ? 1 : (k > kGrid ? kGrid : k);
  }

  void reset() { *this = Estimator{}; }

  // One sample: its step length dt (s, > 0), the bias-corrected rate of the step, the field if measured
  // (nullptr otherwise) and the reference norm (uT; ≤ 0 if unknown).
  void add(const Config &c, double dt, const V &rate, const V *field, double ref_norm) {
    if (!(dt > 0.0) || !std::isfinite(dt)) return;
    now += dt;
    head = (head + 1) % kRing;
    n = n < kRing ? n + 1 : kRing;
    const auto h = static_cast<std::size_t>(head);
    t[h] = now - 0.5 * dt;
    ordered = (n > 1 && t[h] >= t[at(1)]) ? (ordered < kRing ? ordered + 1 : kRing) : 1;
    tm[h] = now;
    w[h] = rate;
    wn[h] = norm(rate);
    has_m[h] = field != nullptr;
    if (field) m[h] = *field;
    if (!(dt == last_dt && c.memory == memory_of_f)) {
      f = c.memory > 0.0 ? std::exp(-dt / c.memory) : 0.0;
      last_dt = dt;
      memory_of_f = c.memory;
    }
    const int K = candidates(c);
    for (int k = 0; k < K; ++k) cost[static_cast<std::size_t>(k)] *= f;
    info *= f;
    if (field && use_window(c, dt, ref_norm)) return;
    since = 0.0;
  }

  // The estimate (s), or `fallback` until min_info seconds of windows have been used.
  double estimate(const Config &c, double fallback) const {
    if (!ready || !(info > 0.0)) return fallback;
    const int K = candidates(c);
    int best = 0;
    for (int k = 1; k < K; ++k)
      if (cost[static_cast<std::size_t>(k)] < cost[static_cast<std::size_t>(best)]) best = k;
    double d = best * c.step;
    if (best > 0 && best < K - 1) {
      const double a = cost[static_cast<std::size_t>(best - 1)], b = cost[static_cast<std::size_t>(best)],
                   e = cost[static_cast<std::size_t>(best + 1)];
      const double den = a - 2.0 * b + e;
      if (den > 0.0) d += 0.5 * (a - e) / den * c.step;
    }
    return d;
  }

 private:
  static V cross(const V &a, const V &b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  }
  static double norm(const V &a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
  std::size_t at(int i) const { return static_cast<std::size_t>((head - i) & (kRing - 1)); }  // i = 0: newest

  // The rate at time s, linearly interpolated between the gyro samples; false outside the history.
  bool rate_at(double s, int from, V &out) const {
    for (int i = from; i + 1 < n; ++i) {
      const std::size_t a = at(i + 1), b = at(i);
      if (t[a] <= s && s <= t[b]) {
        const double u = t[b] > t[a] ? (s - t[a]) / (t[b] - t[a]) : 0.0;
        for (int j = 0; j < 3; ++j) out[static_cast<std::size_t>(j)] = w[a][j] + u * (w[b][j] - w[a][j]);
        return true;
      }
    }
    return false;
  }

  // e_k = |m(t) − m(t − T) + Σ_i h_i ω(s_i − d_k) × m̄_i|² scale for each candidate d_k (trapezoid over the
  // magnetometer intervals i < j0: h_i their length, m̄_i their mean field, s_i their middle); false when the
  // gyro history does not reach back to some s_i − d_k (the window is then not used).
  bool residuals(const Config &c, int K, int j0, const V &dm, double scale, std::array<double, kGrid> &e) const {
    for (int k = 0; k < K; ++k) {
      const double d = k * c.step;
      V r = dm;
      for (int i = 0; i < j0; ++i) {
        const std::size_t b = at(i), a = at(i + 1);
        const double h = tm[b] - tm[a], s = 0.5 * (tm[a] + tm[b]) - d;
        V wr;
        if (!rate_at(std::fmin(s, t[at(0)]), i > 0 ? i - 1 : 0, wr)) return false;
        const V mm = {0.5 * (m[a][0] + m[b][0]), 0.5 * (m[a][1] + m[b][1]), 0.5 * (m[a][2] + m[b][2])};
        const V x = cross(wr, mm);
        for (int j = 0; j < 3; ++j) r[static_cast<std::size_t>(j)] += h * x[static_cast<std::size_t>(j)];
      }
      e[static_cast<std::size_t>(k)] = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) * scale;
    }
    return true;
  }

  // The same sums, bitwise, when the gyro times are in order (t non-increasing with the age index): the
  // interval rate_at() finds for (i, k) is then the first one from max(i − 1, 0) whose older end is at or
  // before the time looked up, and that index never decreases with k (earlier times) nor with i (earlier
  // intervals), so one pointer per candidate walks the history once instead of a search per (i, k).
  bool residuals_ordered(const Config &c, int K, int j0, const V &dm, double scale,
                         std::array<double, kGrid> &e) const {
    std::array<V, kGrid> r;
    std::array<int, kGrid> ptr{};
    std::array<double, kGrid> dk;  // the candidates' delays
    for (int k = 0; k < K; ++k) {
      r[static_cast<std::size_t>(k)] = dm;
      dk[static_cast<std::size_t>(k)] = k * c.step;
    }
    const double t0 = t[at(0)];
    for (int i = 0; i < j0; ++i) {
      const std::size_t b = at(i), a = at(i + 1);
      const double h = tm[b] - tm[a], mid = 0.5 * (tm[a] + tm[b]);
      const V mm = {0.5 * (m[a][0] + m[b][0]), 0.5 * (m[a][1] + m[b][1]), 0.5 * (m[a][2] + m[b][2])};
      const int from = i > 0 ? i - 1 : 0;
      for (int k = 0; k < K; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        const double sk = mid - dk[kk], s = sk < t0 ? sk : t0;  // fmin: neither is NaN
        int q = ptr[kk] > from ? ptr[kk] : from;
        while (q + 1 < n && t[at(q + 1)] > s) ++q;
        if (q + 1 >= n) return false;
        ptr[kk] = q;
        const std::size_t ia = at(q + 1), ib = at(q);
        if (!(s <= t[ib])) return false;
        const double u = t[ib] > t[ia] ? (s - t[ia]) / (t[ib] - t[ia]) : 0.0;
        V wr;
        for (int j = 0; j < 3; ++j) wr[static_cast<std::size_t>(j)] = w[ia][j] + u * (w[ib][j] - w[ia][j]);
        const V x = cross(wr, mm);
        for (int j = 0; j < 3; ++j) r[kk][static_cast<std::size_t>(j)] += h * x[static_cast<std::size_t>(j)];
      }
    }
    for (int k = 0; k < K; ++k) {
      const V &rk = r[static_cast<std::size_t>(k)];
      e[static_cast<std::size_t>(k)] = (rk[0] * rk[0] + rk[1] * rk[1] + rk[2] * rk[2]) * scale;
    }
    return true;
  }

  // false when the newest window cannot be used (then the usable time since the last evaluation is dropped).
  bool use_window(const Config &c, double dt, double ref_norm) {
    // The oldest end: the first sample at least T before the newest, every sample in between with a field.
    int j0 = -1;
    for (int i = 1; i < n; ++i) {
      if (!has_m[at(i)]) return false;
      if (tm[at(0)] - tm[at(i)] >= c.window - 1e-9) {
        j0 = i;
        break;
      }
    }
    if (j0 < 1) return false;
    const V &m1 = m[at(0)], &m0 = m[at(j0)];
    const double n1 = norm(m1), n0 = norm(m0);
    if (!(n1 > 0.0) || !(n0 > 0.0)) return false;
    if (c.norm_tol > 0.0 && ref_norm > 0.0 &&
        (std::fabs(n1 - ref_norm) > c.norm_tol || std::fabs(n0 - ref_norm) > c.norm_tol))
      return false;
    double mean_rate = 0.0, T = 0.0;
    for (int i = 0; i < j0; ++i) {
      const double h = tm[at(i)] - tm[at(i + 1)];
      mean_rate += h * wn[at(i)];
      T += h;
    }
    if (!(T > 0.0) || mean_rate / T < c.min_rate) return false;
    since += dt;
    if (since + 0.5 * dt < c.every) return true;  // represented by a later evaluation
    const V dm = {m1[0] - m0[0], m1[1] - m0[1], m1[2] - m0[2]};
    const double scale = 1.0 / (0.25 * (n0 + n1) * (n0 + n1) * T * T);
    const int K = candidates(c);
    std::array<double, kGrid> e{};
    if (ordered >= n) {
      if (!residuals_ordered(c, K, j0, dm, scale, e)) return false;
    } else {
      if (!residuals(c, K, j0, dm, scale, e)) return false;
    }
    for (int k = 0; k < K; ++k) cost[static_cast<std::size_t>(k)] += since * e[static_cast<std::size_t>(k)];
    info += since;
    since = 0.0;
    if (info >= c.min_info) ready = true;
    return true;
  }
};

}  // namespace robust_latency
