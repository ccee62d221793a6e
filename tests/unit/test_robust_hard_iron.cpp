// robust's online hard-iron estimate (plugins/robust/hard_iron.hpp) on synthetic rotations with a known
// body-frame offset, and its effect on the filter's heading through the ABI.
#include <Eigen/Dense>
#include <attitude/core/synthetic.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "../../plugins/robust/hard_iron.hpp"
#include "support.hpp"

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;

using HI = robust_hard_iron::Estimator;
robust_hard_iron::V arr(const Vec3 &v) {
  return {v.x(), v.y(), v.z()};
}
Vec3 vec(const robust_hard_iron::V &v) {
  return {v[0], v[1], v[2]};
}

// Feeds the estimator as the filter does: a field sample every `every` seconds (body field of the constant
// world field `world` turned by R(t), plus the offset h and uniform noise of σ `noise` uT), the window's mean
// rate the exact rotation between its two samples divided by its length, each window weighted by `every`.
// R(t) is integrated on a fine grid (q̇ = ½ q ⊗ ω).
std::unique_ptr<HI> run_estimator(const robust_hard_iron::Config &c, const std::function<Vec3(double)> &rate,
                                  const Vec3 &h, double noise, double duration, double speed = 0.0) {
  const Vec3 world(0.0, 20.0, -40.0);
  const double fine = 1e-4, every = 0.02;
  const int per = static_cast<int>(std::lround(every / fine));
  std::uint64_t seed = 2024;
  auto uniform = [&seed, noise]() {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return noise * std::sqrt(12.0) * (static_cast<double>(seed >> 11) / 9007199254740992.0 - 0.5);
  };
  auto est = std::make_unique<HI>();
  *est = HI{};
  Quat q = Quat::Identity();
  std::vector<Quat> kept;  // attitude at each field sample, for the windows' rotations
  const int n = static_cast<int>(std::lround(duration / every));
  for (int k = 0; k <= n; ++k) {
    if (k > 0)
      for (int i = 0; i < per; ++i) {
        const Vec3 w = rate(((k - 1) * per + i + 0.5) * fine);
        if (w.norm() > 0.0) q = (q * Quat(Eigen::AngleAxisd(w.norm() * fine, w.normalized()))).normalized();
      }
    kept.push_back(q);
    const Vec3 m = q.conjugate() * world + h + Vec3(uniform(), uniform(), uniform());
    const double T = est->push(c, k * every, arr(m), speed);
    if (T > 0.0) {
      const auto back = static_cast<std::size_t>(std::lround(T / every));
      const Eigen::AngleAxisd turn(kept[kept.size() - 1 - back].conjugate() * q);
      est->add(c, arr(turn.angle() / T * turn.axis()), every);
    }
  }
  return est;
}

Vec3 tumbling(double t) {
  return {1.5 * std::sin(2.0 * kPi * 0.7 * t), 1.2 * std::cos(2.0 * kPi * 0.45 * t + 0.4),
          1.0 * std::sin(2.0 * kPi * 0.3 * t + 1.1)};
}

Mat3 info_of(const HI &e) {
  Mat3 I;
  I << e.info[0], e.info[1], e.info[2], e.info[1], e.info[3], e.info[4], e.info[2], e.info[4], e.info[5];
  return I;
}

}  // namespace

// Noise-free turns about every axis: each window's relation y = [ω̄×] h holds to the trapezoid's error, a
// fraction (ωT)²/12 of ω|B| (T = 0.04 s, |ω| up to 2 rad/s: 5e-4 of 90 uT/s, 0.05 uT/s against ω|h| ≈ 10
// uT/s), so the estimate is the regularised least squares of the exact offset, (Σ [ω̄×]ᵀ[ω̄×] + λ I)⁻¹
// Σ [ω̄×]ᵀ[ω̄×] h, to 0.03 uT (measured 0.016); with λ = 0.5 against 60 s of these turns it is within 0.05
// uT of h itself. With 0.3 uT of field noise, within 0.25 uT.
TEST_CASE("robust hard iron: turns about every axis give the offset", "[robust][hard_iron]") {
  robust_hard_iron::Config c;
  c.prior = 0.5;
  c.window = 0.04;
  c.min_rate = 0.0;
  c.max_rate = 100.0;
  const Vec3 h(3.0, -2.0, 4.0);
  const auto clean = run_estimator(c, tumbling, h, 0.0, 60.0);
  const Mat3 I = info_of(*clean);
  const Vec3 shrunk = (I + c.prior * Mat3::Identity()).ldlt().solve(I * h);
  INFO("estimate " << vec(clean->h).transpose() << ", regularised " << shrunk.transpose() << ", true "
                   << h.transpose());
  CHECK((vec(clean->h) - shrunk).norm() < 0.03);
  CHECK((vec(clean->h) - h).norm() < 0.05);
  const auto noisy = run_estimator(c, tumbling, h, 0.3, 60.0);
  INFO("with 0.3 uT of noise " << vec(noisy->h).transpose());
  CHECK((vec(noisy->h) - h).norm() < 0.25);
}

