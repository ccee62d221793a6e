// The SDK helpers for what every filter repeats (attitude/plugin_frame.hpp, plugin_eigen.hpp, and
// first_attitude / dip_reference of plugin_math.hpp), checked against their defining identities.
#include <attitude/plugin_eigen.hpp>
#include <attitude/plugin_frame.hpp>
#include <attitude/plugin_math.hpp>
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>

namespace pm = attitude::pm;
namespace pe = attitude::pe;
using attitude::sdk::WorldFrame;

namespace {
att_sample sample_with(uint32_t valid, pm::V3 a, pm::V3 m) {
  att_sample s{};
  s.valid = valid;
  s.accel = pm::to_att(a);
  s.mag = pm::to_att(m);
  return s;
}
}  // namespace

TEST_CASE("the Eigen helpers are the matrices of the quaternion products they name", "[sdk]") {
  const pm::Q q = pm::normalized(pm::Q{0.8, -0.3, 0.4, 0.2}), p = pm::normalized(pm::Q{-0.1, 0.7, 0.2, -0.6});
  const pm::V3 v{0.3, -1.2, 0.7};
  const auto near = [](const pe::Vec4 &a, const pm::Q &b) { return (a - pe::vec4(b)).norm() < 1e-15; };
  CHECK(near(pe::right_matrix(p) * pe::vec4(q), q * p));  // q ⊗ p = C(p) q
  CHECK(near(pe::left_matrix(q) * pe::vec4(p), q * p));   // q ⊗ p = L(q) p
  CHECK(near(pe::xi(q) * pe::ev(v), q * pm::pure(v)));    // q ⊗ [0, v] = Ξ(q) v
  CHECK(near(pe::psi(q) * pe::ev(v), pm::pure(v) * q));   // [0, v] ⊗ q = Ψ(q) v
  CHECK((pe::skew(pe::ev(v)) * pe::Vec3(1.0, 2.0, -0.5) - pe::ev(v).cross(pe::Vec3(1.0, 2.0, -0.5))).norm() < 1e-15);
  CHECK((pe::psi(q).transpose() * pe::psi(q) - pe::Mat3::Identity()).norm() < 1e-15);
  const pm::V3 back = pe::pv(pe::ev(v));
  CHECK((back.x == v.x && back.y == v.y && back.z == v.z));
  const pm::Q qb = pe::quat(pe::vec4(q));
  CHECK((qb.w == q.w && qb.x == q.x && qb.y == q.y && qb.z == q.z));
}

TEST_CASE("the world-frame adapter converts ENU and NED exactly at the edges", "[sdk]") {
  const WorldFrame enu(ATT_FRAME_ENU), ned(ATT_FRAME_NED);
  const pm::V3 v{1.5, -2.0, 3.25};  // east, north, up
  const pm::V3 n = ned.from_enu(v);
  CHECK(n.x == Approx(-2.0).margin(1e-15));   // north
  CHECK(n.y == Approx(1.5).margin(1e-15));    // east
  CHECK(n.z == Approx(-3.25).margin(1e-15));  // down
  CHECK(pm::norm(ned.to_enu(n) - v) < 1e-14);  // |v| ≈ 4: a few ulps
  const pm::V3 e = enu.from_enu(v);
  CHECK((e.x == v.x && e.y == v.y && e.z == v.z));  // ENU: the identity, bit for bit
  // An attitude: the NED one rotates a body vector to the NED coordinates of the ENU one's result.
  const pm::Q q = pm::normalized(pm::Q{0.8, -0.3, 0.4, 0.2});
  const pm::V3 b{0.2, 0.9, -0.4};
  CHECK(pm::norm(pm::rotate(ned.from_enu(q), b) - ned.from_enu(pm::rotate(q, b))) < 1e-15);
  CHECK(pm::norm(pm::vec(ned.to_enu(ned.from_enu(q)) - q)) < 1e-15);
  // The covariance: NED entries are the ENU ones with x and y swapped.
  pe::Mat3 c;
  c << 1.0, 0.1, 0.2, 0.1, 2.0, 0.3, 0.2, 0.3, 3.0;
  const pe::Mat3 cn = pe::cov_from_enu(ned, c);
  CHECK(cn(0, 0) == 2.0);
  CHECK(cn(1, 1) == 1.0);
  CHECK(cn(2, 2) == 3.0);
  CHECK(cn(0, 2) == -0.3);
  CHECK(pe::cov_to_enu(ned, cn) == c);
  CHECK(pe::cov_from_enu(enu, c) == c);
}

TEST_CASE("the first attitude is TRIAD, else the tilt for a stream without magnetometer", "[sdk]") {
  const pm::Q truth = pm::normalized(pm::Q{0.9, 0.1, -0.2, 0.35});  // q_enu_from_body
  const pm::V3 a = pm::rotate_inv(truth, {0.0, 0.0, 9.81});
  const pm::V3 m = pm::rotate_inv(truth, {0.0, 22.0, -41.0});
  pm::Q q;
  REQUIRE(pm::first_attitude(sample_with(ATT_S_ACCEL | ATT_S_MAG, a, m), true, true, ATT_FRAME_ENU, q));
  CHECK(std::fabs(std::fabs(pm::dot(q, truth)) - 1.0) < 1e-12);  // TRIAD: the whole attitude
  // Accelerometer alone, no magnetometer in the stream: the tilt (up is right, the yaw arbitrary).
  REQUIRE(pm::first_attitude(sample_with(ATT_S_ACCEL, a, m), true, false, ATT_FRAME_ENU, q));
  CHECK(pm::norm(pm::rotate(q, pm::normalized(a)) - pm::V3{0.0, 0.0, 1.0}) < 1e-12);
  // A flagged magnetometer that is not usable: wait for a better sample.
  pm::Q untouched{0.5, 0.5, 0.5, 0.5};
  CHECK_FALSE(pm::first_attitude(sample_with(ATT_S_ACCEL | ATT_S_MAG, a, m), true, false, ATT_FRAME_ENU, untouched));
  CHECK_FALSE(pm::first_attitude(sample_with(ATT_S_MAG, a, m), false, true, ATT_FRAME_ENU, untouched));
  CHECK((untouched.w == 0.5 && untouched.x == 0.5));
  // The field reference from the same pair: the dip of [0, 22, -41] whatever the attitude.
  const pm::V3 ref = pm::dip_reference(a, m);
  const double dip = std::atan2(41.0, 22.0);
  CHECK(ref.x == 0.0);
  CHECK(ref.y == Approx(std::cos(dip)).margin(1e-12));
  CHECK(ref.z == Approx(-std::sin(dip)).margin(1e-12));
}
