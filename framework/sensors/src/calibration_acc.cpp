// Accelerometer calibration: Frosio, Pedersini & Borghese, "Autocalibration of MEMS accelerometers", IEEE
// Trans. Instrum. Meas. 58(6), 2009, on the static segments of a calibration recording, as the smartphone
// benchmark runs it (docs/benchmark-protocol.md section 3.5).
//
// Model (Frosio's 9-parameter model, M symmetric): a = M (v - b). At rest |a| = g whatever the orientation,
// so from the means v_k of K >= 9 static orientations the parameters minimise Frosio's quadratic cost
//   F(M, b) = sum_k ( |M (v_k - b)|^2 - 1 )^2                                                       (1)
// in units of g (then M := g M). We solve (1) on normalised data u_k = v_k / nu (nu = mean |v_k|, so the
// solution is near M = I, b = 0 for any raw unit): with p = (Mxx, Mxy, Mxz, Myy, Myz, Mzz, bx, by, bz),
// y_k = u_k - b, w_k = M y_k, the residual r_k = |w_k|^2 - 1 has the derivatives
//   dr/dM_jj = 2 w_j y_j,  dr/dM_jl = 2 (w_j y_l + w_l y_j) (j != l, M_jl = M_lj),  dr/db = -2 M w   (2)
// and Levenberg-Marquardt (Marquardt's diagonal scaling) minimises sum r_k^2. Back in raw units
//   a = g M_u (v / nu - b_u) = (g / nu) M_u (v - nu b_u):  M = (g / nu) M_u,  b = nu b_u.             (3)
// (1) is invariant under this change of unit (same residuals), so the minimiser is the benchmark's; only
// the starting point and the iteration differ (the benchmark starts from M = 5, off-diagonals 0.5, b = 0.5
// on m/s^2 data, i.e. about 50 times the solution's scale, and damps Gauss-Newton steps).
//
// Static segments (benchmark): sample i is static when | |a_i| - MA_i | < 0.2 m/s^2, MA the centred moving
// average of |a| over 0.2 s; a run of static samples counts when last - first > floor(1 s / mean dt).
#include "calibration_internal.hpp"

#include <attitude/core/error.hpp>
#include <attitude/sensors/calibration.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace attitude {

using namespace calibration_detail;

namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

constexpr double kMinRcond = 1e-10;

Mat3 sym_from(const Vec9 &p) {
  Mat3 M;
  M << p(0), p(1), p(2), p(1), p(3), p(4), p(2), p(4), p(5);
  return M;
}

Vec9 params_of(const Mat3 &M, const Vec3 &b) {
  const Mat3 S = 0.5 * (M + M.transpose());
  Vec9 p;
  p << S(0, 0), S(0, 1), S(0, 2), S(1, 1), S(1, 2), S(2, 2), b.x(), b.y(), b.z();
  return p;
}

// Residuals r_k of (1) and, if J is given, their Jacobian (2).
double residuals(const std::vector<Vec3> &u, const Vec9 &p, Eigen::VectorXd &r, Eigen::MatrixXd *J) {
  const Mat3 M = sym_from(p);
  const Vec3 b = p.tail<3>();
  const Eigen::Index K = static_cast<Eigen::Index>(u.size());
  r.resize(K);
  if (J) J->resize(K, 9);
  for (Eigen::Index k = 0; k < K; ++k) {
    const Vec3 y = u[static_cast<std::size_t>(k)] - b, w = M * y;
    r(k) = w.squaredNorm() - 1.0;
    if (J) {
      auto row = J->row(k);
      row(0) = 2 * w.x() * y.x();
      row(1) = 2 * (w.x() * y.y() + w.y() * y.x());
      row(2) = 2 * (w.x() * y.z() + w.z() * y.x());
      row(3) = 2 * w.y() * y.y();
      row(4) = 2 * (w.y() * y.z() + w.z() * y.y());
      row(5) = 2 * w.z() * y.z();
      row.tail<3>() = (-2.0 * (M * w)).transpose();
    }
  }
  return r.squaredNorm();
}

}  // namespace

std::vector<SampleRange> detect_static_accelerometer(const Vec3Stream &raw, const AccStaticOptions &o) {
  check_stream(raw, "accelerometer", 2, !o.file_order);
  const std::vector<double> ma = centred_moving_average_norm(raw, o.window_s);
  const double span = std::floor(o.min_duration_s / mean_dt(raw));  // samples
  std::vector<SampleRange> out;
  bool open = false;
  std::size_t first = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const bool stat = std::abs(raw.v[i].norm() - ma[i]) < o.threshold;
    if (stat) {
      if (!open) first = i;
      open = true;
    } else {
      if (open && static_cast<double>(i - 1 - first) > span) out.push_back({first, i});
      open = false;
    }
  }
  const std::size_t n = raw.size();
  if (open && o.count_final_run && static_cast<double>(n - 1 - first) > span) out.push_back({first, n});
  return out;
}

