// Alignment onto a grid and ground-truth interpolation, against values worked out by hand.
#include <attitude/core/error.hpp>
#include <attitude/sensors/align.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace attitude;

namespace {
constexpr double kPi = 3.14159265358979323846;
Vec3Stream stream(std::vector<double> t, std::vector<double> x) {
  Vec3Stream s;
  s.name = "s";
  s.t = std::move(t);
  for (double v : x) s.v.emplace_back(v, 2 * v, -v);
  return s;
}
Quat yaw(double deg) { return Quat(Eigen::AngleAxisd(deg * kPi / 180, Vec3::UnitZ())); }
}  // namespace

TEST_CASE("grids follow MATLAB's colon operator", "[align]") {
  CHECK(uniform_grid(0.0, 1.0, 10).size() == 11);          // 0:0.1:1 keeps the end point
  CHECK(uniform_grid(0.3, 1.0, 10).size() == 8);           // 0.3:0.1:1 -> 0.3 ... 1.0 despite rounding
  CHECK(uniform_grid(0.0, 0.999, 10).size() == 10);
  CHECK(uniform_grid(1.234, 1.234, 100).size() == 1);
  CHECK(uniform_grid(2.0, 1.0, 100).empty());
  const auto g = uniform_grid(10.005, 20.0, 100);
  CHECK(g.size() == 1000);
  CHECK(g[999] == Approx(19.995));
  CHECK_THROWS_AS(uniform_grid(0, 1, 0), Error);
  // Damaged timestamps: a span of 1e300 s, or 2^32 samples, is an error rather than an allocation.
  CHECK_THROWS_WITH(uniform_grid(0, 1e300, 100), Catch::Contains("more than 2^32 samples"));
  CHECK_THROWS_WITH(uniform_grid(0, 4294967296.0, 1), Catch::Contains("more than 2^32 samples"));
  CHECK_THROWS_WITH(uniform_grid(0, 1, 1e300), Catch::Contains("more than 2^32 samples"));
}

TEST_CASE("the common span runs from the latest start to the earliest end", "[align]") {
  const Vec3Stream a = stream({0.0, 1.0, 5.0}, {1, 2, 3}), b = stream({0.5, 4.0}, {1, 2});
  const Span s = common_span({&a, &b});
  CHECK(s.first == 0.5);
  CHECK(s.last == 4.0);
  const Vec3Stream c = stream({6.0, 7.0}, {1, 2}), e;
  CHECK_THROWS_AS(common_span({&a, &c}), Error);
  CHECK_THROWS_AS(common_span({&a, &e}), Error);
}

TEST_CASE("zero-order hold takes the last sample at or before each grid time", "[align]") {
  const Vec3Stream s = stream({0.0, 0.1, 0.25}, {1, 2, 3});
  const auto v = hold(s, {-0.1, 0.0, 0.05, 0.1, 0.2, 0.25, 9.0});
  CHECK(std::isnan(v[0].x()));
  CHECK(v[1].x() == 1);
  CHECK(v[2].x() == 1);
  CHECK(v[3].x() == 2);  // exactly at a sample: that sample
  CHECK(v[4].x() == 2);
  CHECK(v[5].x() == 3);
  CHECK(v[6].x() == 3);
  CHECK(v[6].y() == 6);
}

// held_mask: 1 exactly where the grid time's last sample is the previous grid time's (no new reading since);
// a repeated value that is a new sample is not held, and neither is a grid time before the first sample.
TEST_CASE("held_mask marks the grid times that repeat the previous grid time's sample", "[align]") {
  const Vec3Stream s = stream({0.0, 0.1, 0.25, 0.26}, {1, 1, 3, 4});  // sample 1 repeats sample 0's value
  const std::vector<double> grid = {-0.1, -0.05, 0.0, 0.05, 0.1, 0.2, 0.25, 0.3, 0.4};
  const std::vector<uint8_t> expected = {0, 0, 0, 1, 0, 1, 0, 0, 1};
  CHECK(held_mask(s, grid) == expected);
  CHECK(held_mask(s, {}).empty());
  CHECK(held_mask(Vec3Stream{}, {0.0, 1.0}) == std::vector<uint8_t>{0, 0});
}

TEST_CASE("causal linear extrapolation uses the last two samples", "[align]") {
  const Vec3Stream s = stream({0.0, 1.0, 2.0}, {0, 10, 30});
  const auto v = extrapolate_linear(s, {0.5, 1.0, 1.5, 2.5});
  CHECK(v[0].x() == 0);     // one sample so far: held
  CHECK(v[1].x() == 10);    // at a sample: the sample
  CHECK(v[2].x() == 15);    // 10 + (10 - 0) * 0.5
  CHECK(v[3].x() == 40);    // 30 + (30 - 10) * 0.5
  CHECK(v[3].z() == -40);
}

