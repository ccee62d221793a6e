// SPDX-License-Identifier: MIT
// attitude/plugin_math.hpp: small, allocation-free quaternion and vector helpers for filter plugins.
// Header-only, double precision, no dependency beyond the standard library. Conventions as in attitude/plugin.h:
// Hamilton product, scalar first, q = q_world_from_body so that v_world = R(q) v_body.
#ifndef ATTITUDE_PLUGIN_MATH_HPP
#define ATTITUDE_PLUGIN_MATH_HPP

#include <attitude/plugin.h>

#include <algorithm>
#include <cmath>

namespace attitude::pm {

struct V3 {
  double x = 0.0, y = 0.0, z = 0.0;
};
struct Q {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};

inline V3 v3(const att_vec3 &v) { return {v.x, v.y, v.z}; }
inline att_vec3 to_att(const V3 &v) { return {v.x, v.y, v.z}; }
inline Q q4(const att_quat &q) { return {q.w, q.x, q.y, q.z}; }
inline att_quat to_att(const Q &q) { return {q.w, q.x, q.y, q.z}; }

inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
inline V3 operator*(double k, V3 a) { return {k * a.x, k * a.y, k * a.z}; }
inline V3 operator*(V3 a, double k) { return {k * a.x, k * a.y, k * a.z}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double norm(V3 a) { return std::sqrt(dot(a, a)); }
inline V3 normalized(V3 a) {
  const double n = norm(a);
  return n > 0.0 ? (1.0 / n) * a : a;
}
inline bool finite(V3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

inline Q operator*(Q a, Q b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
inline Q operator+(Q a, Q b) { return {a.w + b.w, a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Q operator-(Q a, Q b) { return {a.w - b.w, a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Q operator*(double k, Q a) { return {k * a.w, k * a.x, k * a.y, k * a.z}; }
inline Q conj(Q q) { return {q.w, -q.x, -q.y, -q.z}; }
inline double dot(Q a, Q b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }
inline double norm(Q q) { return std::sqrt(dot(q, q)); }
inline bool finite(Q q) { return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z); }
// Unit quaternion; identity if q is zero or non-finite (so a filter's state can never become NaN).
inline Q normalized(Q q) {
  const double n = norm(q);
  if (!(n > 1e-300) || !std::isfinite(n)) return Q{};
  return (1.0 / n) * q;
}
inline Q pure(V3 v) { return {0.0, v.x, v.y, v.z}; }
inline V3 vec(Q q) { return {q.x, q.y, q.z}; }

// R(q) v: body -> world.
inline V3 rotate(Q q, V3 v) {
  const V3 u{q.x, q.y, q.z};
  const V3 t = 2.0 * cross(u, v);
  return v + q.w * t + cross(u, t);
}
// R(q)^T v: world -> body.
inline V3 rotate_inv(Q q, V3 v) { return rotate(conj(q), v); }

// exp of a rotation vector: the rotation by |r| about r/|r|.
inline Q exp_rotvec(V3 r) {
  const double a = norm(r);
  if (a < 1e-8) {  // series to 4th order keeps the result unit to rounding
    const double a2 = a * a;
    const double c = 1.0 - a2 / 8.0, k = 0.5 - a2 / 48.0;
    return normalized({c, k * r.x, k * r.y, k * r.z});
  }
  const double k = std::sin(0.5 * a) / a;
  return {std::cos(0.5 * a), k * r.x, k * r.y, k * r.z};
}
// Rotation vector of a unit quaternion (angle in [0, pi]).
inline V3 log_rotvec(Q q) {
  if (q.w < 0.0) q = -1.0 * q;
  const double s = norm(vec(q));
  if (s < 1e-12) return 2.0 * vec(q);
  const double ang = 2.0 * std::atan2(s, q.w);
  return (ang / s) * vec(q);
}

// Exact strapdown step: q (x) exp(omega dt / 2) for a body-frame rate held constant over dt.
inline Q integrate_exact(Q q, V3 omega, double dt) { return normalized(q * exp_rotvec(dt * omega)); }

// Rotation matrix (row-major m[r][c]) -> unit quaternion (Shepperd's method, numerically stable).
inline Q from_matrix(const double m[3][3]) {
  const double tr = m[0][0] + m[1][1] + m[2][2];
  Q q;
  if (tr > 0.0) {
    const double s = 2.0 * std::sqrt(1.0 + tr);
    q = {0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s};
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]);
    q = {(m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s};
  } else if (m[1][1] > m[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]);
    q = {(m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]);
    q = {(m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s};
  }
  if (q.w < 0.0) q = -1.0 * q;
  return normalized(q);
}

// q_world_from_body whose rows of R(q) are the given world axes expressed in the body frame.
inline Q from_world_axes(V3 wx, V3 wy, V3 wz) {
  const double m[3][3] = {{wx.x, wx.y, wx.z}, {wy.x, wy.y, wy.z}, {wz.x, wz.y, wz.z}};
  return from_matrix(m);
}

// Single-frame attitude from one accelerometer and one magnetometer reading (TRIAD with gravity as the
// exact vector): u = a/|a| (up), e = (m x a)/|m x a| (east), n = u x e (north); ENU rows [e; n; u],
// NED rows [n; e; -u]. Returns false (q untouched) if a or m is unusable or they are parallel.
inline bool triad(V3 a, V3 m, uint32_t world_frame, Q &q) {
  const double na = norm(a);
  const V3 ma = cross(m, a);
  const double nma = norm(ma);
  if (!(na > 1e-12) || !(nma > 1e-12 * na * (norm(m) + 1e-300)) || !std::isfinite(na) || !std::isfinite(nma))
    return false;
  const V3 u = (1.0 / na) * a, e = (1.0 / nma) * ma, n = cross(u, e);
  q = world_frame == ATT_FRAME_NED ? from_world_axes(n, e, -u) : from_world_axes(e, n, u);
  return true;
}

// Tilt-only attitude from one accelerometer reading: the smallest rotation taking the measured up
// direction to the world up axis (the yaw is therefore arbitrary but deterministic).
inline bool tilt(V3 a, uint32_t world_frame, Q &q) {
  const double na = norm(a);
  if (!(na > 1e-12) || !std::isfinite(na)) return false;
  const V3 u = (1.0 / na) * a;
  const V3 up = world_frame == ATT_FRAME_NED ? V3{0.0, 0.0, -1.0} : V3{0.0, 0.0, 1.0};
  const V3 c = cross(u, up);
  const double d = dot(u, up);
  if (d < -1.0 + 1e-12) {
    q = {0.0, 1.0, 0.0, 0.0};
    return true;
  }
  q = normalized({1.0 + d, c.x, c.y, c.z});
  return true;
}

// The first attitude from one sample, the start every self-initialising filter shares: TRIAD from the
// accelerometer and magnetometer when both are usable, else the tilt from the accelerometer alone when
// the sample carries no magnetometer at all (an IMU stream; a flagged but unusable magnetometer waits for
// a better sample). `acc_ok`, `mag_ok` say which vectors the filter found usable. Returns false (q
// untouched) when neither applies.
inline bool first_attitude(const att_sample &r, bool acc_ok, bool mag_ok, uint32_t world_frame, Q &q) {
  if (acc_ok && mag_ok) return triad(v3(r.accel), v3(r.mag), world_frame, q);
  if (acc_ok && !(r.valid & ATT_S_MAG)) return tilt(v3(r.accel), world_frame, q);
  return false;
}

// The unit earth-field direction [0, cos(dip), -sin(dip)] (ENU: magnetic north horizontal, the field
// pointing down by the dip) with the dip the accelerometer a and magnetometer m show: sin(dip) = -â·m̂.
// It does not depend on any attitude estimate.
inline V3 dip_reference(V3 a, V3 m) {
  const double s = std::clamp(-dot(normalized(a), normalized(m)), -1.0, 1.0);  // sin(dip)
  return {0.0, std::sqrt(1.0 - s * s), -s};
}

// The world-frame "up" unit vector and the rotation taking ENU coordinates to NED ones.
inline V3 world_up(uint32_t world_frame) {
  return world_frame == ATT_FRAME_NED ? V3{0.0, 0.0, -1.0} : V3{0.0, 0.0, 1.0};
}
inline Q q_ned_from_enu() {
  const double h = std::sqrt(0.5);
  return {0.0, h, h, 0.0};
}

}  // namespace attitude::pm

#endif  // ATTITUDE_PLUGIN_MATH_HPP
