#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <attitude/core/error.hpp>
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
// perfect.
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

Scores scores_from(const YAML::Node &n) {
  Scores s;
  s.n = n["n"].as<std::size_t>();
  for (const auto &[id, field] : score_fields()) {
    const YAML::Node v = n[id];
    s.*field = (!v || v.IsNull()) ? std::numeric_limits<double>::quiet_NaN() : v.as<double>();
  }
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

// A map key read back from a run file: at most 256 bytes, no control characters. What run_to_json writes
// must read back, and a YAML flow mapping's implicit key is limited to 1024 characters (a fuzzed key of 256
// NUL bytes, escaped as \u0000 on the way out, did not read back).
std::string map_key(const YAML::Node &k, const std::string &where) {
  std::string s = k.as<std::string>();
  if (s.size() > 256) throw Error(where + ": a key of " + std::to_string(s.size()) + " bytes, at most 256 expected");
  for (const unsigned char c : s)
    if (c < 0x20 || c == 0x7f) throw Error(where + ": a key holding a control character, printable text expected");
  return s;
}

JobResult job_from(const YAML::Node &j) {
  JobResult x;
  x.index = j["index"].as<std::size_t>();
  x.filter_label = j["filter"].as<std::string>();
  x.filter_index = j["filter_index"].as<std::size_t>();
  x.param_set = j["param_set"].as<std::size_t>();
  for (const auto &kv : j["params"])
    x.param_labels.emplace_back(map_key(kv.first, "job " + std::to_string(x.index) + ": params"), kv.second.as<std::string>());
  x.recording = j["recording"].as<std::string>();
  x.recording_index = j["recording_index"].as<std::size_t>();
  x.ok = j["ok"].as<bool>();
  x.error = j["error"].as<std::string>();
  x.seconds = j["seconds"].IsNull() ? 0.0 : j["seconds"].as<double>();
  x.samples = j["samples"].as<std::size_t>();
  x.scores = scores_from(j["scores"]);
  x.scores_offset_removed = scores_from(j["scores_offset_removed"]);
  return x;
}

}  // namespace

std::string json_quote(const std::string &in) {
  std::string o = "\"";
  for (unsigned char c : in) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\r': o += "\\r"; break;
      case '\t': o += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          o += buf;
        } else {
          o += static_cast<char>(c);
        }
    }
  }
  return o + "\"";
}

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
  YAML::Node n;
  try {
    n = YAML::LoadFile(path);
  } catch (const YAML::BadFile &) {
    throw Error(path + ": cannot read");
  } catch (const YAML::Exception &e) {
    throw Error(path + ":" + std::to_string(e.mark.line + 1) + ": not valid JSON: " + e.msg);
  }
  try {
    if (!n.IsMap() || !n["format"] || n["format"].as<std::string>() != "attitude-run/1")
      throw Error(path + ": not an attitude run file (format attitude-run/1 expected)");
    RunSummary s;
    s.experiment = n["experiment"].as<std::string>();
    s.graph_path = n["graph"].as<std::string>();
    s.graph_hash = n["graph_hash"].as<std::string>();
    // Provenance (absent from run files written before it was recorded).
    if (n["attitude_version"]) s.attitude_version = n["attitude_version"].as<std::string>();
    if (n["attitude_revision"]) s.attitude_revision = n["attitude_revision"].as<std::string>();
    if (n["graph_text"]) s.graph_text = n["graph_text"].as<std::string>();
    s.filters = filters_from(n["filters"], path);
    s.shard = n["shard"].as<std::size_t>();
    s.shards = n["shards"].as<std::size_t>();
    s.jobs_total = n["jobs_total"].as<std::size_t>();
    for (const auto &r : n["recordings"]) {
      RecordingSummary x;
      x.name = r["name"].as<std::string>();
      x.input = r["input"].as<std::string>();
      x.ok = r["ok"].as<bool>();
      x.error = r["error"].as<std::string>();
      for (const auto &f : r["files"]) x.files.push_back({f["path"].as<std::string>(), f["bytes"].as<uint64_t>()});
      for (const auto &kv : r["info"])
        x.info[map_key(kv.first, path + ": recording '" + x.name + "': info")] = kv.second.as<std::string>();
      x.stats.n = r["stats"]["n"].as<std::size_t>();
      for (const auto &st : recording_stat_catalog()) {
        const YAML::Node v = r["stats"][st.id];
        x.stats.*(st.field) = (!v || v.IsNull()) ? std::numeric_limits<double>::quiet_NaN() : v.as<double>();
      }
      s.recordings.push_back(x);
    }
    for (const auto &j : n["jobs"]) {
      JobResult x;
      try {
        x = job_from(j);
      } catch (const Error &e) {
        throw Error(path + ": " + e.what());
      }
      if (x.recording_index >= s.recordings.size()) throw Error(path + ": job " + std::to_string(x.index) + ": unknown recording");
      s.jobs.push_back(x);
    }
    for (const auto &p : n["problems"]) s.problems.push_back(p.as<std::string>());
    s.interrupted = n["interrupted"] && n["interrupted"].as<bool>();
    return s;
  } catch (const YAML::Exception &e) {
    throw Error(path + ": malformed run file: " + e.msg);
  }
}

std::string job_to_json(const JobResult &j, const std::vector<std::string> &files) { return job_json(j, &files); }

JobResult job_from_json(const std::string &text, std::vector<std::string> &files) {
  try {
    const YAML::Node n = YAML::Load(text);
    JobResult j = job_from(n);
    files.clear();
    for (const auto &f : n["files"]) files.push_back(f.as<std::string>());
    return j;
  } catch (const YAML::Exception &e) {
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
