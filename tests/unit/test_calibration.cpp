// Sensor calibration on synthetic data with known M and b: exact recovery without noise, first-order
// statistical bounds with noise, the benchmark's detection rules, and the error cases.
#include <attitude/core/error.hpp>
#include <attitude/sensors/calibration.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <sstream>

using namespace attitude;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kField = 47.056;     // uT, the benchmark's WMM magnitude
constexpr double kGravity = 9.805753; // m/s^2, the benchmark's gravity

using Vec9 = Eigen::Matrix<double, 9, 1>;

// Nearly uniform unit vectors (Fibonacci lattice), optionally restricted to z >= z_min.
std::vector<Vec3> fibonacci(std::size_t n, double z_min = -1.0) {
  std::vector<Vec3> out;
  const double ga = kPi * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = z_min + (1.0 - z_min) * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
    const double r = std::sqrt(1.0 - z * z), phi = ga * static_cast<double>(i);
    out.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return out;
}

// The 26 directions of the cube's faces, edges and corners (antipodally symmetric, sum u u^T = 26/3 I).
std::vector<Vec3> cube26() {
  std::vector<Vec3> out;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) out.push_back(Vec3(x, y, z).normalized());
  return out;
}

// A soft-iron / scale-factor matrix like the Nexus 5's (benchmark README): symmetric positive definite,
// condition number about 1.1.
Mat3 soft_iron() {
  Mat3 M;
  M << 0.99528, 0.02634, -0.02542, 0.02634, 0.96889, 0.01209, -0.02542, 0.01209, 1.01955;
  return M;
}
Mat3 accel_scale() {
  Mat3 M;
  M << 1.021, -0.018, 0.006, -0.018, 0.978, 0.011, 0.006, 0.011, 1.004;
  return M;
}

double cond(const Mat3 &M) {
  const Eigen::JacobiSVD<Mat3> svd(M);
  return svd.singularValues()(0) / svd.singularValues()(2);
}

Vec3Stream stream_of(const std::vector<Vec3> &v, double rate_hz, const std::string &name) {
  Vec3Stream s;
  s.name = name;
  for (std::size_t i = 0; i < v.size(); ++i) {
    s.t.push_back(static_cast<double>(i) / rate_hz);
    s.v.push_back(v[i]);
  }
  return s;
}

// Raw magnetometer samples of the field F u through x = M^-1 m + b (the inverse of the model).
Vec3Stream mag_stream(const std::vector<Vec3> &dirs, const Mat3 &M, const Vec3 &b, double noise = 0.0,
                      uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Mat3 Minv = M.inverse();
  std::vector<Vec3> v;
  for (const Vec3 &u : dirs) v.push_back(Minv * (kField * u) + b + noise * Vec3(n01(rng), n01(rng), n01(rng)));
  return stream_of(v, 50.0, "magnetometer");
}

Vec9 params(const Mat3 &M, const Vec3 &b) {
  Vec9 p;
  p << M(0, 0), M(0, 1), M(0, 2), M(1, 1), M(1, 2), M(2, 2), b.x(), b.y(), b.z();
  return p;
}

// First-order standard deviations of the least-squares estimate of p = (M symmetric, b) from samples x_i
// with geometric residuals e_i(p) = |M (x_i - b)| - norm, each of std sigma_e: sqrt(diag(sigma_e^2
// (G^T G)^-1)), G = de/dp by central differences (independent of the code's own derivatives).
Vec9 first_order_std(const std::vector<Vec3> &x, const Mat3 &M, const Vec3 &b, double norm, double sigma_e) {
  const Vec9 p0 = params(M, b);
  auto residuals = [&](const Vec9 &p) {
    Mat3 Mp;
    Mp << p(0), p(1), p(2), p(1), p(3), p(4), p(2), p(4), p(5);
    Eigen::VectorXd e(static_cast<Eigen::Index>(x.size()));
    for (std::size_t i = 0; i < x.size(); ++i)
      e(static_cast<Eigen::Index>(i)) = (Mp * (x[i] - p.tail<3>())).norm() - norm;
    return e;
  };
  Eigen::MatrixXd G(static_cast<Eigen::Index>(x.size()), 9);
  for (int j = 0; j < 9; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(p0(j)));
    Vec9 hi = p0, lo = p0;
    hi(j) += h;
    lo(j) -= h;
    G.col(j) = (residuals(hi) - residuals(lo)) / (2 * h);
  }
  const Eigen::MatrixXd cov = sigma_e * sigma_e * (G.transpose() * G).inverse();
  return cov.diagonal().cwiseSqrt();
}

template <class F>
std::string error_of(F &&f) {
  try {
    f();
  } catch (const Error &e) {
    return e.what();
  }
  return "(no attitude::Error thrown)";
}

}  // namespace

// ------------------------------------------------------------------------------------------------------
// Moving average

