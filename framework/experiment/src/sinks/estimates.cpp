// The `estimates` sink: each job's estimated quaternions (in the ground truth's frame), one CSV file per
// recording and filter: <dir>/<recording>/<filter>.csv with t,qw,qx,qy,qz.
#include <attitude/experiment/builtin_kinds.hpp>
#include <cstdio>
#include <filesystem>

#include "../kind_registry.hpp"
#include "sink_common.hpp"

namespace attitude {
namespace {

namespace fs = std::filesystem;
using namespace graph_yaml;

std::string estimates_csv(const Recording &r, const std::vector<Quat> &est) {
  std::string s = "t,qw,qx,qy,qz\n";
  s.reserve(est.size() * 64);
  char buf[192];
  for (std::size_t i = 0; i < est.size(); ++i) {
    const double t = static_cast<double>(r.samples[i].t_ns) * 1e-9;
    const Quat &q = est[i];
    if (is_finite(q))
      std::snprintf(buf, sizeof buf, "%.9f,%.12g,%.12g,%.12g,%.12g\n", t, q.w(), q.x(), q.y(), q.z());
    else
      std::snprintf(buf, sizeof buf, "%.9f,nan,nan,nan,nan\n", t);
    s += buf;
  }
  return s;
}

std::shared_ptr<const Sink> parse(Ctx &c, const YAML::Node &e, const std::string &f) {
  auto s = std::make_shared<EstimatesSink>();
  std::size_t every = 1;  // accepted (the series sink's key), unused
  parse_recording_files(c, e, f, s->dir, s->recordings, every);
  return s;
}

}  // namespace

void EstimatesSink::job(const Recording &r, const std::vector<Quat> &est, const std::string &label, const SinkRun &run,
                        std::vector<std::string> &files) const {
  if (!selected(recordings, r.name)) return;
  const std::string path = (fs::path(run.out_dir) / dir / safe_name(r.name) / (safe_name(label) + ".csv")).string();
  write_file_atomic(path, estimates_csv(r, est));
  files.push_back(path);
}

SinkKind estimates_sink_kind() {
  return {"estimates", {"type", "dir", "recordings", "every"}, parse};
}

}  // namespace attitude
