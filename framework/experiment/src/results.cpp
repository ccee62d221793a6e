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

// A number in run.json: non-finite values (no JSON number) are null.
std::string json_number(double v) {
  return std::isfinite(v) ? format_number(v) : "null";
}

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
std::string scores_json(const Scores &s, const char *why_none) {
  std::string o = "{\"n\": " + std::to_string(s.n);
  for (const auto &[id, field] : score_fields())
    o += ", \"" + std::string(id) + "\": " + (s.n ? json_number(s.*field) : "null");
  if (s.n == 0) o += std::string(", \"not_scored\": \"") + why_none + "\"";
  return o + "}";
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

std::string job_json(const JobResult &j, const std::vector<std::string> *files) {
  std::ostringstream o;
  o << "{\"index\": " << j.index << ", \"filter\": " << json_quote(j.filter_label) << ", \"filter_index\": " << j.filter_index
    << ", \"param_set\": " << j.param_set << ", \"params\": {";
  for (std::size_t k = 0; k < j.param_labels.size(); ++k)
    o << (k ? ", " : "") << json_quote(j.param_labels[k].first) << ": " << json_quote(j.param_labels[k].second);
  o << "}, \"recording\": " << json_quote(j.recording) << ", \"recording_index\": " << j.recording_index
    << ", \"ok\": " << (j.ok ? "true" : "false") << ", \"error\": " << json_quote(j.error)
    << ", \"seconds\": " << json_number(j.seconds) << ", \"samples\": " << j.samples
    << ",\n     \"scores\": " << scores_json(j.scores, why_not_scored(j, false))
    << ",\n     \"scores_offset_removed\": " << scores_json(j.scores_offset_removed, why_not_scored(j, true));
  if (files) {
    o << ", \"files\": [";
    for (std::size_t k = 0; k < files->size(); ++k) o << (k ? ", " : "") << json_quote((*files)[k]);
    o << "]";
  }
  return o.str() + "}";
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
  std::ostringstream o;
  o << "{\n  \"format\": \"attitude-run/1\",\n  \"experiment\": " << json_quote(s.experiment)
    << ",\n  \"attitude_version\": " << json_quote(s.attitude_version);
  if (!s.attitude_revision.empty()) o << ",\n  \"attitude_revision\": " << json_quote(s.attitude_revision);
  o << ",\n  \"graph\": " << json_quote(s.graph_path) << ",\n  \"graph_hash\": " << json_quote(s.graph_hash)
    << ",\n  \"graph_text\": " << json_quote(s.graph_text) << ",\n  \"filters\": " << filters_json(s.filters)
    << ",\n  \"shard\": " << s.shard << ",\n  \"shards\": " << s.shards << ",\n  \"jobs_total\": " << s.jobs_total
    << ",\n  \"recordings\": [";
  for (std::size_t i = 0; i < s.recordings.size(); ++i) {
    const RecordingSummary &r = s.recordings[i];
    o << (i ? "," : "") << "\n    {\"name\": " << json_quote(r.name) << ", \"input\": " << json_quote(r.input)
      << ", \"ok\": " << (r.ok ? "true" : "false") << ", \"error\": " << json_quote(r.error) << ", \"files\": [";
    for (std::size_t k = 0; k < r.files.size(); ++k)
      o << (k ? ", " : "") << "{\"path\": " << json_quote(r.files[k].path) << ", \"bytes\": " << r.files[k].bytes
        << "}";
    o << "], \"info\": {";
    std::size_t k = 0;
    for (const auto &[key, v] : r.info) o << (k++ ? ", " : "") << json_quote(key) << ": " << json_quote(v);
    o << "}, \"stats\": {\"n\": " << r.stats.n;
    for (const auto &st : recording_stat_catalog()) o << ", \"" << st.id << "\": " << json_number(r.stats.*(st.field));
    o << "}}";
  }
  o << "\n  ],\n  \"jobs\": [";
  for (std::size_t i = 0; i < s.jobs.size(); ++i) o << (i ? "," : "") << "\n    " << job_json(s.jobs[i], nullptr);
  o << "\n  ],\n  \"interrupted\": " << (s.interrupted ? "true" : "false");
  if (!s.selections.empty()) {
    o << ",\n  \"selections\": [";
    for (std::size_t i = 0; i < s.selections.size(); ++i) {
      const SelectionRecord &r = s.selections[i];
      o << (i ? "," : "") << "\n    {\"by\": " << json_quote(r.by) << ", \"metric\": " << json_quote(r.metric)
        << ", \"offset_removed\": " << (r.offset_removed ? "true" : "false") << ", \"problem\": " << json_quote(r.problem)
        << ", \"folds\": {";
      for (std::size_t k = 0; k < r.folds.size(); ++k) {
        o << (k ? ", " : "") << json_quote(r.folds[k].first) << ": [";
        for (std::size_t m = 0; m < r.folds[k].second.size(); ++m) o << (m ? ", " : "") << json_quote(r.folds[k].second[m]);
        o << "]";
      }
      o << "}}";
    }
    o << "\n  ]";
  }
  o << ",\n  \"problems\": [";
  for (std::size_t i = 0; i < s.problems.size(); ++i) o << (i ? ", " : "") << "\n    " << json_quote(s.problems[i]);
  o << "\n  ]\n}\n";
  return o.str();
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