// |v_i| = i at dt = 1/128 s (exact in binary): half-window floor(0.2 * 128 / 2) = floor(12.8) = 12, so the
// interior average of [i - 12, i + 12] is i, and at the ends the window is clipped: MA_0 = mean(0..12) = 6,
// MA_(n-1) = mean(n-13 .. n-1) = n - 7.
TEST_CASE("calibration: centred moving average uses floor(window / mean dt / 2) and clips at the ends",
          "[calibration]") {
  std::vector<Vec3> v;
  for (int i = 0; i < 100; ++i) v.emplace_back(0.0, static_cast<double>(i), 0.0);
  const Vec3Stream s = stream_of(v, 128.0, "test");
  CHECK(moving_average_half_window(s, 0.2) == 12);
  const auto ma = centred_moving_average_norm(s, 0.2);
  REQUIRE(ma.size() == 100);
  CHECK(ma[0] == Approx(6.0).margin(1e-12));
  CHECK(ma[5] == Approx((0.0 + 17.0) / 2.0).margin(1e-12));  // window [0, 17]
  for (int i = 12; i < 88; ++i) CHECK(ma[static_cast<std::size_t>(i)] == Approx(i).margin(1e-12));
  CHECK(ma[99] == Approx(93.0).margin(1e-12));
}

TEST_CASE("calibration: apply_calibration maps every sample through M (x - b) and keeps the times",
          "[calibration]") {
  SensorCalibration c;
  c.M = soft_iron();
  c.b = Vec3(1, -2, 3);
  const Vec3Stream raw = stream_of({Vec3(1, 2, 3), Vec3(-4, 5, 0.5)}, 10.0, "x");
  const Vec3Stream out = apply_calibration(raw, c);
  REQUIRE(out.size() == 2);
  CHECK(out.name == "x");
  CHECK(out.t == raw.t);
  for (std::size_t i = 0; i < 2; ++i) CHECK((out.v[i] - c.M * (raw.v[i] - c.b)).norm() == 0.0);
}

// ------------------------------------------------------------------------------------------------------
// Magnetometer

