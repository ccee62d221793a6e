// Scoring a job: its estimates in the ground truth's frame, a recording's own statistics, the mean error.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <attitude/sensors/qsf.hpp>
#include <cmath>

#include "run_state.hpp"

namespace attitude {

// The estimates in the ground truth's frame (output_rotation applied), NaN where there is none.
void append_estimates(const Recording &r, const att_output *outs, std::size_t n, std::vector<Quat> &est) {
  const bool rotate = !r.output_rotation.isApprox(Quat::Identity(), 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(outs[i].valid & ATT_O_ATTITUDE))
      est.push_back(nan_quat());
    else
      est.push_back(rotate ? Quat((r.output_rotation * to_quat(outs[i].q)).normalized()) : to_quat(outs[i].q));
  }
}

std::vector<Quat> estimates(const Recording &r, const std::vector<att_output> &outs) {
  std::vector<Quat> est;
  est.reserve(outs.size());
  append_estimates(r, outs.data(), outs.size(), est);
  return est;
}

void apply_detectors(Recording &r, const std::vector<QsfDetector> &detectors) {
  if (detectors.empty() || r.samples.empty()) return;
  double mag_norm = r.has_reference ? r.mag_ref.norm() : 0.0, g = r.has_reference ? r.gravity : 0.0;
  for (const att_sample &s : r.samples) {
    if (!(mag_norm > 0) && (s.valid & ATT_S_MAG)) mag_norm = to_vec(s.mag).norm();
    if (!(g > 0) && (s.valid & ATT_S_ACCEL)) g = to_vec(s.accel).norm();
  }
  apply_qsf(r.samples, detectors, mag_norm, g);
}

RecordingStats recording_stats(const Recording &r) {
  RunningStats a, m;
  double t0 = INFINITY, t1 = -INFINITY;
  std::vector<att_sample> block;  // a packed recording's, read back block by block
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (r.stream && i % 4096 == 0) {
      block.resize(std::min<std::size_t>(4096, r.size() - i));
      r.stream->read(i, block.size(), block.data(), nullptr);
    }
    if (!r.score_mask.empty() && !r.score_mask[i]) continue;
    const att_sample &s = r.stream ? block[i % 4096] : r.samples[i];
    const double t = static_cast<double>(s.t_ns) * 1e-9;
    t0 = std::min(t0, t);
    t1 = std::max(t1, t);
    if (s.valid & ATT_S_ACCEL) {
      const double n = to_vec(s.accel).norm();
      if (std::isfinite(n)) a.add(n);
    }
    if (s.valid & ATT_S_MAG) {
      const double n = to_vec(s.mag).norm();
      if (std::isfinite(n)) m.add(n);
    }
  }
  RecordingStats st;
  st.n = std::max(a.count(), m.count());
  st.acc_norm_mean = a.mean();
  st.acc_norm_std = a.stddev();
  st.mag_norm_mean = m.mean();
  st.mag_norm_std = m.stddev();
  st.duration_s = t1 >= t0 ? t1 - t0 : 0.0;
  return st;
}

Quat mean_error(const std::vector<Quat> &est, const std::vector<Quat> &truth, const std::vector<uint8_t> &mask) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < est.size() && i < truth.size(); ++i) {
    if ((!mask.empty() && !mask[i]) || !is_finite(est[i]) || !is_finite(truth[i])) continue;
    const Quat e = est[i] * truth[i].conjugate();
    const Eigen::Vector4d v(e.w(), e.x(), e.y(), e.z());
    M += v * v.transpose();
    ++n;
  }
  if (n == 0) return Quat::Identity();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(M);
  const Eigen::Vector4d v = es.eigenvectors().col(3);
  return Quat(v[0], v[1], v[2], v[3]).normalized();
}

}  // namespace attitude
