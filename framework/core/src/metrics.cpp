#include <algorithm>
#include <attitude/core/metrics.hpp>
#include <cmath>

namespace attitude {

void RunningStats::add(double x) {
  ++n_;
  const double d = x - mean_;
  mean_ += d / static_cast<double>(n_);
  m2_ += d * (x - mean_);
  sumsq_ += x * x;
}

double RunningStats::stddev() const {
  return n_ > 1 ? std::sqrt(m2_ / static_cast<double>(n_ - 1)) : 0.0;
}
double RunningStats::rms() const {
  return n_ ? std::sqrt(sumsq_ / static_cast<double>(n_)) : 0.0;
}

void ScoreSum::add_pair(const Quat &q, const Quat &g, const double *truth_norm) {
  constexpr double deg = 180.0 / M_PI;
  if (!is_finite(q) || !is_finite(g)) return;
  const BroadError b = broad_error(q, g);
  tot_.add(b.total * deg);
  head_.add(b.heading * deg);
  incl_.add(b.inclination * deg);
  qd_.add((truth_norm ? qad_scaled(q, g, *truth_norm) : qad(q, g)) * deg);
  const Euler e = euler_zyx(q), t = euler_zyx(g);
  yaw_.add(std::fabs(wrap_pi(e.yaw - t.yaw)) * deg);
  pitch_.add(std::fabs(wrap_pi(e.pitch - t.pitch)) * deg);
  roll_.add(std::fabs(wrap_pi(e.roll - t.roll)) * deg);
}

void ScoreSum::add(std::size_t i, const Quat &q, const Quat &g, const std::vector<uint8_t> &mask,
                   const std::vector<double> &truth_norm) {
  if (!mask.empty() && (i >= mask.size() || !mask[i])) return;
  add_pair(q, g, i < truth_norm.size() ? &truth_norm[i] : nullptr);
}

Scores ScoreSum::scores() const {
  Scores s;
  s.n = tot_.count();
  s.total_rmse = tot_.rms();
  s.heading_rmse = head_.rms();
  s.inclination_rmse = incl_.rms();
  s.qad_mean = qd_.mean();
  s.qad_std = qd_.stddev();
  s.qad_rmse = qd_.rms();
  s.yaw_mean = yaw_.mean();
  s.yaw_std = yaw_.stddev();
  s.pitch_mean = pitch_.mean();
  s.pitch_std = pitch_.stddev();
  s.roll_mean = roll_.mean();
  s.roll_std = roll_.stddev();
  return s;
}

Scores score(const std::vector<Quat> &est, const std::vector<Quat> &truth, const std::vector<uint8_t> &mask,
             const std::vector<double> &truth_norm) {
  ScoreSum sum;
  const std::size_t n = std::min(est.size(), truth.size());
  for (std::size_t i = 0; i < n; ++i) sum.add(i, est[i], truth[i], mask, truth_norm);
  return sum.scores();
}

const std::vector<MetricInfo> &metric_catalog() {
  static const std::vector<MetricInfo> k = {
      {"total_rmse", "total", "BROAD total error RMSE, deg", &Scores::total_rmse},
      {"heading_rmse", "heading", "BROAD heading error RMSE, deg", &Scores::heading_rmse},
      {"inclination_rmse", "inclination", "BROAD inclination error RMSE, deg", &Scores::inclination_rmse},
      {"qad_mean", "qad", "mean quaternion angle difference, deg", &Scores::qad_mean},
      {"qad_std", "qad_std", "standard deviation of the QAD, deg", &Scores::qad_std},
      {"qad_rmse", "qad_rmse", "RMS of the QAD, deg", &Scores::qad_rmse},
      {"yaw_mean", "yaw", "mean absolute yaw error, deg", &Scores::yaw_mean},
      {"yaw_std", "yaw_std", "standard deviation of the absolute yaw error, deg", &Scores::yaw_std},
      {"pitch_mean", "pitch", "mean absolute pitch error, deg", &Scores::pitch_mean},
      {"pitch_std", "pitch_std", "standard deviation of the absolute pitch error, deg", &Scores::pitch_std},
      {"roll_mean", "roll", "mean absolute roll error, deg", &Scores::roll_mean},
      {"roll_std", "roll_std", "standard deviation of the absolute roll error, deg", &Scores::roll_std},
  };
  return k;
}

const std::vector<RecordingStatInfo> &recording_stat_catalog() {
  static const std::vector<RecordingStatInfo> k = {
      {"acc_norm_mean", "|a| mean", "mean accelerometer norm, m/s^2", &RecordingStats::acc_norm_mean},
      {"acc_norm_std", "|a| std", "standard deviation of the accelerometer norm, m/s^2 (external accelerations)",
       &RecordingStats::acc_norm_std},
      {"mag_norm_mean", "|m| mean", "mean magnetometer norm, uT", &RecordingStats::mag_norm_mean},
      {"mag_norm_std", "|m| std", "standard deviation of the magnetometer norm, uT (magnetic perturbations)",
       &RecordingStats::mag_norm_std},
      {"duration_s", "duration", "time covered by the scored samples, s", &RecordingStats::duration_s},
  };
  return k;
}

const RecordingStatInfo *find_recording_stat(const std::string &id) {
  for (const auto &m : recording_stat_catalog())
    if (id == m.id) return &m;
  return nullptr;
}

const MetricInfo *find_metric(const std::string &id) {
  for (const auto &m : metric_catalog())
    if (id == m.id) return &m;
  return nullptr;
}

}  // namespace attitude
