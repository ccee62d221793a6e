// Quaternion and rotation helpers of the framework (Eigen-based).
//
// Conventions (see attitude/plugin.h): Hamilton, scalar first, q = q_world_from_body, v_world = R(q) v_body.
// Eigen::Quaterniond follows the same Hamilton product; note that its constructor takes (w, x, y, z) but
// coeffs() are stored (x, y, z, w).
#pragma once

#include <attitude/plugin.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace attitude {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
using Mat3 = Eigen::Matrix3d;

inline Quat to_quat(const att_quat &q) { return Quat(q.w, q.x, q.y, q.z); }
inline att_quat to_att(const Quat &q) { return {q.w(), q.x(), q.y(), q.z()}; }
inline Vec3 to_vec(const att_vec3 &v) { return Vec3(v.x, v.y, v.z); }
inline att_vec3 to_att(const Vec3 &v) { return {v.x(), v.y(), v.z()}; }

// A quaternion with NaN components: "no value" (e.g. an occluded ground-truth frame).
Quat nan_quat();
bool is_finite(const Quat &q);
// Finite and |q| within `tol` of 1.
bool is_unit(const Quat &q, double tol = 1e-6);

// Yaw, pitch, roll in rad from the ZYX (Tait-Bryan, MATLAB quat2angle default) decomposition of R(q):
// R = Rz(yaw) Ry(pitch) Rx(roll). q need not be normalised.
struct Euler {
  double yaw, pitch, roll;
};
Euler euler_zyx(const Quat &q);
Quat from_euler_zyx(double yaw, double pitch, double roll);

// Wraps an angle to (-pi, pi].
double wrap_pi(double a);

// Quaternion angle difference (the seed paper's QAD), rad in [0, pi]: acos(2 <q1, q2>^2 - 1), the angle of
// the rotation between the two attitudes. Both quaternions are normalised first.
double qad(const Quat &q1, const Quat &q2);
// The QAD against q2 scaled to the norm n2: acos(2 n2^2 <q1, q2>^2 - 1), q1 and q2 normalised first (the
// smartphone benchmark's reference scoring a non-unit truth; see Recording::truth_norm). n2 = 1 is qad().
double qad_scaled(const Quat &q1, const Quat &q2, double n2);

// BROAD's decomposition of the earth-frame error q_err = q_est (x) conj(q_gt), rad:
// total = 2 acos|w|, heading = 2 atan|z/w|, inclination = 2 acos sqrt(w^2 + z^2).
struct BroadError {
  double total, heading, inclination;
};
BroadError broad_error(const Quat &q_est, const Quat &q_gt);

// Spherical linear interpolation from a (u = 0) to b (u = 1) along the shorter arc.
Quat slerp(const Quat &a, const Quat &b, double u);

// Rotation of `angle` rad about the world z axis.
Quat rot_z(double angle);

}  // namespace attitude
