#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/core/json.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/core/sha256.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/provenance.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/io/table_writer.hpp>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

namespace attitude {
namespace {

namespace fs = std::filesystem;

const std::vector<std::pair<const char *, double Scores::*>> &score_fields() {
  static const std::vector<std::pair<const char *, double Scores::*>> f = [] {
    std::vector<std::pair<const char *, double Scores::*>> v;
    for (const auto &m : metric_catalog()) v.emplace_back(m.id, m.field);
    return v;
  }();
  return f;
}

// Scores over no sample (nothing to score, or not computed) are null, not 0: a script must not read them as
// perfect; `why_none` then says why (as "not_scored").
Json scores_doc(const Scores &s, const char *why_none) {
  Json o = Json::object();
  o["n"] = s.n;
  for (const auto &[id, field] : score_fields()) o[id] = s.n ? Json(s.*field) : Json();
  if (s.n == 0) o["not_scored"] = why_none;
  return o;
}

// Why a job's scores (offset_removed: those without the mean error) are null.
const char *why_not_scored(const JobResult &j, bool offset_removed) {
  if (!j.ok) return "the job did not finish";
  if (offset_removed && j.scores.n > 0) return "not computed: no sink of the graph sets remove_offset";
  return "no scored sample has both an estimate and finite ground truth";
}

Scores scores_from(const Json &n, const std::string &where) {
  Scores s;
  s.n = json_uint(n, "n", where);
  for (const auto &[id, field] : score_fields()) s.*field = json_number_or_nan(n, id, where);
  return s;
}

Json pairs_doc(const std::vector<std::pair<std::string, std::string>> &kv) {
  Json o = Json::object();
  for (const auto &[k, v] : kv) o[k] = v;
  return o;
}

std::string job_json(const JobResult &j, const std::vector<std::string> *files) {
  Json o = Json::object();
  o["index"] = j.index;
  o["filter"] = j.filter_label;
  o["filter_index"] = j.filter_index;
  o["param_set"] = j.param_set;
  o["params"] = pairs_doc(j.param_labels);
  o["recording"] = j.recording;
  o["recording_index"] = j.recording_index;
  o["ok"] = j.ok;
  o["error"] = j.error;
  o["seconds"] = j.seconds;
  o["samples"] = j.samples;
  o["scores"] = scores_doc(j.scores, why_not_scored(j, false));
  o["scores_offset_removed"] = scores_doc(j.scores_offset_removed, why_not_scored(j, true));
  if (files) o["files"] = *files;
  return json_inline(o, {{"scores", "\n     "}, {"scores_offset_removed", "\n     "}});
}

Json recording_doc(const RecordingSummary &r) {
  Json o = Json::object();
  o["name"] = r.name;
  o["input"] = r.input;
  o["ok"] = r.ok;
  o["error"] = r.error;
  Json files = Json::array();
  for (const auto &f : r.files) files.push_back(Json{{"path", f.path}, {"bytes", f.bytes}});
  o["files"] = files;
  Json info = Json::object();
  for (const auto &[k, v] : r.info) info[k] = v;
  o["info"] = info;
  Json stats = Json::object();
  stats["n"] = r.stats.n;
  for (const auto &st : recording_stat_catalog()) stats[st.id] = r.stats.*(st.field);
  o["stats"] = stats;
  return o;
}

Json selection_doc(const SelectionRecord &r) {
  Json o = Json::object();
  o["by"] = r.by;
  o["metric"] = r.metric;
  o["offset_removed"] = r.offset_removed;
  o["problem"] = r.problem;
  Json folds = Json::object();
  for (const auto &[value, recordings] : r.folds) folds[value] = recordings;
  o["folds"] = folds;
  return o;
}

// A top-level list of run.json: an element per line (after `separator`), "[\n  ]" when empty.
std::string listed(const std::vector<std::string> &elements, const char *separator = ",") {
  std::string o = "[";
  for (std::size_t i = 0; i < elements.size(); ++i) o += (i ? separator : "") + std::string("\n    ") + elements[i];
  return o + "\n  ]";
}

// A {"key": "text", ...} object as pairs, in its order.
std::vector<std::pair<std::string, std::string>> string_pairs(const Json &o, const char *key,
                                                              const std::string &where) {
  const Json &m = json_field(o, key, where);
  if (!m.is_object()) throw Error(where + ": field '" + key + "': an object expected, not " + m.type_name());
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto &[k, v] : m.items()) {
    if (!v.is_string())
      throw Error(where + ": field '" + key + "': '" + k + "': a string expected, not " + v.type_name());
    out.emplace_back(k, v.get<std::string>());
  }
  return out;
}

JobResult job_from(const Json &j, const std::string &where_in) {
  JobResult x;
  x.index = json_uint(j, "index", where_in);
  const std::string where = where_in + " " + std::to_string(x.index);
  x.filter_label = json_string(j, "filter", where);
  x.filter_index = json_uint(j, "filter_index", where);
  x.param_set = json_uint(j, "param_set", where);
  x.param_labels = string_pairs(j, "params", where);
  x.recording = json_string(j, "recording", where);
  x.recording_index = json_uint(j, "recording_index", where);
  x.ok = json_bool(j, "ok", where);
  x.error = json_string(j, "error", where);
  const double seconds = json_number_or_nan(j, "seconds", where);
  x.seconds = std::isnan(seconds) ? 0.0 : seconds;
  x.samples = json_uint(j, "samples", where);
  x.scores = scores_from(json_field(j, "scores", where), where + ": scores");
  x.scores_offset_removed =
      scores_from(json_field(j, "scores_offset_removed", where), where + ": scores_offset_removed");
  return x;
}

RecordingSummary recording_from(const Json &r, std::size_t k) {
  const std::string where = "recording " + std::to_string(k);
  RecordingSummary x;
  x.name = json_string(r, "name", where);
  x.input = json_string(r, "input", where);
  x.ok = json_bool(r, "ok", where);
  x.error = json_string(r, "error", where);
  if (json_optional(r, "files"))
    for (const Json &f : json_array(r, "files", where))
      x.files.push_back({json_string(f, "path", where + ": files"), json_uint(f, "bytes", where + ": files")});
  for (auto &[key, v] : string_pairs(r, "info", where)) x.info[key] = v;
  const Json &st = json_field(r, "stats", where);
  x.stats.n = json_uint(st, "n", where + ": stats");
  for (const auto &stat : recording_stat_catalog())
    x.stats.*(stat.field) = json_number_or_nan(st, stat.id, where + ": stats");
  return x;
}

}  // namespace

