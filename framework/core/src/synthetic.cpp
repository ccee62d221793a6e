#include <attitude/core/synthetic.hpp>

#include <cmath>
#include <random>

namespace attitude {
namespace {

Quat exp_body(const Vec3 &r) {
  const double a = r.norm();
  if (a < 1e-15) return Quat::Identity();
  return Quat(Eigen::AngleAxisd(a, r / a));
}

}  // namespace

Recording synthesize(const SyntheticSpec &spec) {
  std::vector<RateSegment> segs = spec.segments;
  if (segs.empty()) segs.push_back({spec.duration_s, Vec3::Zero()});
  double total = 0;
  for (const auto &s : segs) total += s.duration_s;
  const auto n = static_cast<std::size_t>(std::floor(total * spec.rate_hz + 1e-9)) + 1;
  const double dt = 1.0 / spec.rate_hz;

  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  auto noise = [&](double sd) { return sd > 0 ? Vec3(sd * nd(rng), sd * nd(rng), sd * nd(rng)) : Vec3::Zero(); };

  Recording r;
  r.name = "synthetic";
  r.source = "synthetic";
  r.rate_hz = spec.rate_hz;
  r.samples.reserve(n);
  r.truth.reserve(n);
  Quat q = spec.q0.normalized();
  std::size_t seg = 0;
  double seg_end = segs[0].duration_s;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    Vec3 omega = Vec3::Zero();
    if (k > 0) {
      // Rate over (t - dt, t]: the segment holding the interval's midpoint.
      const double mid = t - 0.5 * dt;
      while (seg + 1 < segs.size() && mid > seg_end) seg_end += segs[++seg].duration_s;
      omega = segs[seg].omega_body;
      q = (q * exp_body(omega * dt)).normalized();
    }
    att_sample s = make_sample(static_cast<int64_t>(std::llround(t * 1e9)));
    s.valid = ATT_S_GYRO | ATT_S_ACCEL | (spec.with_mag ? uint32_t{ATT_S_MAG} : 0u);
    const Vec3 g = omega + spec.gyro_bias + noise(spec.gyro_noise);
    Vec3 f_world = spec.gravity_world;
    if (spec.external_accel) f_world += spec.external_accel(t);
    Vec3 m_world = spec.mag_world;
    if (spec.mag_disturbance) m_world += spec.mag_disturbance(t);
    const Vec3 a = q.conjugate() * f_world + noise(spec.accel_noise);
    const Vec3 m = q.conjugate() * m_world + noise(spec.mag_noise);
    s.gyro = to_att(g);
    s.accel = to_att(a);
    s.mag = to_att(m);
    r.samples.push_back(s);
    r.truth.push_back(q);
  }
  r.score_mask.assign(n, 1);
  return r;
}

}  // namespace attitude
