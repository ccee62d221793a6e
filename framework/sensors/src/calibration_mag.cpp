// Magnetometer calibration: algebraic least-squares ellipsoid fit (hard iron = centre, soft iron = the
// ellipsoid's shape), as in the smartphone benchmark (docs/benchmark-protocol.md section 3.5).
//
// Quadric. The field samples x of a magnetometer with hard iron b and soft iron lie on an ellipsoid
//   (x - b)^T Q (x - b) = 1,  Q symmetric positive definite.                                        (1)
// Written as a general quadric with its constant normalised to -1 (Li & Griffiths 2004, "Least squares
// ellipsoid specific fitting", eq. (1), with d = -1 instead of their constraint 4J - I^2 = 1):
//   A x^2 + B y^2 + C z^2 + 2D xy + 2E xz + 2F yz + 2G x + 2H y + 2I z = 1,                            (2)
// i.e. x^T S x + 2 g^T x = 1 with S = [[A, D, E], [D, B, F], [E, F, C]] and g = [G, H, I]. (2) is linear in
// p = (A..I): each sample gives a row d_i = [x^2, y^2, z^2, 2xy, 2xz, 2yz, 2x, 2y, 2z] and p minimises
// |D p - 1|^2 (the "algebraic" fit, the same solution as the normal equations the benchmark solves).
// Centre: the gradient 2 (S x + g) vanishes at the centre, so b = -S^-1 g.                          (3)
// Shape: with x = b + y, (2) becomes y^T S y = 1 + b^T S b = 1 - g^T b =: k (using S b = -g), hence
//   Q = S / k,  radii r_i = 1 / sqrt(lambda_i(Q)),  axes V = eigenvectors of Q.                      (4)
// (2) is an ellipsoid iff Q is positive definite. Soft-iron correction (benchmark):
//   M0 = V diag(min r / r_i) V^T,                                                                   (5)
// which maps the ellipsoid onto the sphere of radius min r; then M = s M0 with
//   s = reference / mean_i |M0 (x_i - b)|,                                                          (6)
// so the calibrated norm averages the reference (WMM) magnitude over the recording.
//
// Conditioning. The fit runs on u = x / c (c = the largest |coordinate|): (2) in u has coefficients
// (c^2 S, c g) and exactly the same residuals, so the solution is the same; only the rounding improves.
// Coplanar (or collinear, ...) samples make D rank-deficient: on a plane the 9 columns restricted to two
// coordinates span at most 6 functions. Such data, and a quadric that is not an ellipsoid, are errors.
#include "calibration_internal.hpp"

#include <attitude/core/error.hpp>
#include <attitude/sensors/calibration.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace attitude {

using namespace calibration_detail;

namespace {

constexpr double kPi = 3.14159265358979323846;
// Smallest accepted singular value of the (scaled) design matrix relative to the largest. Exactly coplanar
// data give rounding-level ratios (~1e-16); the benchmark's calibration recordings give about 1e-3.
constexpr double kMinSingularRatio = 1e-10;

// Cell (0..71) of the unit vector d among 6 bands equal in z (equal area, Archimedes) x 12 longitude
// sectors.
int sphere_cell(const Vec3 &d) {
  const int band = std::min(5, static_cast<int>(std::floor((d.z() + 1.0) / 2.0 * 6.0)));
  const double lon = std::atan2(d.y(), d.x()) + kPi;  // [0, 2 pi]
  const int sector = std::min(11, static_cast<int>(std::floor(lon / (2.0 * kPi) * 12.0)));
  return std::max(0, band) * 12 + std::max(0, sector);
}

}  // namespace