AccCalibration fit_accelerometer(const std::vector<Vec3> &means, const AccCalibrationOptions &o) {
  const std::size_t need = std::max<std::size_t>(9, o.min_segments);
  if (means.size() < need)
    throw Error("accelerometer calibration: " + std::to_string(means.size()) + " static orientations, at least " +
                std::to_string(need) + " needed for the 9 parameters");
  if (!(o.gravity > 0.0) || !std::isfinite(o.gravity))
    throw Error("accelerometer calibration: gravity must be positive and finite, got " + format_number(o.gravity, 6));
  double nu = 0.0;
  for (std::size_t k = 0; k < means.size(); ++k) {
    if (!means[k].allFinite()) throw Error("accelerometer calibration: static mean " + std::to_string(k) + " is not finite");
    nu += means[k].norm();
  }
  nu /= static_cast<double>(means.size());
  if (!(nu > 0.0)) throw Error("accelerometer calibration: every static mean is zero");
  std::vector<Vec3> u;
  u.reserve(means.size());
  for (const Vec3 &v : means) u.push_back(v / nu);

  // Start: identity in normalised units, or the given guess through (3) inverted.
  Vec9 p = o.initial ? params_of(o.initial->M * (nu / o.gravity), o.initial->b / nu)
                     : params_of(Mat3::Identity(), Vec3::Zero());
  if (!p.allFinite()) throw Error("accelerometer calibration: non-finite initial guess");

  AccCalibration out;
  Eigen::VectorXd r, r_try;
  Eigen::MatrixXd J;
  double cost = residuals(u, p, r, &J);
  double mu = 1e-3;
  for (int it = 0; it < o.max_iterations; ++it) {
    out.iterations = it + 1;
    const Mat9 H = J.transpose() * J;
    const Vec9 grad = J.transpose() * r;
    if (grad.lpNorm<Eigen::Infinity>() == 0.0) {  // exact stationary point (e.g. noise-free data)
      out.converged = true;
      break;
    }
    Vec9 d = H.diagonal().cwiseMax(1e-30 * H.diagonal().maxCoeff());
    bool accepted = false;
    Vec9 step = Vec9::Zero();
    while (mu < 1e20) {
      Mat9 A = H;
      A.diagonal() += mu * d;
      step = -A.ldlt().solve(grad);
      const Vec9 p_try = p + step;
      const double c_try = residuals(u, p_try, r_try, nullptr);
      if (std::isfinite(c_try) && c_try <= cost) {
        p = p_try;
        cost = c_try;
        mu = std::max(mu / 10.0, 1e-15);
        accepted = true;
        break;
      }
      mu *= 10.0;
    }
    if (!accepted) {  // no decrease at any damping: at the minimum to rounding
      out.converged = true;
      break;
    }
    cost = residuals(u, p, r, &J);
    if (step.norm() <= o.tolerance * (p.norm() + o.tolerance)) {
      out.converged = true;
      break;
    }
  }
  if (!p.allFinite() || !std::isfinite(cost))
    throw Error("accelerometer calibration: the fit diverged (non-finite parameters)");

  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  const Eigen::VectorXd sv = svd.singularValues();
  out.rcond = sv(0) > 0.0 ? sv(sv.size() - 1) / sv(0) : 0.0;
  if (!(out.rcond >= kMinRcond))
    throw Error("accelerometer calibration: the " + std::to_string(means.size()) +
                " static orientations do not determine the 9 parameters (Jacobian rcond " +
                format_number(out.rcond, 3) + " < " + format_number(kMinRcond, 3) +
                "): hold the phone still in more, and more different, orientations");

  // (3)
  out.calibration.M = (o.gravity / nu) * sym_from(p);
  out.calibration.b = nu * p.tail<3>();
  out.segment_means = means;
  double sum2 = 0.0;
  for (const Vec3 &v : means) {
    const double e = out.calibration.apply(v).norm() - o.gravity;
    sum2 += e * e;
    out.max_residual = std::max(out.max_residual, std::abs(e));
  }
  out.rms_residual = std::sqrt(sum2 / static_cast<double>(means.size()));
  return out;
}

AccCalibration calibrate_accelerometer(const Vec3Stream &raw, const AccCalibrationOptions &o) {
  const std::string name = stream_name(raw, "accelerometer");
  const std::vector<SampleRange> segments = detect_static_accelerometer(raw, o.detection);
  const std::size_t need = std::max<std::size_t>(9, o.min_segments);
  if (segments.size() < need)
    throw Error(name + ": " + std::to_string(segments.size()) + " static segments found (| |a| - moving average over " +
                format_number(o.detection.window_s, 6) + " s | < " + format_number(o.detection.threshold, 6) +
                " for more than " + format_number(o.detection.min_duration_s, 6) + " s), at least " +
                std::to_string(need) + " needed: hold the phone still in more orientations");
  std::vector<Vec3> means;
  for (const SampleRange &s : segments) {
    Vec3 sum = Vec3::Zero();
    for (std::size_t i = s.begin; i < s.end; ++i) sum += raw.v[i];
    means.push_back(sum / static_cast<double>(s.size()));
  }
  AccCalibration out;
  try {
    out = fit_accelerometer(means, o);
  } catch (const Error &e) {
    throw Error(name + ": " + e.what());
  }
  out.segments = segments;
  return out;
}

}  // namespace attitude
