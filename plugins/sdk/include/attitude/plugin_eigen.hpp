// attitude/plugin_eigen.hpp: Eigen helpers for filter plugins that write their algebra as matrices.
// Header-only; a plugin that includes it links Eigen (attitude_add_plugin(... LINK Eigen3::Eigen)). Every
// function is fixed-size and allocation-free (safe under EIGEN_NO_MALLOC). Conventions as in
// attitude/plugin_math.hpp: Hamilton product, scalar first, q = [w, u] = q_world_from_body.
//
//   ev / pv          pm::V3 <-> Eigen 3-vector;   vec4 / quat   pm::Q <-> Eigen 4-vector [w, x, y, z]
//   skew(v)          [v]×, so that skew(a) b = a × b
//   right_matrix(p)  C(p): q ⊗ p = C(p) q            left_matrix(q)  L(q): q ⊗ p = L(q) p
//   xi(q)            Ξ(q) = [−uᵀ; w I + [u]×]: q ⊗ [0, v] = Ξ(q) v  (4×3)
//   psi(q)           Ψ(q) = [−uᵀ; w I − [u]×]: [0, v] ⊗ q = Ψ(q) v  (4×3)
//   ned_from_enu()   the permutation matrix taking ENU coordinates to NED ones
//   cov_to_enu / cov_from_enu   a world-frame 3×3 covariance (row-major, as att_init_info.cov0 and
//                    att_output.cov) in the host's frame <-> ENU
#ifndef ATTITUDE_PLUGIN_EIGEN_HPP
#define ATTITUDE_PLUGIN_EIGEN_HPP

#include <Eigen/Core>
#include <attitude/plugin_frame.hpp>
#include <attitude/plugin_math.hpp>

namespace attitude::pe {

using Vec3 = Eigen::Matrix<double, 3, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Mat43 = Eigen::Matrix<double, 4, 3>;
using Mat34 = Eigen::Matrix<double, 3, 4>;
using Mat3Row = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;  // the ABI's 3×3 layout

inline Vec3 ev(const pm::V3 &v) {
  return Vec3(v.x, v.y, v.z);
}
inline pm::V3 pv(const Vec3 &v) {
  return {v[0], v[1], v[2]};
}
inline Vec4 vec4(const pm::Q &q) {
  return Vec4(q.w, q.x, q.y, q.z);
}
inline pm::Q quat(const Vec4 &v) {
  return {v[0], v[1], v[2], v[3]};
}

inline Mat3 skew(const Vec3 &v) {
  Mat3 m;
  m << 0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0;
  return m;
}
// q ⊗ p = C(p) q.
inline Mat4 right_matrix(const pm::Q &p) {
  Mat4 m;
  m << p.w, -p.x, -p.y, -p.z,  //
      p.x, p.w, p.z, -p.y,     //
      p.y, -p.z, p.w, p.x,     //
      p.z, p.y, -p.x, p.w;
  return m;
}
// q ⊗ p = L(q) p.
inline Mat4 left_matrix(const pm::Q &q) {
  Mat4 m;
  m << q.w, -q.x, -q.y, -q.z,  //
      q.x, q.w, -q.z, q.y,     //
      q.y, q.z, q.w, -q.x,     //
      q.z, -q.y, q.x, q.w;
  return m;
}
// q ⊗ [0, v] = Ξ(q) v.
inline Mat43 xi(const pm::Q &q) {
  Mat43 m;
  m << -q.x, -q.y, -q.z,  //
      q.w, -q.z, q.y,     //
      q.z, q.w, -q.x,     //
      -q.y, q.x, q.w;
  return m;
}
// [0, v] ⊗ q = Ψ(q) v.
inline Mat43 psi(const pm::Q &q) {
  Mat43 m;
  m << -q.x, -q.y, -q.z,  //
      q.w, q.z, -q.y,     //
      -q.z, q.w, q.x,     //
      q.y, -q.x, q.w;
  return m;
}

// v_ned = ned_from_enu() v_enu (x and y swapped, z negated).
inline Mat3 ned_from_enu() {
  Mat3 m;
  m << 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0;
  return m;
}
// A world-frame attitude-error covariance in the host's frame -> ENU, and back.
inline Mat3 cov_to_enu(const sdk::WorldFrame &w, const Mat3 &c) {
  return w.ned() ? Mat3(ned_from_enu().transpose() * c * ned_from_enu()) : c;
}
inline Mat3 cov_from_enu(const sdk::WorldFrame &w, const Mat3 &c) {
  return w.ned() ? Mat3(ned_from_enu() * c * ned_from_enu().transpose()) : c;
}

}  // namespace attitude::pe

#endif  // ATTITUDE_PLUGIN_EIGEN_HPP
