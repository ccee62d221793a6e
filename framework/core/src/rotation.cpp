#include <attitude/core/rotation.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace attitude {

Quat nan_quat() {
  const double n = std::numeric_limits<double>::quiet_NaN();
  return Quat(n, n, n, n);
}

bool is_finite(const Quat &q) {
  return std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z());
}

bool is_unit(const Quat &q, double tol) { return is_finite(q) && std::fabs(q.norm() - 1.0) <= tol; }

Euler euler_zyx(const Quat &qin) {
  const Quat q = qin.normalized();
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double s = std::clamp(-2.0 * (x * z - w * y), -1.0, 1.0);
  return {std::atan2(2.0 * (x * y + w * z), w * w + x * x - y * y - z * z), std::asin(s),
          std::atan2(2.0 * (y * z + w * x), w * w - x * x - y * y + z * z)};
}

Quat from_euler_zyx(double yaw, double pitch, double roll) {
  return Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
              Eigen::AngleAxisd(roll, Vec3::UnitX()));
}

double wrap_pi(double a) {
  const double two_pi = 2.0 * M_PI;
  double r = std::fmod(a, two_pi);
  if (r <= -M_PI) r += two_pi;
  if (r > M_PI) r -= two_pi;
  return r;
}

double qad(const Quat &q1, const Quat &q2) { return qad_scaled(q1, q2, 1.0); }

double qad_scaled(const Quat &q1, const Quat &q2, double n2) {
  const double d = n2 * q1.normalized().dot(q2.normalized());
  return std::acos(std::clamp(2.0 * d * d - 1.0, -1.0, 1.0));
}

BroadError broad_error(const Quat &q_est, const Quat &q_gt) {
  const Quat e = q_est.normalized() * q_gt.normalized().conjugate();
  const double w = e.w(), z = e.z();
  const double aw = std::min(1.0, std::fabs(w));
  const double heading = (aw == 0.0) ? M_PI : 2.0 * std::atan(std::fabs(z / w));
  return {2.0 * std::acos(aw), heading, 2.0 * std::acos(std::min(1.0, std::sqrt(w * w + z * z)))};
}

Quat slerp(const Quat &a, const Quat &b, double u) { return a.normalized().slerp(u, b.normalized()); }

Quat rot_z(double angle) { return Quat(Eigen::AngleAxisd(angle, Vec3::UnitZ())); }

}  // namespace attitude
