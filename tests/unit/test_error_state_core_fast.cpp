// The error-state core's fast paths (plugins/shared/attitude/error_state_core.hpp) against the plain Eigen
// expressions they replace, on random matrices: the gain's written-out triangular solves bit for bit, and the
// positive-definiteness margin test that answers only when Eigen's Cholesky decision is certain. (The filters' outputs
// are pinned in test_error_state_pins.cpp.)
#include <catch2/catch.hpp>
#include <cstring>
#include <random>

#include "../../plugins/shared/attitude/error_state_core.hpp"

using namespace attitude;
using esk::Mat6;

namespace {

template <int R, int C>
bool same_bits(const Eigen::Matrix<double, R, C> &a, const Eigen::Matrix<double, R, C> &b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * R * C) == 0;
}

// A random covariance: A Aᵀ + s I, scaled per axis like an attitude/bias covariance.
Mat6 random_covariance(std::mt19937 &g) {
  std::normal_distribution<double> n;
  Mat6 A;
  for (int i = 0; i < 36; ++i) A.data()[i] = n(g);
  Eigen::Matrix<double, 6, 1> scale;
  scale << 1e-2, 1e-2, 1e-1, 1e-4, 1e-4, 1e-4;
  const Mat6 P = scale.asDiagonal() * (A * A.transpose() + 0.05 * Mat6::Identity()) * scale.asDiagonal();
  return 0.5 * (P + P.transpose());
}

template <int M>
int gain_mismatches(std::mt19937 &g, int trials) {
  std::normal_distribution<double> n;
  int bad = 0;
  for (int t = 0; t < trials; ++t) {
    Eigen::Matrix<double, M, M> A;
    for (int i = 0; i < M * M; ++i) A.data()[i] = n(g);
    const Eigen::Matrix<double, M, M> S = A * A.transpose() + 0.1 * Eigen::Matrix<double, M, M>::Identity();
    Eigen::Matrix<double, 6, M> B;
    for (int i = 0; i < 6 * M; ++i) B.data()[i] = n(g);
    const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
    const Eigen::Matrix<double, 6, M> plain = llt.solve(B.transpose()).transpose();
    const Eigen::Matrix<double, M, M> L = llt.matrixLLT();
    if (!same_bits(esk::llt_gain<M>(L, B), plain)) ++bad;
  }
  return bad;
}

}  // namespace

TEST_CASE("error-state core: the written-out gain is bitwise Eigen's LLT solve", "[esk][pinned]") {
#if defined(__clang__)
  WARN("bitwise claims are GCC's (the Release build); not asserted in a Clang build");
  return;
#endif
  std::mt19937 g(7);
  CHECK(gain_mismatches<1>(g, 20000) == 0);
  CHECK(gain_mismatches<2>(g, 20000) == 0);
  CHECK(gain_mismatches<3>(g, 20000) == 0);
}

TEST_CASE("error-state core: the positive-definiteness margin test agrees with Eigen's Cholesky", "[esk]") {
  std::mt19937 g(3);
  int answered = 0;
  for (int t = 0; t < 2000; ++t) {
    const Mat6 P = random_covariance(g);
    const bool eigen = Eigen::LLT<Mat6>(P).info() == Eigen::Success;
    if (esk::clearly_positive_definite(P)) {
      ++answered;
      CHECK(eigen);
    }
    CHECK(esk::spd(P) == eigen);
  }
  CHECK(answered > 1900);  // the test answers for well-conditioned covariances
  // A rank-deficient matrix (two equal rows) and an indefinite one: no answer from the margin test.
  Mat6 S = Mat6::Identity();
  S(0, 1) = S(1, 0) = 1.0;
  CHECK_FALSE(esk::clearly_positive_definite(S));
  CHECK(esk::spd(S) == (Eigen::LLT<Mat6>(S).info() == Eigen::Success));
  S(0, 1) = S(1, 0) = 1.5;
  CHECK_FALSE(esk::clearly_positive_definite(S));
  CHECK_FALSE(esk::spd(S));
  // Correlation 1 − 1e-6 between two axes: det C ≈ 2e-6, above 1e-10 · 6⁵ (λ_min ≈ 1e-6): answered. At
  // 1 − 1e-8 (det C ≈ 2e-8, below): Eigen decides (positive definite).
  Mat6 N = Mat6::Identity();
  N(2, 3) = N(3, 2) = 1.0 - 1e-6;
  CHECK(esk::clearly_positive_definite(N));
  N(2, 3) = N(3, 2) = 1.0 - 1e-8;
  CHECK_FALSE(esk::clearly_positive_definite(N));
  CHECK(esk::spd(N));
}