std::string graph_hash(const Graph &g) { return text_hash(g.text); }

std::string text_hash(const std::string &text) {
  return sha256_hex(text);
}

bool is_legacy_graph_hash(const std::string &hash) {
  return hash.size() == 16 && hash.find_first_not_of("0123456789abcdef") == std::string::npos;
}

std::string run_to_json(const RunSummary &s) {
  // A key per line; the recordings, jobs, selections and problems an element per line, each element on one.
  std::vector<std::pair<std::string, std::string>> top;
  top.emplace_back("format", json_quote("attitude-run/1"));
  top.emplace_back("experiment", json_quote(s.experiment));
  top.emplace_back("attitude_version", json_quote(s.attitude_version));
  if (!s.attitude_revision.empty()) top.emplace_back("attitude_revision", json_quote(s.attitude_revision));
  top.emplace_back("graph", json_quote(s.graph_path));
  top.emplace_back("graph_hash", json_quote(s.graph_hash));
  top.emplace_back("graph_text", json_quote(s.graph_text));
  top.emplace_back("filters", filters_json(s.filters));
  top.emplace_back("shard", std::to_string(s.shard));
  top.emplace_back("shards", std::to_string(s.shards));
  top.emplace_back("jobs_total", std::to_string(s.jobs_total));
  std::vector<std::string> items;
  for (const auto &r : s.recordings) items.push_back(json_inline(recording_doc(r)));
  top.emplace_back("recordings", listed(items));
  items.clear();
  for (const auto &j : s.jobs) items.push_back(job_json(j, nullptr));
  top.emplace_back("jobs", listed(items));
  top.emplace_back("interrupted", s.interrupted ? "true" : "false");
  if (!s.selections.empty()) {
    items.clear();
    for (const auto &r : s.selections) items.push_back(json_inline(selection_doc(r)));
    top.emplace_back("selections", listed(items));
  }
  top.emplace_back("problems", listed(s.problems.empty() ? std::vector<std::string>{} : [&] {
    std::vector<std::string> p;
    for (const auto &x : s.problems) p.push_back(json_quote(x));
    return p;
  }(), ", "));
  std::string o = "{";
  for (std::size_t i = 0; i < top.size(); ++i)
    o += (i ? ",\n  " : "\n  ") + json_quote(top[i].first) + ": " + top[i].second;
  return o + "\n}\n";
}