// A turn about one axis says nothing about the offset along it: turning about body z at 1 rad/s, the
// estimate's z stays exactly at the prior's zero, and x and y are the regularised least squares of a
// constant turn, 60 s / (60 s + λ) of the offset (λ = 5: 0.923), to 0.01 uT.
TEST_CASE("robust hard iron: the offset along the only turn axis keeps its prior", "[robust][hard_iron]") {
  robust_hard_iron::Config c;
  c.prior = 5.0;
  c.window = 0.04;
  const Vec3 h(3.0, -2.0, 4.0);
  const auto e = run_estimator(
      c, [](double) { return Vec3(0.0, 0.0, 1.0); }, h, 0.0, 60.0);
  INFO("estimate " << vec(e->h).transpose() << ", info " << e->info[0]);
  CHECK(e->h[2] == 0.0);
  const double k = e->info[0] / (e->info[0] + c.prior);
  CHECK(e->info[0] == Approx(60.0).margin(0.05));
  CHECK(e->h[0] == Approx(k * h.x()).margin(0.01));
  CHECK(e->h[1] == Approx(k * h.y()).margin(0.01));
}

// Window selection and weights: the rate limits keep every window out (the turn is 1 rad/s), and a window's
// weight is divided by 1 + (v / speed_scale)²: at the scale's own speed each counts half its seconds.
TEST_CASE("robust hard iron: rate limits and the speed weighting", "[robust][hard_iron]") {
  const auto turn = [](double) { return Vec3(0.6, 0.0, 0.8); };
  robust_hard_iron::Config c;
  c.speed_scale = 0.0;
  const auto full = run_estimator(c, turn, Vec3(2.0, 1.0, 0.0), 0.0, 10.0, 0.2);
  c.speed_scale = 0.2;
  const auto half = run_estimator(c, turn, Vec3(2.0, 1.0, 0.0), 0.0, 10.0, 0.2);
  REQUIRE(full->used > 9.0);
  CHECK(half->used == Approx(0.5 * full->used).epsilon(1e-12));
  c.min_rate = 1.5;
  const auto slow = run_estimator(c, turn, Vec3(2.0, 1.0, 0.0), 0.0, 10.0);
  c.min_rate = 0.0;
  c.max_rate = 0.5;
  const auto fast = run_estimator(c, turn, Vec3(2.0, 1.0, 0.0), 0.0, 10.0);
  CHECK(slow->used == 0.0);
  CHECK(fast->used == 0.0);
  CHECK(slow->h[0] == 0.0);
  c.prior = 0.0;  // off: nothing is used, the estimate stays zero
  const auto off = run_estimator(c, turn, Vec3(2.0, 1.0, 0.0), 0.0, 10.0);
  CHECK(off->used == 0.0);
}

// Through the ABI: a 9-axis device tilted 0.3 rad turns about the world vertical at 0.6 rad/s for 90 s, then
// holds still for 60 s, with a 5 uT body-frame offset that points east at the end (perpendicular to the turn
// axis, so the turn makes it observable). Held still, the uncorrected field's heading is off by
// atan(5 / 22.78) = 12.4°, and the filter's heading goes there (over the last 30 s: above 8°). The online
// estimate has learnt the offset in the turn (90 s at 0.6 rad/s: 32 s (rad/s)² against the prior's 2, so
// 94 % of it): the 6 % left, 0.3 uT, turns the heading by at most atan(0.3 / 22.78) = 0.75°; below 1°
// (measured 0.6°).
TEST_CASE("robust hard iron: the online offset removes the heading error a hard iron causes", "[robust][hard_iron]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.2, 0.3, 0.0);
  const Vec3 up_body = spec.q0.conjugate() * Vec3(0.0, 0.0, 1.0);
  spec.segments = {{90.0, 0.6 * up_body}, {60.0, Vec3::Zero()}};
  spec.gyro_noise = 0.002;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.3;
  Recording r = synthesize(spec);
  const Vec3 offset = 5.0 * (r.truth.back().conjugate() * Vec3(1.0, 0.0, 0.0));  // east at the end, body frame
  for (auto &s : r.samples) {
    s.mag.x += offset.x();
    s.mag.y += offset.y();
    s.mag.z += offset.z();
  }
  const att_init_info init = init_with_attitude(r.truth[0]);
  FilterInstance on = make_filter("robust"), off = make_filter("robust", {{"hard_iron_prior", 0.0}});
  const auto e_on = run_filter(on, r, &init);
  const auto e_off = run_filter(off, r, &init);
  auto late_heading = [&](const std::vector<Quat> &e) {
    double sum = 0.0;
    int n = 0;
    for (std::size_t k = r.size() - 3000; k < r.size(); ++k, ++n) sum += broad_error(e[k], r.truth[k]).heading * kDeg;
    return sum / n;
  };
  const double h_on = late_heading(e_on), h_off = late_heading(e_off);
  INFO("heading error over the last 30 s: hard iron off " << h_off << " deg, on " << h_on << " deg");
  CHECK(h_off > 8.0);
  CHECK(h_off < 12.5);
  CHECK(h_on < 1.0);
}
