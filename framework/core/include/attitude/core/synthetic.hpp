// Synthetic IMU recordings with exactly known attitude, for tests and examples.
//
// The attitude follows piecewise-constant body rates: within each segment the body turns at a constant
// rate omega_body, so q(t) = q0 (x) exp(omega_body (t - t_segment) / 2) exactly. Sample k (time k/rate)
// reports the rate of the interval (t_{k-1}, t_k] (the convention every plugin integrates with), the
// specific force R(q)^T (g_world + a_ext(t)) and the field R(q)^T (m_world + m_dist(t)), plus seeded white
// Gaussian noise and a constant gyro bias. Ground truth is the exact attitude at each sample time.
#pragma once

#include <attitude/core/recording.hpp>

#include <cstdint>
#include <functional>
#include <vector>

namespace attitude {

struct RateSegment {
  double duration_s;
  Vec3 omega_body;  // rad/s
};

struct SyntheticSpec {
  double rate_hz = 100.0;
  Quat q0 = Quat::Identity();             // attitude at t = 0
  std::vector<RateSegment> segments;      // empty = static for duration_s
  double duration_s = 60.0;               // used when segments is empty
  Vec3 gravity_world{0.0, 0.0, 9.80665};  // specific force at rest, ENU (up)
  Vec3 mag_world{0.0, 22.78236, -41.17301};  // uT, ENU (Grenoble 2016, magnetic north)
  double gyro_noise = 0.0;   // rad/s, std per axis
  double accel_noise = 0.0;  // m/s^2
  double mag_noise = 0.0;    // uT
  Vec3 gyro_bias{0.0, 0.0, 0.0};  // rad/s, added to every gyro sample
  std::function<Vec3(double)> external_accel;  // world frame, m/s^2, added to gravity (optional)
  std::function<Vec3(double)> mag_disturbance; // world frame, uT, added to the field (optional)
  uint64_t seed = 1;
  bool with_mag = true;
};

Recording synthesize(const SyntheticSpec &spec);

}  // namespace attitude
