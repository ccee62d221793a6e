// Rotation helpers against values computed by hand.
#include <attitude/core/metrics.hpp>
#include <attitude/core/rotation.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace attitude;

namespace {
constexpr double kPi = 3.14159265358979323846;
Quat axis_angle(double deg, const Vec3 &axis) { return Quat(Eigen::AngleAxisd(deg * kPi / 180.0, axis.normalized())); }
}  // namespace

TEST_CASE("Euler ZYX angles of elementary rotations", "[math]") {
  const Euler y = euler_zyx(axis_angle(30, Vec3::UnitZ()));
  CHECK(y.yaw == Approx(30 * kPi / 180).margin(1e-12));
  CHECK(y.pitch == Approx(0).margin(1e-12));
  CHECK(y.roll == Approx(0).margin(1e-12));
  const Euler p = euler_zyx(axis_angle(-20, Vec3::UnitY()));
  CHECK(p.pitch == Approx(-20 * kPi / 180).margin(1e-12));
  CHECK(p.yaw == Approx(0).margin(1e-12));
  const Euler r = euler_zyx(axis_angle(45, Vec3::UnitX()));
  CHECK(r.roll == Approx(45 * kPi / 180).margin(1e-12));
  // q = (cos 15°, 0, 0, sin 15°) is a 30° yaw: atan2(2 w z, w² - z²) = atan2(sin 30°, cos 30°).
  const Euler h = euler_zyx(Quat(std::cos(kPi / 12), 0, 0, std::sin(kPi / 12)));
  CHECK(h.yaw == Approx(kPi / 6).margin(1e-12));
}

TEST_CASE("Euler ZYX round trip and composition order R = Rz Ry Rx", "[math]") {
  const Quat q = from_euler_zyx(0.7, -0.3, 1.1);
  const Euler e = euler_zyx(q);
  CHECK(e.yaw == Approx(0.7).margin(1e-12));
  CHECK(e.pitch == Approx(-0.3).margin(1e-12));
  CHECK(e.roll == Approx(1.1).margin(1e-12));
  const Quat manual = axis_angle(0.7 * 180 / kPi, Vec3::UnitZ()) * axis_angle(-0.3 * 180 / kPi, Vec3::UnitY()) *
                      axis_angle(1.1 * 180 / kPi, Vec3::UnitX());
  CHECK(std::fabs(std::fabs(manual.dot(q)) - 1.0) < 1e-12);
}

TEST_CASE("QAD is the rotation angle between attitudes, sign-invariant", "[math]") {
  const Quat a = from_euler_zyx(0.2, 0.1, -0.4);
  const Quat b = a * axis_angle(10, Vec3(1, 2, 3));
  CHECK(qad(a, b) * 180 / kPi == Approx(10).margin(1e-9));
  CHECK(qad(a, Quat(-b.w(), -b.x(), -b.y(), -b.z())) * 180 / kPi == Approx(10).margin(1e-9));
  CHECK(qad(a, a) == Approx(0).margin(1e-7));
  CHECK(qad(Quat::Identity(), axis_angle(180, Vec3::UnitX())) == Approx(kPi).margin(1e-9));
}

TEST_CASE("BROAD split of the error into heading and inclination", "[math]") {
  const Quat gt = from_euler_zyx(0.5, 0.2, 0.1);
  // A pure 7° heading error (about the earth's vertical) has no inclination part.
  const BroadError h = broad_error(axis_angle(7, Vec3::UnitZ()) * gt, gt);
  CHECK(h.total * 180 / kPi == Approx(7).margin(1e-9));
  CHECK(h.heading * 180 / kPi == Approx(7).margin(1e-9));
  CHECK(h.inclination * 180 / kPi == Approx(0).margin(1e-6));
  // A pure 4° tilt about the earth's x axis has no heading part.
  const BroadError t = broad_error(axis_angle(4, Vec3::UnitX()) * gt, gt);
  CHECK(t.inclination * 180 / kPi == Approx(4).margin(1e-9));
  CHECK(t.heading * 180 / kPi == Approx(0).margin(1e-9));
  // Heading 3° after tilt 4°: w = cos(2°)cos(1.5°), z = cos(2°)sin(1.5°), so total = 2 acos(w).
  const Quat e = axis_angle(3, Vec3::UnitZ()) * axis_angle(4, Vec3::UnitX());
  const BroadError c = broad_error(e * gt, gt);
  const double w = std::cos(2 * kPi / 180) * std::cos(1.5 * kPi / 180);
  CHECK(c.total == Approx(2 * std::acos(w)).epsilon(1e-12));
  CHECK(c.heading * 180 / kPi == Approx(3).margin(1e-9));
  CHECK(c.inclination * 180 / kPi == Approx(4).margin(1e-9));
}