TEST_CASE("ground truth is slerped between frames and extrapolated after the last", "[align]") {
  QuatStream t;
  t.t = {0.0, 1.0, 2.0};
  t.q = {yaw(0), yaw(30), yaw(50)};
  const auto q = slerp_truth(t, {0.5, 1.0, 1.25, 2.5});
  CHECK(qad(q[0], yaw(15)) < 1e-9);
  CHECK(qad(q[1], yaw(30)) < 1e-9);
  CHECK(qad(q[2], yaw(35)) < 1e-9);
  CHECK(qad(q[3], yaw(60)) < 1e-9);  // beyond the last frame: the last segment's rate continues
}

TEST_CASE("slerp takes the short way even when the frames' signs differ", "[align]") {
  QuatStream t;
  t.t = {0.0, 1.0};
  Quat b = yaw(40);
  b.coeffs() = -b.coeffs();
  t.q = {yaw(0), b};
  CHECK(qad(slerp_truth(t, {0.5})[0], yaw(20)) < 1e-9);
}

TEST_CASE("times next to a bad frame have no ground truth", "[align]") {
  QuatStream t;
  t.t = {0.0, 1.0, 2.0, 3.0, 4.0};
  t.q = {yaw(0), yaw(10), nan_quat(), yaw(30), yaw(40)};
  const auto q = slerp_truth(t, {0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5});
  CHECK(is_finite(q[0]));
  CHECK(is_finite(q[1]));   // t = t[k-1]: kept
  CHECK_FALSE(is_finite(q[2]));
  CHECK_FALSE(is_finite(q[3]));
  CHECK_FALSE(is_finite(q[4]));
  CHECK(is_finite(q[5]));   // t = t[k+1]: kept
  CHECK(is_finite(q[6]));
}

TEST_CASE("hand-listed bad intervals mark frames up to the first at or after the end", "[align]") {
  QuatStream t;
  for (int i = 0; i < 10; ++i) {
    t.t.push_back(i * 0.5);
    t.q.push_back(yaw(i));
  }
  mark_bad_interval(t, 1.2, 2.0);  // frames at 1.5 and 2.0 (the first >= 2.0, inclusive)
  CHECK(is_finite(t.q[2]));
  CHECK_FALSE(is_finite(t.q[3]));
  CHECK_FALSE(is_finite(t.q[4]));
  CHECK(is_finite(t.q[5]));
  mark_bad_interval(t, 4.2, 100.0);  // past the end: up to the last frame, no further
  CHECK_FALSE(is_finite(t.q[9]));
  CHECK(is_finite(t.q[8]));
}

TEST_CASE("sign jumps are removed along a sequence", "[align]") {
  std::vector<Quat> q = {yaw(0), yaw(10), yaw(20), nan_quat(), yaw(30)};
  q[2].coeffs() = -q[2].coeffs();
  q[4].coeffs() = -q[4].coeffs();
  remove_sign_jumps(q);
  CHECK(q[2].w() > 0);
  CHECK(q[4].w() > 0);
  CHECK(std::isnan(q[3].w()));
}

TEST_CASE("ground truth ends: up to one frame period is extrapolated, no further", "[align]") {
  QuatStream t;
  t.t = {0.0, 0.5, 1.0};
  t.q = {yaw(0), yaw(5), yaw(10)};
  const auto q = slerp_truth(t, {1.4, 1.5, 1.6, -0.4, -0.6});
  CHECK(qad(q[0], yaw(14)) < 1e-9);
  CHECK(qad(q[1], yaw(15)) < 1e-9);  // exactly one period after the last frame
  CHECK_FALSE(is_finite(q[2]));
  CHECK(qad(q[3], yaw(-4)) < 1e-9);
  CHECK_FALSE(is_finite(q[4]));
  const auto far = slerp_truth(t, {3.0}, 5.0);  // an explicit limit
  CHECK(qad(far[0], yaw(30)) < 1e-9);
}

TEST_CASE("a held value older than the maximum age is dropped and counted", "[align]") {
  const Vec3Stream s = stream({0.0, 0.1, 2.0}, {1, 2, 3});
  std::size_t stale = 0;
  const auto v = hold(s, {0.05, 0.5, 0.61, 1.9, 2.0}, 0.5, &stale);
  CHECK(v[0].x() == 1);
  CHECK(v[1].x() == 2);           // 0.4 s old
  CHECK(std::isnan(v[2].x()));    // 0.51 s old
  CHECK(std::isnan(v[3].x()));
  CHECK(v[4].x() == 3);
  CHECK(stale == 2);
}