// Samples exactly on {x : |M (x - b)| = F} with M symmetric positive definite: the quadric fit is exact,
// so b is the centre and V diag(min r / r_i) V^T = (min r) sqrtm(M^2) / F = (min r / F) M; the rescale to
// mean norm F gives M itself. Only rounding remains: the design matrix (centre 8x the radius away from the
// origin, as in the recordings) has a condition number near 1e3, so 1e-9 is far above the rounding level.
TEST_CASE("calibration: magnetometer ellipsoid fit recovers M and b exactly from noise-free samples",
          "[calibration][magnetometer]") {
  const Mat3 M = soft_iron();
  const Vec3 b(58.075, -73.494, 411.611);
  const MagCalibration r = calibrate_magnetometer(mag_stream(fibonacci(500), M, b));
  CHECK((r.calibration.b - b).cwiseAbs().maxCoeff() < 1e-9 * b.norm());
  CHECK((r.calibration.M - M).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(r.rms_norm_error < 1e-9 * kField);
  CHECK(r.max_norm_error < 1e-9 * kField);
  CHECK(r.samples == 500);
  // The radii of {|M y| = F} are F / lambda_i(M).
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(M);
  for (int i = 0; i < 3; ++i) CHECK(r.radii(i) == Approx(kField / eig.eigenvalues()(i)).epsilon(1e-9));
  CHECK(r.octants == 8);
  CHECK(r.coverage == 1.0);  // 500 near-uniform directions fill all 72 cells (each has about 7)
}

// Norms cannot see a rotation: with M = R S the data lie on the ellipsoid of S^T R^T R S = S^2, so the fit
// returns the symmetric polar factor S, and the calibrated vectors are R^T of the true field.
TEST_CASE("calibration: magnetometer fit returns the symmetric polar factor of a rotated soft-iron matrix",
          "[calibration][magnetometer]") {
  const Mat3 S = soft_iron();
  const Mat3 R = Eigen::AngleAxisd(0.3, Vec3(1, 2, -1).normalized()).toRotationMatrix();
  const Vec3 b(10, 20, -30);
  const auto dirs = fibonacci(400);
  const Vec3Stream raw = mag_stream(dirs, R * S, b);
  const MagCalibration r = calibrate_magnetometer(raw);
  CHECK((r.calibration.M - S).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((r.calibration.b - b).cwiseAbs().maxCoeff() < 1e-9 * b.norm());
  for (std::size_t i = 0; i < dirs.size(); i += 37)
    CHECK((r.calibration.apply(raw.v[i]) - R.transpose() * (kField * dirs[i])).norm() < 1e-9 * kField);
}

// Without a reference the matrix is V diag(min r / r_i) V^T alone: every calibrated norm is min r
// = F / lambda_max(M), and the scale is 1.
TEST_CASE("calibration: magnetometer without a reference norm keeps the ellipsoid normalisation",
          "[calibration][magnetometer]") {
  const Mat3 M = soft_iron();
  MagCalibrationOptions o;
  o.reference_norm = 0.0;
  const Vec3Stream raw = mag_stream(fibonacci(300), M, Vec3(5, 6, 7));
  const MagCalibration r = calibrate_magnetometer(raw, o);
  const double r_min = kField / Eigen::SelfAdjointEigenSolver<Mat3>(M).eigenvalues()(2);
  CHECK(r.scale == 1.0);
  for (const Vec3 &x : raw.v) CHECK(r.calibration.apply(x).norm() == Approx(r_min).epsilon(1e-9));
  CHECK(r.rms_norm_error < 1e-9 * kField);  // against the mean norm when there is no reference
}

// Coverage counts 6 equal-z bands x 12 sectors. Directions with z in [0.05, 1] touch bands 3..5 only (z
// in [0, 1/3), [1/3, 2/3), [2/3, 1]) and, with 400 samples, every sector of them: 36 of 72 cells, 4
// octants. The fit itself stays exact on a cap of noise-free samples.
TEST_CASE("calibration: magnetometer coverage figures see a hemisphere-only recording",
          "[calibration][magnetometer]") {
  const Mat3 M = soft_iron();
  const Vec3 b(-20, 3, 40);
  const MagCalibration r = calibrate_magnetometer(mag_stream(fibonacci(400, 0.05), M, b));
  CHECK(r.coverage == Approx(0.5).margin(1e-15));
  CHECK(r.octants == 4);
  CHECK((r.calibration.M - M).cwiseAbs().maxCoeff() < 1e-8);
  CHECK((r.calibration.b - b).cwiseAbs().maxCoeff() < 1e-8 * b.norm());
}

// Isotropic noise sigma per axis: the calibrated residual |M (x - b)| - F has std at most sigma_e =
// sigma * sigma_max(M). The geometric least-squares estimate then has the first-order std s_j of
// first_order_std(); the algebraic fit weights each residual by |grad Q|^2, which varies by cond(M)^2 over
// the ellipsoid, and a least-squares estimate with weights within a ratio w has covariance at most w times
// the optimal one, so std <= cond(M) s_j. Second-order terms (the algebraic fit's bias, and E|y + n| =
// F + sigma^2 / F absorbed by the rescale) are below cond(M)^2 sigma^2 / F (uT) for b and that over F for
// M. With a fixed seed each component must fall within 5 cond(M) s_j plus that bias.
TEST_CASE("calibration: magnetometer fit with noise stays within its first-order bound",
          "[calibration][magnetometer]") {
  const Mat3 M = soft_iron();
  const Vec3 b(61.466, -52.734, 409.075);
  const double sigma = 0.65;  // uT, the Nexus 5's magnetometer noise (benchmark loadNoises)
  const auto dirs = fibonacci(2000);
  const Vec3Stream raw = mag_stream(dirs, M, b, sigma, 7);
  const MagCalibration r = calibrate_magnetometer(raw);
  const double k = cond(M), sigma_e = sigma * Eigen::JacobiSVD<Mat3>(M).singularValues()(0);
  std::vector<Vec3> clean;
  const Mat3 Minv = M.inverse();
  for (const Vec3 &u : dirs) clean.push_back(Minv * (kField * u) + b);
  const Vec9 s = first_order_std(clean, M, b, kField, sigma_e);
  const Vec9 err = params(r.calibration.M, r.calibration.b) - params(M, b);
  for (int j = 0; j < 9; ++j) {
    const double bias = j < 6 ? k * k * sigma * sigma / (kField * kField) : k * k * sigma * sigma / kField;
    INFO("parameter " << j << ": error " << err(j) << ", first-order std " << s(j));
    CHECK(std::abs(err(j)) < 5 * k * s(j) + bias);
  }
  // The residual norm error is the noise's radial part: its rms is within [sigma_min(M), sigma_max(M)]
  // sigma up to the sampling error of 2000 squares (relative std sqrt(2/2000) = 3%, 5 std = 16%).
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Mat3>(M).singularValues();
  CHECK(r.rms_norm_error > sv(2) * sigma * 0.84);
  CHECK(r.rms_norm_error < sv(0) * sigma * 1.16);
}

TEST_CASE("calibration: magnetometer degenerate inputs are clear errors, never NaN matrices",
          "[calibration][magnetometer][errors]") {
  const Mat3 M = soft_iron();
  const Vec3 b(1, 2, 3);
  SECTION("fewer than 9 samples") {
    const std::string msg = error_of([&] { calibrate_magnetometer(mag_stream(fibonacci(8), M, b)); });
    CHECK_THAT(msg, Catch::Contains("8 samples") && Catch::Contains("at least 9"));
  }
  SECTION("a NaN sample") {
    Vec3Stream raw = mag_stream(fibonacci(100), M, b);
    raw.v[42].y() = std::numeric_limits<double>::quiet_NaN();
    const std::string msg = error_of([&] { calibrate_magnetometer(raw); });
    CHECK_THAT(msg, Catch::Contains("magnetometer: sample 42") && Catch::Contains("non-finite"));
  }
  SECTION("an infinite sample") {
    Vec3Stream raw = mag_stream(fibonacci(100), M, b);
    raw.v[3].x() = std::numeric_limits<double>::infinity();
    CHECK_THAT(error_of([&] { calibrate_magnetometer(raw); }), Catch::Contains("sample 3"));
  }
  SECTION("times that do not increase") {
    Vec3Stream raw = mag_stream(fibonacci(100), M, b);
    raw.t[10] = raw.t[9];
    CHECK_THAT(error_of([&] { calibrate_magnetometer(raw); }), Catch::Contains("does not increase"));
  }
  SECTION("coplanar samples (a rotation about one axis only)") {
    std::vector<Vec3> circle;
    for (int i = 0; i < 200; ++i) circle.emplace_back(std::cos(0.1 * i), std::sin(0.1 * i), 0.3);
    const std::string msg = error_of([&] { calibrate_magnetometer(mag_stream(circle, M, b)); });
    CHECK_THAT(msg, Catch::Contains("degenerate"));
  }
  SECTION("all samples equal") {
    const std::vector<Vec3> same(50, Vec3(0.3, 0.4, 0.5).normalized());
    CHECK_THAT(error_of([&] { calibrate_magnetometer(mag_stream(same, M, b)); }), Catch::Contains("degenerate"));
  }
  SECTION("samples on a hyperboloid x^2 + y^2 - z^2 = 1: an exact quadric, but not an ellipsoid") {
    std::vector<Vec3> h;
    for (int i = 0; i < 30; ++i)
      for (int j = 0; j < 10; ++j) {
        const double t = 0.21 * i, s = -1.0 + 0.2 * j;
        h.emplace_back(std::cosh(s) * std::cos(t), std::cosh(s) * std::sin(t), std::sinh(s));
      }
    const std::string msg = error_of([&] { calibrate_magnetometer(stream_of(h, 50.0, "mag")); });
    CHECK_THAT(msg, Catch::Contains("mag: ") && Catch::Contains("not an ellipsoid"));
  }
  SECTION("all-zero samples") {
    const std::vector<Vec3> zero(20, Vec3::Zero());
    CHECK_THAT(error_of([&] { calibrate_magnetometer(stream_of(zero, 50.0, "m")); }), Catch::Contains("zero"));
  }
}

// ------------------------------------------------------------------------------------------------------
// Accelerometer

namespace {

// A 256 Hz accelerometer recording (dt = 2^-8 s exactly, so the moving-average half-window is
// floor(0.2 * 256 / 2) = 25 samples and a segment needs last - first > floor(1 * 256) = 256): the phone
// held still for `hold_s` in each orientation (specific force g u_k), with 1 s transitions between holds in
// which gravity turns to the next direction and a +-3 m/s^2 square wave of half-period 26 samples shakes
// the phone along it. Raw = M^-1 a + b. A 51-sample window holds at most 26 samples of one sign, so during
// a transition MA stays at least 3 - 3 * 26/51 = 1.47 m/s^2 (less the few % of M^-1) away from |a|: no
// transition sample is static. Inside a hold, more than 25 samples from its ends, MA = |a| exactly; a hold
// sample is still static with up to 3 transition samples in its window (3 * 3 / 51 = 0.18 < 0.2).
Vec3Stream shaken_recording(const std::vector<Vec3> &dirs, const Mat3 &M, const Vec3 &b, double hold_s,
                            bool end_with_transition, double noise = 0.0) {
  const double rate = 256.0;
  const Mat3 Minv = M.inverse();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<Vec3> v;
  auto push = [&](const Vec3 &a) { v.push_back(Minv * a + b + noise * Vec3(n01(rng), n01(rng), n01(rng))); };
  const int hold = static_cast<int>(hold_s * rate), trans = static_cast<int>(rate);
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    for (int i = 0; i < hold; ++i) push(kGravity * dirs[k]);
    if (k + 1 == dirs.size() && !end_with_transition) break;
    const Vec3 next = dirs[(k + 1) % dirs.size()];
    for (int i = 0; i < trans; ++i) {
      const double f = (i + 1.0) / trans;
      Vec3 u = ((1 - f) * dirs[k] + f * next);
      if (u.norm() < 1e-6) u = dirs[k].unitOrthogonal();  // antipodal neighbours: pass through a side
      u.normalize();
      const double shake = (i / 26) % 2 == 0 ? 3.0 : -3.0;
      push((kGravity + shake) * u);
    }
  }
  return stream_of(v, rate, "accelerometer");
}

}  // namespace

// Noise-free static means v_k = M^-1 (g u_k) + b: the cost (1) is zero at (M, b), and Levenberg-Marquardt
// converges quadratically to it, so after a last step below 1e-9 the error is far below 1e-9.
TEST_CASE("calibration: accelerometer Frosio fit recovers a symmetric M and b exactly from exact means",
          "[calibration][accelerometer]") {
  const Mat3 M = accel_scale();
  const Vec3 b(0.04655, 0.14128, -0.16117);
  std::vector<Vec3> means;
  for (const Vec3 &u : cube26()) means.push_back(M.inverse() * (kGravity * u) + b);
  const AccCalibration r = fit_accelerometer(means);
  CHECK(r.converged);
  CHECK((r.calibration.M - M).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((r.calibration.b - b).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(r.rms_residual < 1e-9);
  CHECK(r.max_residual < 1e-9);
  CHECK(r.rcond > 1e-3);

  SECTION("from the benchmark's initial guess (M = 5, off-diagonals 0.5, b = 0.5 on m/s^2 data)") {
    AccCalibrationOptions o;
    SensorCalibration init;
    init.M << 5, 0.5, 0.5, 0.5, 5, 0.5, 0.5, 0.5, 5;
    init.M *= o.gravity;  // its M maps m/s^2 to g; ours maps to m/s^2
    init.b = Vec3::Constant(0.5);
    o.initial = init;
    const AccCalibration r2 = fit_accelerometer(means, o);
    CHECK(r2.converged);
    CHECK((r2.calibration.M - M).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((r2.calibration.b - b).cwiseAbs().maxCoeff() < 1e-9);
  }
  SECTION("with data in g (an iPhone's unit): M absorbs the unit, b stays in the data's unit") {
    std::vector<Vec3> in_g;
    for (const Vec3 &v : means) in_g.push_back(v / 9.80665);
    const AccCalibration r3 = fit_accelerometer(in_g);
    CHECK((r3.calibration.M - 9.80665 * M).cwiseAbs().maxCoeff() < 1e-8);
    CHECK((r3.calibration.b - b / 9.80665).cwiseAbs().maxCoeff() < 1e-9);
  }
}

// Means with noise sigma_m per axis: the residual r_k = |M(v_k - b)|^2 - g^2 = (|.| + g) e_k with |.| + g
// = 2g (1 + O(e/g)), so to first order the fit is the equal-weight geometric least squares, whose std is
// first_order_std() with sigma_e = sigma_m sigma_max(M). Each component within 5 of those stds plus the
// second-order term cond(M)^2 sigma_m^2 / g.
TEST_CASE("calibration: accelerometer fit with noisy means stays within its first-order bound",
          "[calibration][accelerometer]") {
  const Mat3 M = accel_scale();
  const Vec3 b(0.05, -0.1, 0.15);
  const double sigma_m = 0.016 / std::sqrt(200.0);  // Nexus 5 noise, 1 s static segments at 200 Hz
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<Vec3> clean, means;
  for (const Vec3 &u : cube26()) {
    clean.push_back(M.inverse() * (kGravity * u) + b);
    means.push_back(clean.back() + sigma_m * Vec3(n01(rng), n01(rng), n01(rng)));
  }
  const AccCalibration r = fit_accelerometer(means);
  const double sigma_e = sigma_m * Eigen::JacobiSVD<Mat3>(M).singularValues()(0);
  // The result's M maps m/s^2 to m/s^2: its residual norm is g.
  const Vec9 s = first_order_std(clean, M, b, kGravity, sigma_e);
  const Vec9 err = params(r.calibration.M, r.calibration.b) - params(M, b);
  const double bias = cond(M) * cond(M) * sigma_m * sigma_m / kGravity;
  for (int j = 0; j < 9; ++j) {
    INFO("parameter " << j << ": error " << err(j) << ", first-order std " << s(j));
    CHECK(std::abs(err(j)) < 5 * s(j) + bias);
  }
  // The fit is the least-squares optimum of (1): no worse than the true parameters on that cost.
  double cost_fit = 0, cost_true = 0;
  for (const Vec3 &v : means) {
    cost_fit += std::pow((r.calibration.apply(v)).squaredNorm() - kGravity * kGravity, 2);
    cost_true += std::pow((M * (v - b)).squaredNorm() - kGravity * kGravity, 2);
  }
  CHECK(cost_fit <= cost_true);
}

// 14 holds of 2 s (6 faces, 8 corners): every hold gives one segment (its run loses at most 25 samples at
// each end: at least 462 of its 512 samples, > 256), every transition none. Holds are exact, so the means
// and the fit are exact.
TEST_CASE("calibration: accelerometer static detection and fit on a shaken recording",
          "[calibration][accelerometer]") {
  std::vector<Vec3> dirs;
  for (const Vec3 &u : cube26()) {
    const int nz = (u.x() != 0) + (u.y() != 0) + (u.z() != 0);
    if (nz != 2) dirs.push_back(u);  // faces (1 non-zero) and corners (3)
  }
  REQUIRE(dirs.size() == 14);
  const Mat3 M = accel_scale();
  const Vec3 b(0.04655, 0.14128, -0.16117);
  const Vec3Stream raw = shaken_recording(dirs, M, b, 2.0, true);
  const AccCalibration r = calibrate_accelerometer(raw);
  REQUIRE(r.segments.size() == 14);
  for (std::size_t k = 0; k < 14; ++k) {
    const SampleRange &s = r.segments[k];
    // Hold k covers samples [768 k, 768 k + 512).
    const std::size_t h0 = 768 * k, h1 = h0 + 512;
    CHECK(s.begin >= h0);
    CHECK(s.end <= h1);
    CHECK(s.size() >= 512 - 2 * 25);
  }
  CHECK((r.calibration.M - M).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((r.calibration.b - b).cwiseAbs().maxCoeff() < 1e-9);

  SECTION("a hold at the very end is not a segment (benchmark), unless count_final_run") {
    const Vec3Stream raw2 = shaken_recording(dirs, M, b, 2.0, false);
    CHECK(detect_static_accelerometer(raw2).size() == 13);
    AccStaticOptions o;
    o.count_final_run = true;
    CHECK(detect_static_accelerometer(raw2, o).size() == 14);
  }
  SECTION("holds of 1 s (256 samples) leave runs with last - first < 256: no segment, a clear error") {
    const Vec3Stream raw3 = shaken_recording(dirs, M, b, 1.0, true);
    CHECK(detect_static_accelerometer(raw3).empty());
    const std::string msg = error_of([&] { calibrate_accelerometer(raw3); });
    CHECK_THAT(msg, Catch::Contains("accelerometer: 0 static segments found") && Catch::Contains("at least 9"));
  }
  SECTION("8 holds: 8 segments, fewer than the 9 parameters") {
    const std::vector<Vec3> few(dirs.begin(), dirs.begin() + 8);
    const std::string msg = error_of([&] { calibrate_accelerometer(shaken_recording(few, M, b, 2.0, true)); });
    CHECK_THAT(msg, Catch::Contains("8 static segments found") && Catch::Contains("at least 9"));
  }
}

TEST_CASE("calibration: accelerometer error cases", "[calibration][accelerometer][errors]") {
  const Mat3 M = accel_scale();
  const Vec3 b(0.01, 0.02, 0.03);
  std::vector<Vec3> means;
  for (const Vec3 &u : cube26()) means.push_back(M.inverse() * (kGravity * u) + b);
  SECTION("fewer than 9 means") {
    const std::vector<Vec3> few(means.begin(), means.begin() + 8);
    CHECK_THAT(error_of([&] { fit_accelerometer(few); }), Catch::Contains("8 static orientations") &&
                                                            Catch::Contains("at least 9"));
  }
  SECTION("min_segments above 9 is honoured") {
    AccCalibrationOptions o;
    o.min_segments = 30;
    CHECK_THAT(error_of([&] { fit_accelerometer(means, o); }), Catch::Contains("at least 30"));
  }
  SECTION("12 means in the same orientation do not determine 9 parameters") {
    const std::vector<Vec3> same(12, means[0]);
    CHECK_THAT(error_of([&] { fit_accelerometer(same); }), Catch::Contains("do not determine"));
  }
  SECTION("means in one plane (turning about one axis) do not determine 9 parameters") {
    std::vector<Vec3> plane;
    for (int i = 0; i < 12; ++i)
      plane.push_back(M.inverse() * (kGravity * Vec3(std::cos(0.5 * i), std::sin(0.5 * i), 0)) + b);
    CHECK_THAT(error_of([&] { fit_accelerometer(plane); }), Catch::Contains("do not determine"));
  }
  SECTION("a NaN mean") {
    means[4].z() = std::numeric_limits<double>::quiet_NaN();
    CHECK_THAT(error_of([&] { fit_accelerometer(means); }), Catch::Contains("static mean 4 is not finite"));
  }
  SECTION("a NaN sample in the stream") {
    Vec3Stream raw = stream_of(std::vector<Vec3>(500, Vec3(0, 0, kGravity)), 256.0, "accelerometer");
    raw.v[250].x() = std::numeric_limits<double>::quiet_NaN();
    CHECK_THAT(error_of([&] { calibrate_accelerometer(raw); }), Catch::Contains("accelerometer: sample 250"));
  }
}

// ------------------------------------------------------------------------------------------------------
// Gyroscope

namespace {

// 128 Hz gyroscope (dt = 2^-7 s exactly): bias b everywhere plus, in each burst [t0, t0 + d), a rotation
// of 2 rad/s about x. Moving-average half-window floor(0.2 * 128 / 2) = 12 samples; with |b| < 0.01 rad/s
// a burst lifts MA to at least 0.15 rad/s exactly when 2 of the 25 window samples are in it (2 * 2 / 25 =
// 0.16, while one gives at most (2.01 + 24 * 0.01) / 25 = 0.09). So a burst of samples [p, q) makes
// samples [p - 11, q + 11) non-static.
Vec3Stream gyro_recording(double duration_s, const std::vector<std::pair<double, double>> &bursts, const Vec3 &b,
                          double noise = 0.0) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<Vec3> v;
  const int n = static_cast<int>(duration_s * 128.0);
  for (int i = 0; i < n; ++i) {
    const double t = i / 128.0;
    Vec3 w = b + noise * Vec3(n01(rng), n01(rng), n01(rng));
    for (const auto &[t0, d] : bursts)
      if (t >= t0 - 1e-9 && t < t0 + d - 1e-9) w.x() += 2.0;
    v.push_back(w);
  }
  return stream_of(v, 128.0, "gyroscope");
}

}  // namespace

// Bursts [384, 448) (3 s, 0.5 s) and [896, 960) (7 s): non-static [373, 459) and [885, 971); static runs
// [0, 373), [459, 885), [971, 1280), gaps 86/128 = 0.67 s (no merge), durations 2.9, 3.3, 2.4 s (kept):
// three segments without a burst sample, so b is exact.
TEST_CASE("calibration: gyroscope bias is the mean of the static samples", "[calibration][gyroscope]") {
  const Vec3 b(0.004, -0.002, 0.003);
  const Vec3Stream raw = gyro_recording(10.0, {{3.0, 0.5}, {7.0, 0.5}}, b);
  const GyroCalibration r = calibrate_gyroscope(raw);
  REQUIRE(r.segments.size() == 3);
  for (const SampleRange &s : r.segments)
    for (std::size_t i = s.begin; i < s.end; ++i) CHECK(raw.v[i].x() == b.x());
  CHECK((r.calibration.b - b).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(r.calibration.M == Mat3::Identity());
  CHECK(r.stddev.maxCoeff() < 1e-15);
  CHECK(r.segments[0].begin == 0);
  CHECK(r.segments[0].end == 373);
  CHECK(r.segments[1].begin == 459);
  CHECK(r.segments[1].end == 885);
  CHECK(r.segments[2].begin == 971);
  CHECK(r.segments[2].end == 1280);
  std::size_t n = 0;
  for (const SampleRange &s : r.segments) n += s.size();
  CHECK(r.static_samples == n);
}

// With white noise sigma per axis the mean of n static samples has std sigma / sqrt(n); 5 std bound.
// The sample std estimates sigma within 5 sqrt(1/(2(n-1))) relative.
TEST_CASE("calibration: gyroscope bias with noise", "[calibration][gyroscope]") {
  const Vec3 b(0.1, -0.02, 0.02);
  const double sigma = 2e-3;  // rad/s, the iPhone 5's gyro noise
  const GyroCalibration r = calibrate_gyroscope(gyro_recording(30.0, {{10.0, 1.0}, {20.0, 1.0}}, b, sigma));
  const double n = static_cast<double>(r.static_samples);
  REQUIRE(n > 3000);  // 3840 samples less two bursts of 1 s and their 2 x 12-sample margins
  CHECK((r.calibration.b - b).cwiseAbs().maxCoeff() < 5 * sigma / std::sqrt(n));
  for (int j = 0; j < 3; ++j) CHECK(std::abs(r.stddev(j) / sigma - 1.0) < 5 * std::sqrt(1.0 / (2 * (n - 1))));
}

// A 0.05 s burst (samples [512, 519)) makes [501, 530) non-static: t(530) - t(500) = 30/128 = 0.23 s < 0.3 s,
// so the two runs merge into one segment that keeps the burst's samples (the benchmark averages whole index
// ranges).
TEST_CASE("calibration: gyroscope segments separated by less than 0.3 s are merged with the gap's samples",
          "[calibration][gyroscope]") {
  const Vec3 b(0.004, -0.002, 0.003);
  const Vec3Stream raw = gyro_recording(8.0, {{4.0, 0.05}}, b);
  const GyroCalibration r = calibrate_gyroscope(raw);
  REQUIRE(r.segments.size() == 1);
  CHECK(r.segments[0].begin == 0);
  CHECK(r.segments[0].end == raw.size());
  // Mean over all samples: 7 burst samples of +2 rad/s in x among 1024.
  CHECK(r.calibration.b.x() == Approx(b.x() + 2.0 * 7 / 1024).epsilon(1e-12));
  CHECK(r.calibration.b.y() == Approx(b.y()).epsilon(1e-12));

  SECTION("a gap of 0.3 s or more is not merged") {
    // 0.12 s burst: samples [512, 528), non-static [501, 540), gap t(540) - t(500) = 40/128 = 0.31 s.
    const GyroCalibration r2 = calibrate_gyroscope(gyro_recording(8.0, {{4.0, 0.12}}, b));
    CHECK(r2.segments.size() == 2);
    CHECK((r2.calibration.b - b).cwiseAbs().maxCoeff() < 1e-15);
  }
}

// Bursts [192, 256) and [1152, 1216): static runs [0, 181) (1.41 s), [267, 1141) (6.8 s), [1227, 1344)
// (0.91 s). The first is dropped (< 2 s). The benchmark never tests the last one; keep_last_segment = false
// applies the rule to it too.
TEST_CASE("calibration: gyroscope segments shorter than 2 s are dropped (the last one only on request)",
          "[calibration][gyroscope]") {
  const Vec3 b(0.004, -0.002, 0.003);
  const Vec3Stream raw = gyro_recording(10.5, {{1.5, 0.5}, {9.0, 0.5}}, b);
  const auto segs = detect_static_gyroscope(raw);
  REQUIRE(segs.size() == 2);
  CHECK(segs[0].begin == 267);
  CHECK(segs[1].begin == 1227);
  CHECK(segs[1].end == raw.size());
  GyroStaticOptions o;
  o.keep_last_segment = false;
  const auto segs2 = detect_static_gyroscope(raw, o);
  REQUIRE(segs2.size() == 1);
  CHECK(segs2[0].begin == segs[0].begin);
}

TEST_CASE("calibration: gyroscope error cases", "[calibration][gyroscope][errors]") {
  SECTION("never static") {
    const Vec3Stream raw = gyro_recording(5.0, {{0.0, 5.0}}, Vec3::Zero());
    CHECK_THAT(error_of([&] { calibrate_gyroscope(raw); }), Catch::Contains("gyroscope: no static segment"));
  }
  SECTION("a NaN sample") {
    Vec3Stream raw = gyro_recording(5.0, {}, Vec3::Zero());
    raw.v[17].z() = std::numeric_limits<double>::quiet_NaN();
    CHECK_THAT(error_of([&] { calibrate_gyroscope(raw); }), Catch::Contains("gyroscope: sample 17"));
  }
  SECTION("times and values of different lengths") {
    Vec3Stream raw = gyro_recording(5.0, {}, Vec3::Zero());
    raw.t.pop_back();
    CHECK_THAT(error_of([&] { calibrate_gyroscope(raw); }), Catch::Contains("639 times but 640 values"));
  }
}

// ------------------------------------------------------------------------------------------------------
// Calibration sets

TEST_CASE("calibration: a calibration set round-trips through YAML exactly", "[calibration][yaml]") {
  CalibrationSet set;
  set.name = "Nexus5_d1";
  set.magnetometer.M = soft_iron() * (1.0 / 3.0);
  set.magnetometer.b = Vec3(58.075140123456789, -73.494437, 411.610587);
  set.accelerometer.M = accel_scale();
  set.accelerometer.b = Vec3(0.1 / 3.0, 1e-17, -2.5e300);
  set.gyroscope.b = Vec3(0.011635, 0.000107, 0.074814);
  const CalibrationSet back = calibration_set_from_yaml(to_yaml(set), "mem");
  CHECK(back.name == set.name);
  CHECK(back.magnetometer.M == set.magnetometer.M);
  CHECK(back.magnetometer.b == set.magnetometer.b);
  CHECK(back.accelerometer.M == set.accelerometer.M);
  CHECK(back.accelerometer.b == set.accelerometer.b);
  CHECK(back.gyroscope.M == Mat3::Identity());
  CHECK(back.gyroscope.b == set.gyroscope.b);

  std::ostringstream os;
  os << set;
  CHECK_THAT(os.str(), Catch::Contains("Nexus5_d1") && Catch::Contains("magnetometer:") &&
                           Catch::Contains("58.075140") && Catch::Contains("1.021000"));
}

TEST_CASE("calibration: calibration-set YAML errors name the place", "[calibration][yaml][errors]") {
  CHECK(calibration_set_from_yaml("gyroscope:\n  b: [1, 2, 3]\n", "s").magnetometer.M == Mat3::Identity());
  CHECK_THAT(error_of([] { calibration_set_from_yaml("name: x\nmagnetometr:\n  b: [1, 2, 3]\n", "cal.yaml"); }),
             Catch::Contains("cal.yaml:2:1") && Catch::Contains("unknown key 'magnetometr'"));
  CHECK_THAT(error_of([] { calibration_set_from_yaml("gyroscope:\n  b: [1, 2]\n", "cal.yaml"); }),
             Catch::Contains("cal.yaml:2:6") && Catch::Contains("gyroscope.b") && Catch::Contains("3 numbers"));
  CHECK_THAT(error_of([] { calibration_set_from_yaml("accelerometer:\n  M: [[1, 0, 0], [0, 1, 0]]\n", "c"); }),
             Catch::Contains("accelerometer.M") && Catch::Contains("3 rows"));
  CHECK_THAT(error_of([] { calibration_set_from_yaml("gyroscope:\n  b: [1, x, 3]\n", "c"); }),
             Catch::Contains("gyroscope.b[1]") && Catch::Contains("'x'"));
  CHECK_THAT(error_of([] { calibration_set_from_yaml("gyroscope:\n  b: [1, .nan, 3]\n", "c"); }),
             Catch::Contains("finite"));
  CHECK_THAT(error_of([] { calibration_set_from_yaml("gyroscope: [1, 2\n", "c"); }), Catch::Contains("c:"));
}

// A name must read back as the same bytes after to_yaml: printable UTF-8 only. Found by fuzz_calibration_set:
// yaml-cpp writes a noncharacter (U+FFFF) as it is and reads it back as U+FFFD.
TEST_CASE("calibration: a set name that would not read back is refused, naming the field", "[calibration][yaml][errors]") {
  for (const char *name : {"\\uFFFF", "\\uFFFE", "\\uFDD0", "\\uFDEF", "\\U0001FFFF", "\\U0010FFFE", "\\u0085", "\\x01"}) {
    INFO(name);
    const std::string text = std::string("name: \"a") + name + "b\"\n";
    CHECK_THAT(error_of([&] { calibration_set_from_yaml(text, "cal.yaml"); }),
               Catch::Contains("cal.yaml:1:7") && Catch::Contains("name") && Catch::Contains("printable UTF-8"));
  }
  // The neighbours of the noncharacters, and the other planes, are text: each reads back as the same bytes.
  for (const char *name : {"\\uFDCF", "\\uFDF0", "\\uFFFD", "\\uFEFF", "\\U0001FFFD", "\\U0001F600", "\\u00A0", "\\u2028"}) {
    INFO(name);
    const CalibrationSet set = calibration_set_from_yaml(std::string("name: \"a") + name + "b\"\n", "cal.yaml");
    CHECK(calibration_set_from_yaml(to_yaml(set), "round trip").name == set.name);
  }
}