TEST_CASE("wrap_pi maps angles to the half-open interval from -pi to pi", "[math]") {
  CHECK(wrap_pi(kPi) == Approx(kPi));
  CHECK(wrap_pi(-kPi) == Approx(kPi));
  CHECK(wrap_pi(3 * kPi / 2) == Approx(-kPi / 2));
  CHECK(wrap_pi(-7 * kPi / 2) == Approx(kPi / 2));
  CHECK(wrap_pi(0.25) == Approx(0.25));
}

TEST_CASE("scores: RMSE, mean and sample STD over the mask, NaN skipped", "[math][metrics]") {
  const Quat gt = Quat::Identity();
  std::vector<Quat> est = {axis_angle(1, Vec3::UnitZ()), axis_angle(2, Vec3::UnitZ()), axis_angle(3, Vec3::UnitZ()),
                           nan_quat(), axis_angle(50, Vec3::UnitZ())};
  std::vector<Quat> truth(5, gt);
  truth[2] = nan_quat();
  std::vector<uint8_t> mask = {1, 1, 1, 1, 0};
  const Scores s = score(est, truth, mask);
  REQUIRE(s.n == 2);  // rows 0 and 1: row 2 has no truth, row 3 no estimate, row 4 is masked out
  CHECK(s.total_rmse == Approx(std::sqrt((1.0 + 4.0) / 2)).epsilon(1e-9));
  CHECK(s.heading_rmse == Approx(std::sqrt(2.5)).epsilon(1e-9));
  CHECK(s.inclination_rmse == Approx(0).margin(1e-6));
  CHECK(s.qad_mean == Approx(1.5).epsilon(1e-9));
  CHECK(s.qad_std == Approx(std::sqrt(0.5)).epsilon(1e-9));
  CHECK(s.yaw_mean == Approx(1.5).epsilon(1e-9));
  CHECK(s.pitch_mean == Approx(0).margin(1e-9));
}

TEST_CASE("yaw error wraps around +-180 degrees", "[math][metrics]") {
  std::vector<Quat> est = {axis_angle(179, Vec3::UnitZ())};
  std::vector<Quat> truth = {axis_angle(-179, Vec3::UnitZ())};
  const Scores s = score(est, truth, {});
  CHECK(s.yaw_mean == Approx(2).margin(1e-9));
  CHECK(s.qad_mean == Approx(2).margin(1e-6));
}

// The QAD against a scaled truth: for q = g and a norm n = cos(a / 2), acos(2 n^2 - 1) = a exactly; the
// Euler errors ignore the norm; n = 1 is the plain QAD.
TEST_CASE("scores: the QAD against a truth of norm n (truth_norm), Euler errors unscaled", "[math][metrics]") {
  const Quat g = axis_angle(30, Vec3(1, 2, 3).normalized());
  CHECK(qad_scaled(g, g, std::cos(10.0 * kPi / 360.0)) == Approx(10.0 * kPi / 180.0).epsilon(1e-12));
  CHECK(qad_scaled(g, axis_angle(35, Vec3(1, 2, 3).normalized()), 1.0) ==
        Approx(qad(g, axis_angle(35, Vec3(1, 2, 3).normalized()))).epsilon(1e-15));
  const std::vector<Quat> est = {g, g}, truth = {g, g};
  const Scores s = score(est, truth, {}, {1.0, std::cos(20.0 * kPi / 360.0)});
  REQUIRE(s.n == 2);
  CHECK(s.qad_mean == Approx(10.0).epsilon(1e-9));  // (0 + 20) / 2
  CHECK(s.yaw_mean == Approx(0).margin(1e-9));
  CHECK(s.total_rmse == Approx(0).margin(1e-6));
}
