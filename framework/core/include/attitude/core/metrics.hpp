// Scoring estimated attitudes against ground truth.
//
// Per sample, with q the estimate and g the ground truth (both q_world_from_body):
//   - BROAD's split of the earth-frame error q ⊗ g*: total, heading, inclination (see rotation.hpp);
//   - the seed paper's quaternion angle difference QAD and the absolute wrapped differences of the ZYX
//     yaw, pitch and roll.
// A sample counts when it is in the mask, the estimate exists (finite) and the ground truth is finite.
// RMSE = sqrt(mean(e^2)); MAE = mean(|e|); STD is the sample standard deviation (N - 1, as MATLAB's std).
// Every value is reported in degrees.
#pragma once

#include <attitude/core/rotation.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace attitude {

struct Scores {
  std::size_t n = 0;  // samples scored
  double total_rmse = 0, heading_rmse = 0, inclination_rmse = 0;
  double qad_mean = 0, qad_std = 0, qad_rmse = 0;
  double yaw_mean = 0, yaw_std = 0, pitch_mean = 0, pitch_std = 0, roll_mean = 0, roll_std = 0;
};

// Running mean and standard deviation (Welford), for aggregating over samples or recordings.
class RunningStats {
 public:
  void add(double x);
  std::size_t count() const { return n_; }
  double mean() const { return n_ ? mean_ : 0.0; }
  double stddev() const;  // N - 1
  double rms() const;

 private:
  std::size_t n_ = 0;
  double mean_ = 0, m2_ = 0, sumsq_ = 0;
};

// score() sample by sample, for estimates that come block by block and are not kept (docs/streaming.md):
// add() in the order of the samples gives bitwise the scores score() gives.
class ScoreSum {
 public:
  // Sample i's estimate q and ground truth g, skipped where score() skips it (outside the mask, not finite).
  void add(std::size_t i, const Quat &q, const Quat &g, const std::vector<uint8_t> &mask,
           const std::vector<double> &truth_norm = {});
  Scores scores() const;

 private:
  void add_pair(const Quat &q, const Quat &g, const double *truth_norm);
  RunningStats tot_, head_, incl_, qd_, yaw_, pitch_, roll_;
};

// est[i] may be NaN (no estimate); mask may be empty (= every sample). truth_norm, when not empty, gives the
// norm n of the quaternion each truth sample stands for in the QAD (Recording::truth_norm): the QAD is then
// acos(2 n^2 <q, g>^2 - 1) with q and g unit, as the smartphone benchmark's reference computes it.
Scores score(const std::vector<Quat> &est, const std::vector<Quat> &truth, const std::vector<uint8_t> &mask,
             const std::vector<double> &truth_norm = {});

// The metric ids a metrics sink can report, in their canonical order.
struct MetricInfo {
  const char *id;           // e.g. "total_rmse"
  const char *header;       // short column header, e.g. "total"
  const char *description;
  double Scores::*field;
};
const std::vector<MetricInfo> &metric_catalog();
const MetricInfo *find_metric(const std::string &id);

// Statistics of a recording's own data (not of a filter), over its scored samples: norms of the
// accelerometer (m/s^2) and magnetometer (uT), and the duration (s).
struct RecordingStats {
  std::size_t n = 0;
  double acc_norm_mean = 0, acc_norm_std = 0, mag_norm_mean = 0, mag_norm_std = 0, duration_s = 0;
};
struct RecordingStatInfo {
  const char *id;
  const char *header;
  const char *description;
  double RecordingStats::*field;
};
const std::vector<RecordingStatInfo> &recording_stat_catalog();
const RecordingStatInfo *find_recording_stat(const std::string &id);

}  // namespace attitude