MagCalibration calibrate_magnetometer(const Vec3Stream &raw, const MagCalibrationOptions &options) {
  const std::string name = stream_name(raw, "magnetometer");
  check_stream(raw, "magnetometer", 9, !options.file_order);  // 9 unknowns in (2)
  const std::size_t n = raw.size();

  double c = 0.0;
  for (const Vec3 &x : raw.v) c = std::max(c, x.cwiseAbs().maxCoeff());
  if (!(c > 0.0)) throw Error(name + ": every sample is zero: no ellipsoid to fit");

  Eigen::MatrixXd D(static_cast<Eigen::Index>(n), 9);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 u = raw.v[i] / c;
    const Eigen::Index r = static_cast<Eigen::Index>(i);
    D(r, 0) = u.x() * u.x();
    D(r, 1) = u.y() * u.y();
    D(r, 2) = u.z() * u.z();
    D(r, 3) = 2 * u.x() * u.y();
    D(r, 4) = 2 * u.x() * u.z();
    D(r, 5) = 2 * u.y() * u.z();
    D(r, 6) = 2 * u.x();
    D(r, 7) = 2 * u.y();
    D(r, 8) = 2 * u.z();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(D, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  if (!(sv(8) > kMinSingularRatio * sv(0)))
    throw Error(name +
                ": degenerate samples for an ellipsoid fit (coplanar or too few distinct directions): "
                "design-matrix singular-value ratio " +
                format_number(sv(8) / sv(0), 3) + " < " + format_number(kMinSingularRatio, 3));
  const Eigen::VectorXd p = svd.solve(Eigen::VectorXd::Ones(static_cast<Eigen::Index>(n)));

  Mat3 S;  // in u coordinates
  S << p(0), p(3), p(4), p(3), p(1), p(5), p(4), p(5), p(2);
  const Vec3 g(p(6), p(7), p(8));
  if (!S.allFinite() || !g.allFinite()) throw Error(name + ": ellipsoid fit: non-finite quadric coefficients");

  // (3) centre. S must be invertible; definiteness is checked on Q below.
  const Eigen::SelfAdjointEigenSolver<Mat3> eig_s(S);
  const Vec3 ls = eig_s.eigenvalues();
  const double ls_max = ls.cwiseAbs().maxCoeff();
  if (!(ls.cwiseAbs().minCoeff() > 1e-12 * ls_max))
    throw Error(name + ": the fitted quadric is not an ellipsoid (singular quadratic part, eigenvalues " +
                format_number(ls(0), 6) + ", " + format_number(ls(1), 6) + ", " + format_number(ls(2), 6) + ")");
  const Vec3 b_u = -(eig_s.eigenvectors() * ls.cwiseInverse().asDiagonal() * eig_s.eigenvectors().transpose()) * g;
  const double k = 1.0 - g.dot(b_u);
  // (4) shape.
  const Eigen::SelfAdjointEigenSolver<Mat3> eig_q(S / k);
  const Vec3 lq = eig_q.eigenvalues();  // ascending: radii descending
  if (!(k != 0.0) || !lq.allFinite() || !(lq(0) > 0.0))
    throw Error(name + ": the fitted quadric is not an ellipsoid (eigenvalues of S/k: " + format_number(lq(0), 6) +
                ", " + format_number(lq(1), 6) + ", " + format_number(lq(2), 6) +
                "; an ellipsoid needs all > 0): the samples do not cover "
                "enough directions, or are not from a rotating magnetometer");
  const Vec3 r_u = lq.cwiseSqrt().cwiseInverse();

  MagCalibration out;
  out.samples = n;
  out.fit_rcond = sv(8) / sv(0);
  out.axes = eig_q.eigenvectors();
  out.radii = c * r_u;
  const Vec3 b = c * b_u;
  // (5)
  const double r_min = r_u.minCoeff();
  const Mat3 M0 = out.axes * (r_min * r_u.cwiseInverse()).asDiagonal() * out.axes.transpose();
  // (6)
  double mean_norm = 0.0;
  for (const Vec3 &x : raw.v) mean_norm += (M0 * (x - b)).norm();
  mean_norm /= static_cast<double>(n);
  out.scale = options.reference_norm > 0.0 ? options.reference_norm / mean_norm : 1.0;
  out.calibration.M = out.scale * M0;
  out.calibration.b = b;
  if (!out.calibration.M.allFinite() || !b.allFinite() || !std::isfinite(out.scale) || !(out.scale > 0.0))
    throw Error(name + ": ellipsoid fit: non-finite calibration (degenerate data)");

  // Quality.
  const double ref = options.reference_norm > 0.0 ? options.reference_norm : mean_norm;
  double sum2 = 0.0;
  std::vector<char> cell(72, 0);
  int oct = 0;
  for (const Vec3 &x : raw.v) {
    const Vec3 m = out.calibration.apply(x);
    const double nm = m.norm(), e = nm - ref;
    sum2 += e * e;
    out.max_norm_error = std::max(out.max_norm_error, std::abs(e));
    if (nm > 0.0) {
      cell[static_cast<std::size_t>(sphere_cell(m / nm))] = 1;
      oct |= 1 << ((m.x() >= 0 ? 1 : 0) | (m.y() >= 0 ? 2 : 0) | (m.z() >= 0 ? 4 : 0));
    }
  }
  out.rms_norm_error = std::sqrt(sum2 / static_cast<double>(n));
  out.coverage = static_cast<double>(std::count(cell.begin(), cell.end(), 1)) / 72.0;
  for (int i = 0; i < 8; ++i) out.octants += (oct >> i) & 1;
  return out;
}

}  // namespace attitude
