// libattitude_host, API version 2: recordings as the graphs read them, the program's metrics, and whole
// graph runs (attitude/host.h, "Recordings, scores and graphs"). Same conventions as host_api.cpp: every
// body runs in guard(); nothing the caller allocated is freed here.
#include <attitude/host.h>

#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/core/metrics.hpp>
#include <attitude/core/recording.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <attitude/io/broad.hpp>
#include <attitude/runner/output_dir.hpp>
#include <attitude/runner/runner.hpp>
#include <attitude/smartphone/pipeline.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "guard.hpp"

struct atth_recording {
  attitude::Recording rec;
  std::vector<std::pair<std::string, std::string>> info;  // rec.info, sorted by key (std::map order)
};

namespace {

using namespace attitude_host;
namespace fs = std::filesystem;
using attitude::Quat;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

atth_recording *wrap(attitude::Recording r) {
  auto *h = new atth_recording{std::move(r), {}};
  for (const auto &kv : h->rec.info) h->info.emplace_back(kv.first, kv.second);
  return h;
}

const atth_recording &rec_of(const atth_recording *r) {
  need(r, "recording");
  return *r;
}

void copy_vec(double *out, std::size_t i, const att_vec3 &v, bool present) {
  out[3 * i] = present ? v.x : kNaN;
  out[3 * i + 1] = present ? v.y : kNaN;
  out[3 * i + 2] = present ? v.z : kNaN;
}

}  // namespace