RunSummary read_run_json(const std::string &path) {
  const Json n = read_json_file(path);
  const Json *format = json_optional(n, "format");
  if (!format || *format != "attitude-run/1")
    throw Error(path + ": not an attitude run file (format attitude-run/1 expected)");
  RunSummary s;
  try {
    const std::string top = "run";
    s.experiment = json_string(n, "experiment", top);
    s.graph_path = json_string(n, "graph", top);
    s.graph_hash = json_string(n, "graph_hash", top);
    // Provenance (absent from run files written before it was recorded).
    if (json_optional(n, "attitude_version")) s.attitude_version = json_string(n, "attitude_version", top);
    if (json_optional(n, "attitude_revision")) s.attitude_revision = json_string(n, "attitude_revision", top);
    if (json_optional(n, "graph_text")) s.graph_text = json_string(n, "graph_text", top);
    if (const Json *f = json_optional(n, "filters")) s.filters = filters_from(*f, top);
    s.shard = json_uint(n, "shard", top);
    s.shards = json_uint(n, "shards", top);
    s.jobs_total = json_uint(n, "jobs_total", top);
    for (const Json &r : json_array(n, "recordings", top))
      s.recordings.push_back(recording_from(r, s.recordings.size()));
    for (const Json &j : json_array(n, "jobs", top)) s.jobs.push_back(job_from(j, "job"));
    for (const Json &p : json_array(n, "problems", top)) {
      if (!p.is_string()) throw Error("problems: a string expected, not " + std::string(p.type_name()));
      s.problems.push_back(p.get<std::string>());
    }
    s.interrupted = json_optional(n, "interrupted") && json_bool(n, "interrupted", top);
  } catch (const Error &e) {
    throw Error(path + ": malformed run file: " + e.what());
  }
  for (const JobResult &j : s.jobs)
    if (j.recording_index >= s.recordings.size())
      throw Error(path + ": job " + std::to_string(j.index) + ": unknown recording");
  return s;
}

std::string job_to_json(const JobResult &j, const std::vector<std::string> &files) { return job_json(j, &files); }

JobResult job_from_json(const std::string &text, std::vector<std::string> &files) {
  try {
    const Json n = parse_json(text, "job result");
    JobResult j = job_from(n, "job");
    files.clear();
    if (json_optional(n, "files"))
      for (const Json &f : json_array(n, "files", "job")) {
        if (!f.is_string()) throw Error("job: files: a string expected");
        files.push_back(f.get<std::string>());
      }
    return j;
  } catch (const Error &e) {
    throw Error(std::string("malformed job result: ") + e.what());
  }
}

