// Sensor calibration from dedicated calibration recordings (offline).
//
// Every sensor uses the model  x = M (x_raw - b)  (M 3x3, b a 3-vector in the raw unit):
//   - magnetometer: general ellipsoid fit (hard iron b = centre, soft iron M), M rescaled so that the mean
//     calibrated norm is a reference field magnitude (the WMM value, 47.056 uT for the benchmark);
//   - accelerometer: Frosio et al. 2009 autocalibration (9 parameters, M symmetric) on the means of the
//     static segments, M scaled so that a static reading has the norm of gravity;
//   - gyroscope: static bias (M = I, b = mean of the static samples).
// The rules follow the smartphone benchmark of Michel et al. (docs/benchmark-protocol.md section 3.5): the same
// static-segment detectors, windows and thresholds, with the benchmark's values as defaults.
//
// Inputs are Vec3Stream (t in s, strictly increasing; values in the sensor's unit). Every function checks
// its input and throws attitude::Error naming the stream, the sample and the problem (non-finite value,
// times not increasing, too few samples or segments, degenerate fit); results are always finite.
// Which calibration a pipeline uses for each sensor (raw, OS-provided, own) is the pipeline's choice;
// CalibrationSet only carries the parameters, and reads/writes them as YAML.
#pragma once

#include <attitude/core/rotation.hpp>
#include <attitude/core/stream.hpp>

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace attitude {

// x = M (x_raw - b).
struct SensorCalibration {
  Mat3 M = Mat3::Identity();
  Vec3 b = Vec3::Zero();
  Vec3 apply(const Vec3 &raw) const { return M * (raw - b); }
};

// A copy of `raw` with every value calibrated (same name and times).
Vec3Stream apply_calibration(const Vec3Stream &raw, const SensorCalibration &c);

// Samples [begin, end) of a stream (indices), e.g. one static segment.
struct SampleRange {
  std::size_t begin = 0, end = 0;
  std::size_t size() const { return end - begin; }
};

// The benchmark's centred moving average of |v_i|: the mean of |v_j| for j in [i - h, i + h] clipped to the
// stream, with half-window h = floor(window_s / mean_dt / 2) samples and mean_dt the mean sample spacing.
std::vector<double> centred_moving_average_norm(const Vec3Stream &s, double window_s);
// h as above (0 for fewer than two samples).
std::size_t moving_average_half_window(const Vec3Stream &s, double window_s);

// ------------------------------------------------------------------------------------------------------
// Magnetometer

struct MagCalibrationOptions {
  // uT. The calibrated field's mean norm over the recording is set to this value. <= 0 keeps the ellipsoid
  // normalisation alone (M = V diag(min r / r_i) V^T: calibrated norm = the smallest radius).
  double reference_norm = 47.056;
  // Accept times that do not increase (the samples are a sequence in file order: a calibration recording
  // read with TimeOrder::file_order). false: such a time is an Error.
  bool file_order = false;
};

struct MagCalibration {
  SensorCalibration calibration;  // b = ellipsoid centre (uT), M = s V diag(min r / r_i) V^T
  Vec3 radii = Vec3::Zero();      // semi-axes of the fitted ellipsoid (raw unit), radii(i) along axes.col(i)
  Mat3 axes = Mat3::Identity();   // orthonormal columns: the ellipsoid's axes
  double scale = 1.0;             // s = reference_norm / mean |V diag(min r / r_i) V^T (x - b)| (1 if no reference)
  std::size_t samples = 0;
  // Quality, on the calibration recording itself:
  double rms_norm_error = 0.0;  // uT, sqrt(mean (|M (x - b)| - reference)^2) (reference: the mean norm if none)
  double max_norm_error = 0.0;  // uT, max | |M (x - b)| - reference |
  double coverage = 0.0;        // fraction of 72 equal-area cells of the sphere that hold a calibrated direction
  int octants = 0;              // how many of the 8 octants hold a calibrated direction
  double fit_rcond = 0.0;       // smallest / largest singular value of the fit's (scaled) design matrix
};

// Throws Error for fewer than 9 samples, a non-finite value, coplanar (rank-deficient) data, or a fitted
// quadric that is not an ellipsoid (not positive definite).
MagCalibration calibrate_magnetometer(const Vec3Stream &raw, const MagCalibrationOptions &options = {});

// ------------------------------------------------------------------------------------------------------
// Accelerometer

struct AccStaticOptions {
  double window_s = 0.2;        // moving-average window (s): half-window floor(window_s / mean_dt / 2)
  double threshold = 0.2;       // m/s^2: sample i is static when | |a_i| - MA_i | < threshold
  double min_duration_s = 1.0;  // a run of static samples is a segment if it lasts more than this
  // The benchmark closes a run only on a non-static sample, so a run still open at the end of the recording
  // is not a segment (false, the default). true counts it like any other run.
  bool count_final_run = false;
  bool file_order = false;  // accept times that do not increase (as MagCalibrationOptions::file_order)
};

// The benchmark's detector: maximal runs of static samples whose index span (last - first) exceeds
// floor(min_duration_s / mean_dt) samples (see count_final_run for a run open at the end).
std::vector<SampleRange> detect_static_accelerometer(const Vec3Stream &raw, const AccStaticOptions &options = {});

struct AccCalibrationOptions {
  AccStaticOptions detection;
  double gravity = 9.805753;  // m/s^2, |a| of a calibrated static reading (benchmark: Grenoble, WMM context)
  std::size_t min_segments = 9;  // 9 parameters: at least 9 static orientations (never below 9)
  int max_iterations = 200;      // Levenberg-Marquardt iterations
  double tolerance = 1e-9;       // stop when the step is below tolerance * (|p| + tolerance) (normalised p)
  // Initial guess in the result's units. Unset: M = (gravity / nu) I, b = 0 with nu the mean norm of the
  // static means (the identity once the data are normalised, which is where a phone's calibration is).
  std::optional<SensorCalibration> initial;
};

struct AccCalibration {
  SensorCalibration calibration;    // a = M (v - b), M symmetric
  std::vector<SampleRange> segments;   // the static segments used
  std::vector<Vec3> segment_means;     // raw mean of each segment (the fit's data)
  // Quality:
  double rms_residual = 0.0;  // m/s^2, sqrt(mean over segments (|M (v_k - b)| - gravity)^2)
  double max_residual = 0.0;  // m/s^2, max over segments | |M (v_k - b)| - gravity |
  double rcond = 0.0;         // reciprocal condition number of the fit's Jacobian at the solution
  int iterations = 0;
  bool converged = false;     // the step criterion was met within max_iterations
};

// Frosio et al. 2009 on given static means (any number >= min_segments; M maps the unit of `means` to the
// unit of `gravity`, b is in the unit of `means`). Throws Error if there are too few means, a non-finite one, or if the means do not determine the
// 9 parameters (rcond < 1e-10, e.g. all in one orientation).
AccCalibration fit_accelerometer(const std::vector<Vec3> &means, const AccCalibrationOptions &options = {});

// Static detection, segment means and the fit. Throws Error naming how many segments were found when there
// are fewer than min_segments.
AccCalibration calibrate_accelerometer(const Vec3Stream &raw, const AccCalibrationOptions &options = {});

// ------------------------------------------------------------------------------------------------------
// Gyroscope

struct GyroStaticOptions {
  double window_s = 0.2;        // moving-average window (s), as for the accelerometer
  double threshold = 0.15;      // rad/s: sample i is static when MA_i(|w|) < threshold
  double merge_gap_s = 0.3;     // segments whose gap t(first of next) - t(last) is below this are merged
  double min_duration_s = 2.0;  // merged segments with t(last) - t(first) below this are dropped
  // The benchmark never applies min_duration_s to the last segment (its loop only tests a segment when it
  // has a successor). true reproduces that; false applies the rule to every segment.
  bool keep_last_segment = true;
  bool file_order = false;  // accept times that do not increase (as MagCalibrationOptions::file_order)
};

// Maximal runs of static samples, merged across short gaps (the merged segment includes the gap's
// samples, as in the benchmark), then short ones dropped.
std::vector<SampleRange> detect_static_gyroscope(const Vec3Stream &raw, const GyroStaticOptions &options = {});

struct GyroCalibration {
  SensorCalibration calibration;  // M = I, b = mean of the samples of all static segments (rad/s)
  std::vector<SampleRange> segments;
  // Quality:
  std::size_t static_samples = 0;
  double static_duration_s = 0.0;  // sum over segments of t(last) - t(first)
  Vec3 stddev = Vec3::Zero();      // rad/s, per-axis sample standard deviation of the static samples
};

// Throws Error if no static segment is found.
GyroCalibration calibrate_gyroscope(const Vec3Stream &raw, const GyroStaticOptions &options = {});

// ------------------------------------------------------------------------------------------------------
// A calibration set: one (M, b) per sensor, e.g. the benchmark's "Nexus5_d1".

struct CalibrationSet {
  std::string name;
  SensorCalibration accelerometer, gyroscope, magnetometer;
};

// YAML form (every key optional except that unknown keys are errors; a missing sensor is the identity):
//   name: Nexus5_d1
//   magnetometer:
//     M: [[m00, m01, m02], [m10, m11, m12], [m20, m21, m22]]   # rows
//     b: [bx, by, bz]
//   accelerometer: { M: ..., b: ... }
//   gyroscope: { b: [...] }
// Numbers are written with 17 significant digits, so a write/read round trip is exact.
std::string to_yaml(const CalibrationSet &set);
// `source` names the text in messages ("<source>:<line>:<col>: ...").
CalibrationSet calibration_set_from_yaml(const std::string &text, const std::string &source);
CalibrationSet read_calibration_set(const std::string &path);
void write_calibration_set(const std::string &path, const CalibrationSet &set);

// Human-readable, one sensor per block.
std::ostream &operator<<(std::ostream &os, const SensorCalibration &c);
std::ostream &operator<<(std::ostream &os, const CalibrationSet &set);

}  // namespace attitude