extern "C" {

ATTH_API atth_result atth_recording_read_broad(const char *path, atth_recording **out) {
  if (out) *out = nullptr;
  return guard("atth_recording_read_broad", [&] {
    need(path, "path");
    need(out, "out");
    std::error_code ec;
    if (!fs::exists(path, ec)) fail(ATTH_E_NOT_FOUND, std::string(path) + ": no such file");
    attitude::Recording r;
    try {
      r = attitude::read_broad(path);
    } catch (const attitude::Error &e) {
      fail(ATTH_E_LOAD, e.what());
    }
    *out = wrap(std::move(r));
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_recording_read_tyrex(const char *root, const char *wmm, const char *name, double rate_hz,
                                               atth_recording **out) {
  if (out) *out = nullptr;
  return guard("atth_recording_read_tyrex", [&] {
    need(root, "root");
    need(wmm, "wmm");
    need(name, "name");
    need(out, "out");
    if (!(rate_hz > 0) || !std::isfinite(rate_hz)) fail(ATT_E_INVALID_ARG, "rate_hz must be finite and > 0");
    attitude::TyrexOptions o;
    o.root = root;
    o.wmm_folder = wmm;
    o.rate_hz = rate_hz;
    std::vector<std::string> notices;
    std::vector<attitude::ManifestEntry> all;
    try {
      all = attitude::tyrex_selection(o, notices);
    } catch (const attitude::Error &e) {
      fail(ATTH_E_LOAD, e.what());
    }
    const attitude::ManifestEntry *hit = nullptr;
    for (const auto &e : all)
      if (e.recording == name) hit = &e;
    if (!hit)
      fail(ATTH_E_NOT_FOUND,
           "no recording '" + std::string(name) + "' under " + root + " (" + std::to_string(all.size()) + " present)");
    attitude::TyrexCalibrationCache cache;
    attitude::Recording r;
    try {
      r = attitude::build_tyrex_recording(o, *hit, cache);
    } catch (const attitude::Error &e) {
      fail(ATTH_E_LOAD, e.what());
    }
    *out = wrap(std::move(r));
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API void atth_recording_free(atth_recording *recording) {
  delete recording;
}

ATTH_API uint64_t atth_recording_size(const atth_recording *recording) {
  return guard_value("atth_recording_size", uint64_t{0}, [&] { return uint64_t{rec_of(recording).rec.size()}; });
}

ATTH_API const char *atth_recording_name(const atth_recording *recording) {
  return guard_value("atth_recording_name", static_cast<const char *>(nullptr),
                     [&] { return rec_of(recording).rec.name.c_str(); });
}

ATTH_API double atth_recording_rate_hz(const atth_recording *recording) {
  return guard_value("atth_recording_rate_hz", 0.0, [&] { return rec_of(recording).rec.rate_hz; });
}

ATTH_API uint32_t atth_recording_info_count(const atth_recording *recording) {
  return guard_value("atth_recording_info_count", uint32_t{0},
                     [&] { return static_cast<uint32_t>(rec_of(recording).info.size()); });
}

ATTH_API atth_result atth_recording_info_at(const atth_recording *recording, uint32_t i, const char **key,
                                            const char **value) {
  return guard("atth_recording_info_at", [&] {
    const atth_recording &r = rec_of(recording);
    if (i >= r.info.size())
      fail(ATTH_E_NOT_FOUND,
           "index " + std::to_string(i) + " out of range (" + std::to_string(r.info.size()) + " properties)");
    if (key) *key = r.info[i].first.c_str();
    if (value) *value = r.info[i].second.c_str();
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_recording_copy(const atth_recording *recording, int64_t *t_ns, double *gyro, double *accel,
                                         double *mag, uint32_t *flags, double *truth, uint8_t *scored) {
  return guard("atth_recording_copy", [&] {
    const attitude::Recording &r = rec_of(recording).rec;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const att_sample &s = r.samples[i];
      if (t_ns) t_ns[i] = s.t_ns;
      if (gyro) copy_vec(gyro, i, s.gyro, s.valid & ATT_S_GYRO);
      if (accel) copy_vec(accel, i, s.accel, s.valid & ATT_S_ACCEL);
      if (mag) copy_vec(mag, i, s.mag, s.valid & ATT_S_MAG);
      if (flags) flags[i] = s.valid;
      if (truth) {
        const Quat q = r.has_truth() ? r.truth[i] : Quat(kNaN, kNaN, kNaN, kNaN);
        truth[4 * i] = q.w(), truth[4 * i + 1] = q.x(), truth[4 * i + 2] = q.y(), truth[4 * i + 3] = q.z();
      }
      if (scored) scored[i] = r.has_truth() && (r.score_mask.empty() || r.score_mask[i]) ? 1 : 0;
    }
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_recording_output_rotation(const atth_recording *recording, double q[4]) {
  return guard("atth_recording_output_rotation", [&] {
    const Quat &o = rec_of(recording).rec.output_rotation;
    need(q, "q");
    q[0] = o.w(), q[1] = o.x(), q[2] = o.y(), q[3] = o.z();
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_recording_reference(const atth_recording *recording, double mag_ref[3], double *gravity) {
  return guard("atth_recording_reference", [&] {
    const attitude::Recording &r = rec_of(recording).rec;
    if (!r.has_reference) fail(ATTH_E_NO_ESTIMATE, "recording '" + r.name + "' has no reference vectors");
    if (mag_ref) mag_ref[0] = r.mag_ref.x(), mag_ref[1] = r.mag_ref.y(), mag_ref[2] = r.mag_ref.z();
    if (gravity) *gravity = r.gravity;
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API uint32_t atth_metric_count(void) {
  return static_cast<uint32_t>(attitude::metric_catalog().size());
}

ATTH_API const char *atth_metric_id(uint32_t i) {
  const auto &c = attitude::metric_catalog();
  return i < c.size() ? c[i].id : nullptr;
}

ATTH_API const char *atth_metric_unit(uint32_t i) {
  return i < attitude::metric_catalog().size() ? "deg" : nullptr;
}

ATTH_API atth_result atth_recording_score(const atth_recording *recording, const double *q_est, uint64_t n,
                                          int remove_offset, double *values, uint32_t capacity, uint64_t *scored) {
  return guard("atth_recording_score", [&] {
    const attitude::Recording &r = rec_of(recording).rec;
    need(q_est, "q_est");
    need(values, "values");
    const auto &catalog = attitude::metric_catalog();
    if (n != r.size())
      fail(ATT_E_INVALID_ARG,
           "n = " + std::to_string(n) + " estimates for a recording of " + std::to_string(r.size()) + " samples");
    if (capacity < catalog.size())
      fail(ATT_E_INVALID_ARG,
           "capacity " + std::to_string(capacity) + " < " + std::to_string(catalog.size()) + " metrics");
    // As the runner: the output rotation on the left, NaN rows unscored, optionally the mean error removed.
    const bool rotate = !r.output_rotation.isApprox(Quat::Identity(), 0.0);
    std::vector<Quat> est(r.size());
    for (std::size_t i = 0; i < r.size(); ++i) {
      const Quat q(q_est[4 * i], q_est[4 * i + 1], q_est[4 * i + 2], q_est[4 * i + 3]);
      est[i] = !attitude::is_finite(q) ? attitude::nan_quat() : rotate ? Quat((r.output_rotation * q).normalized()) : q;
    }
    attitude::Scores s;
    if (r.has_truth()) {
      if (remove_offset) {
        const Quat off = attitude::mean_error(est, r.truth, r.score_mask).conjugate();
        for (auto &q : est)
          if (attitude::is_finite(q)) q = off * q;
      }
      s = attitude::score(est, r.truth, r.score_mask);
    }
    for (std::size_t k = 0; k < catalog.size(); ++k) values[k] = s.n ? s.*(catalog[k].field) : kNaN;
    if (scored) *scored = s.n;
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_run_graph(const char *graph_path, const char *output_dir, uint32_t threads, char **run_json) {
  if (run_json) *run_json = nullptr;
  return guard("atth_run_graph", [&] {
    need(graph_path, "graph_path");
    auto join = [](const std::vector<std::string> &v) {
      std::string s;
      for (const auto &x : v) s += (s.empty() ? "" : "\n") + x;
      return s;
    };
    attitude::Graph g;
    try {
      g = attitude::parse_graph(graph_path);
    } catch (const attitude::GraphError &e) {
      fail(ATT_E_INVALID_ARG, join(e.problems()));
    } catch (const attitude::Error &e) {
      fail(ATT_E_INVALID_ARG, e.what());
    }
    // As atth_open(): the graph's folders, ATTITUDE_PLUGIN_PATH, then the folder beside this library (not the
    // calling program's, which PluginRegistry::default_folders() would give).
    std::vector<std::string> dirs = g.plugin_paths;
    if (const char *env = std::getenv("ATTITUDE_PLUGIN_PATH"); env && *env) {
      const std::string list(env);
      for (std::size_t b = 0; b <= list.size();) {
        const std::size_t e = std::min(list.find(':', b), list.size());
        if (e > b) dirs.push_back(list.substr(b, e - b));
        b = e + 1;
      }
    }
    if (const char *d = atth_default_plugin_dir(); d && *d) dirs.emplace_back(d);
    attitude::PluginRegistry reg;
    reg.scan(dirs);
    try {
      attitude::resolve_graph(g, reg);
    } catch (const attitude::GraphError &e) {
      fail(ATT_E_INVALID_ARG, join(e.problems()));
    }
    attitude::RunOptions opt;
    opt.output_dir = output_dir ? output_dir : "";
    opt.threads = threads;
    if (const auto bad = attitude::check_output_dir(g, attitude::output_dir_of(g, opt)); !bad.empty())
      fail(ATT_E_INVALID_ARG, join(bad));
    const attitude::RunSummary sum = attitude::run_graph(g, opt);
    if (run_json) {
      const std::string text = attitude::run_to_json(sum);
      char *p = static_cast<char *>(std::malloc(text.size() + 1));
      if (!p) throw std::bad_alloc();
      std::memcpy(p, text.c_str(), text.size() + 1);
      *run_json = p;
    }
    if (!sum.ok()) fail(ATT_E_INTERNAL, join(sum.problems));
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API void atth_free(void *p) {
  std::free(p);
}

}  // extern "C"
