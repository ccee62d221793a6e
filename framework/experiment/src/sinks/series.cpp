// The `series` sink: each job's errors over time, <dir>/<recording>/<filter>.csv, and the recording's own
// data over time, <dir>/<recording>/recording.csv (written by one shard), for the report's time plots.
#include <attitude/core/metrics.hpp>
#include <attitude/experiment/builtin_kinds.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "../kind_registry.hpp"
#include "sink_common.hpp"

namespace attitude {
namespace {

namespace fs = std::filesystem;
using namespace graph_yaml;

// Error series of one job (degrees): QAD, signed yaw/pitch/roll differences, BROAD's total/heading/
// inclination; and whether the sample is scored.
std::string series_csv(const Recording &r, const std::vector<Quat> &est, std::size_t every) {
  std::string s = "t,scored,qad,yaw,pitch,roll,total,heading,inclination\n";
  constexpr double deg = 180.0 / M_PI;
  char buf[256];
  for (std::size_t i = 0; i < est.size(); i += every) {
    const double t = static_cast<double>(r.samples[i].t_ns) * 1e-9;
    const bool scored = r.score_mask.empty() || r.score_mask[i];
    if (!is_finite(est[i]) || !r.has_truth() || !is_finite(r.truth[i])) {
      std::snprintf(buf, sizeof buf, "%.6f,%d,nan,nan,nan,nan,nan,nan,nan\n", t, scored ? 1 : 0);
    } else {
      const Euler e = euler_zyx(est[i]), g = euler_zyx(r.truth[i]);
      const BroadError b = broad_error(est[i], r.truth[i]);
      std::snprintf(buf, sizeof buf, "%.6f,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", t, scored ? 1 : 0,
                    (i < r.truth_norm.size() ? qad_scaled(est[i], r.truth[i], r.truth_norm[i]) : qad(est[i], r.truth[i])) * deg,
                    wrap_pi(e.yaw - g.yaw) * deg, wrap_pi(e.pitch - g.pitch) * deg,
                    wrap_pi(e.roll - g.roll) * deg, b.total * deg, b.heading * deg, b.inclination * deg);
    }
    s += buf;
  }
  return s;
}

// The recording's own data over time: norms of the accelerometer and magnetometer.
std::string recording_series_csv(const Recording &r, std::size_t every) {
  std::string s = "t,scored,acc_norm,mag_norm\n";
  char buf[160];
  for (std::size_t i = 0; i < r.size(); i += every) {
    const att_sample &x = r.samples[i];
    const double a = (x.valid & ATT_S_ACCEL) ? to_vec(x.accel).norm() : std::nan("");
    const double m = (x.valid & ATT_S_MAG) ? to_vec(x.mag).norm() : std::nan("");
    std::snprintf(buf, sizeof buf, "%.6f,%d,%.6g,%.6g\n", static_cast<double>(x.t_ns) * 1e-9,
                  (r.score_mask.empty() || r.score_mask[i]) ? 1 : 0, a, m);
    s += buf;
  }
  return s;
}

std::shared_ptr<const Sink> parse(Ctx &c, const YAML::Node &e, const std::string &f) {
  auto s = std::make_shared<SeriesSink>();
  parse_recording_files(c, e, f, s->dir, s->recordings, s->every);
  return s;
}

}  // namespace

void SeriesSink::recording(const Recording &r, std::size_t index, const SinkRun &run,
                           std::vector<std::string> &files) const {
  // Once per recording: one shard writes each.
  if (!selected(recordings, r.name) || (run.shards > 1 && index % run.shards != run.shard)) return;
  const std::string path = (fs::path(run.out_dir) / dir / safe_name(r.name) / "recording.csv").string();
  write_file_atomic(path, recording_series_csv(r, every));
  files.push_back(path);
}

void SeriesSink::job(const Recording &r, const std::vector<Quat> &est, const std::string &label, const SinkRun &run,
                     std::vector<std::string> &files) const {
  if (!selected(recordings, r.name)) return;
  const std::string path = (fs::path(run.out_dir) / dir / safe_name(r.name) / (safe_name(label) + ".csv")).string();
  write_file_atomic(path, series_csv(r, est, every));
  files.push_back(path);
}

SinkKind series_sink_kind() {
  return {"series", {"type", "dir", "recordings", "every"}, parse};
}

}  // namespace attitude