RunSummary merge_runs(const std::vector<RunSummary> &shards, const std::vector<std::string> &names) {
  if (shards.empty()) throw Error("merge: no shard folders given");
  const RunSummary &a = shards[0];
  std::set<std::size_t> seen_shards;
  RunSummary m;
  m.experiment = a.experiment;
  m.graph_path = a.graph_path;
  m.graph_hash = a.graph_hash;
  m.graph_text = a.graph_text;
  m.attitude_version = a.attitude_version;
  m.attitude_revision = a.attitude_revision;
  m.filters = a.filters;
  m.shards = 1;
  m.jobs_total = a.jobs_total;
  m.recordings = a.recordings;
  std::map<std::size_t, JobResult> jobs;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const RunSummary &s = shards[i];
    if (is_legacy_graph_hash(s.graph_hash) != is_legacy_graph_hash(a.graph_hash)) {
      const std::string &old_one = is_legacy_graph_hash(s.graph_hash) ? names[i] : names[0];
      throw Error("merge: " + old_one +
                  " was written by an older attitude (its graph hash is FNV-1a, the other shards' SHA-256): run its "
                  "shard again with this attitude");
    }
    if (s.experiment != a.experiment || s.graph_hash != a.graph_hash)
      throw Error("merge: " + names[i] + " is from another run (experiment '" + s.experiment + "', graph " + s.graph_path +
                  ") than " + names[0]);
    if (s.shards != a.shards || s.jobs_total != a.jobs_total)
      throw Error("merge: " + names[i] + " is shard " + std::to_string(s.shard) + "/" + std::to_string(s.shards) +
                  " but " + names[0] + " is one of " + std::to_string(a.shards) + " shards");
    if (!seen_shards.insert(s.shard).second) throw Error("merge: shard " + std::to_string(s.shard) + " is given twice (" + names[i] + ")");
    if (s.interrupted) throw Error("merge: " + names[i] + " is an interrupted run: finish it (attitude run ... --resume) first");
    if (s.recordings.size() != a.recordings.size()) throw Error("merge: " + names[i] + " lists other recordings than " + names[0]);
    for (std::size_t r = 0; r < s.recordings.size(); ++r) {
      if (s.recordings[r].name != a.recordings[r].name) throw Error("merge: " + names[i] + " lists other recordings than " + names[0]);
      // A recording is read only by the shards that need it; keep the most informative summary.
      if (!s.recordings[r].ok || m.recordings[r].stats.n == 0) m.recordings[r] = s.recordings[r];
    }
    for (const auto &j : s.jobs) {
      if (j.index >= s.jobs_total) throw Error("merge: " + names[i] + ": job index " + std::to_string(j.index) + " out of range");
      if (!jobs.emplace(j.index, j).second)
        throw Error("merge: job " + std::to_string(j.index) + " (" + j.filter_label + " on " + j.recording + ") is in two shards");
    }
    for (const auto &p : s.problems)
      if (std::find(m.problems.begin(), m.problems.end(), p) == m.problems.end()) m.problems.push_back(p);
  }
  std::vector<std::size_t> missing_shards;
  for (std::size_t k = 0; k < a.shards; ++k)
    if (!seen_shards.count(k)) missing_shards.push_back(k);
  if (!missing_shards.empty()) {
    std::string l;
    for (auto k : missing_shards) l += (l.empty() ? "" : ", ") + std::to_string(k);
    throw Error("merge: shard(s) " + l + " of " + std::to_string(a.shards) + " are missing");
  }
  if (jobs.size() != a.jobs_total)
    throw Error("merge: " + std::to_string(jobs.size()) + " jobs found, the run has " + std::to_string(a.jobs_total));
  for (auto &[k, j] : jobs) m.jobs.push_back(j);
  return m;
}

void write_tables(const Graph &g, RunSummary &s, const std::string &out_dir,
                  const std::function<void(const std::string &)> &print) {
  RunEnd end{g, s, out_dir, print, {}};
  for (const auto &sink : g.sinks)
    if (!sink.sink->after_tables()) sink.sink->finish(end);
}

}  // namespace attitude
