// Gyroscope calibration: static bias, as the smartphone benchmark computes it (docs/benchmark-protocol.md
// section 3.5). Model w = w_raw - b (M = I).
//
// Static detection: sample i is static when MA_i(|w|) < 0.15 rad/s, MA the centred moving average of |w|
// over 0.2 s. Runs of static samples separated by gaps t(first of next) - t(last) < 0.3 s are merged (the
// merged segment keeps the gap's samples: the benchmark averages whole index ranges), and merged segments
// with t(last) - t(first) < 2 s are dropped, except the last one by default (the benchmark tests a segment
// only when it has a successor). b = mean of all samples of the remaining segments.
#include "calibration_internal.hpp"

#include <attitude/core/error.hpp>
#include <attitude/sensors/calibration.hpp>

#include <cmath>

namespace attitude {

using namespace calibration_detail;

std::vector<SampleRange> detect_static_gyroscope(const Vec3Stream &raw, const GyroStaticOptions &o) {
  check_stream(raw, "gyroscope", 2, !o.file_order);
  const std::vector<double> ma = centred_moving_average_norm(raw, o.window_s);
  std::vector<SampleRange> runs;
  bool open = false;
  std::size_t first = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (ma[i] < o.threshold) {
      if (!open) first = i;
      open = true;
    } else {
      if (open) runs.push_back({first, i});
      open = false;
    }
  }
  if (open) runs.push_back({first, raw.size()});

  // Merge across short gaps (left to right: a gap is always between original runs).
  std::vector<SampleRange> merged;
  for (const SampleRange &r : runs) {
    if (!merged.empty() && raw.t[r.begin] - raw.t[merged.back().end - 1] < o.merge_gap_s)
      merged.back().end = r.end;
    else
      merged.push_back(r);
  }
  std::vector<SampleRange> out;
  for (std::size_t k = 0; k < merged.size(); ++k) {
    const SampleRange &s = merged[k];
    const bool last = k + 1 == merged.size();
    if ((last && o.keep_last_segment) || raw.t[s.end - 1] - raw.t[s.begin] >= o.min_duration_s) out.push_back(s);
  }
  return out;
}

GyroCalibration calibrate_gyroscope(const Vec3Stream &raw, const GyroStaticOptions &o) {
  const std::string name = stream_name(raw, "gyroscope");
  GyroCalibration out;
  out.segments = detect_static_gyroscope(raw, o);
  if (out.segments.empty())
    throw Error(name + ": no static segment (moving average of |w| over " + format_number(o.window_s, 6) + " s below " +
                format_number(o.threshold, 6) + " rad/s for at least " + format_number(o.min_duration_s, 6) + " s)");
  Vec3 sum = Vec3::Zero();
  for (const SampleRange &s : out.segments) {
    for (std::size_t i = s.begin; i < s.end; ++i) sum += raw.v[i];
    out.static_samples += s.size();
    out.static_duration_s += raw.t[s.end - 1] - raw.t[s.begin];
  }
  const Vec3 mean = sum / static_cast<double>(out.static_samples);
  Vec3 sq = Vec3::Zero();
  for (const SampleRange &s : out.segments)
    for (std::size_t i = s.begin; i < s.end; ++i) sq += (raw.v[i] - mean).cwiseAbs2();
  if (out.static_samples > 1) out.stddev = (sq / static_cast<double>(out.static_samples - 1)).cwiseSqrt();
  out.calibration.b = mean;
  return out;
}

}  // namespace attitude
