#include <attitude/core/error.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/provenance.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/io/table_writer.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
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

std::string scores_json(const Scores &s) {
  std::string o = "{\"n\": " + std::to_string(s.n);
  for (const auto &[id, field] : score_fields()) o += ", \"" + std::string(id) + "\": " + json_number(s.*field);
  return o + "}";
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
    << ",\n     \"scores\": " << scores_json(j.scores)
    << ",\n     \"scores_offset_removed\": " << scores_json(j.scores_offset_removed);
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

std::string group_value(const RunSummary &s, const JobResult &j, const std::string &by) {
  const RecordingSummary &r = s.recordings.at(j.recording_index);
  if (by == "recording") return r.name;
  if (by == "input") return r.input;
  const auto it = r.info.find(by);
  return it == r.info.end() ? std::string("-") : it->second;
}

struct Cell {
  double sum = 0;
  std::size_t n = 0;
  bool partial = false;  // a job of the cell failed
  std::string text() const { return n ? fmt(sum / static_cast<double>(n)) + (partial ? "*" : "") : "-"; }
};

const Scores &scores_of(const JobResult &j, const SinkSpec &sink) { return sink.remove_offset ? j.scores_offset_removed : j.scores; }

double us_per_sample(const JobResult &j) { return j.samples ? j.seconds / static_cast<double>(j.samples) * 1e6 : 0.0; }

// Filter labels in job order.
std::vector<std::string> labels_in_order(const RunSummary &s) {
  std::vector<std::string> v;
  for (const auto &j : s.jobs)
    if (std::find(v.begin(), v.end(), j.filter_label) == v.end()) v.push_back(j.filter_label);
  return v;
}

Table metrics_table(const Graph &g, const SinkSpec &sink, const RunSummary &s) {
  Table t;
  std::size_t ok_recs = 0;
  for (const auto &r : s.recordings) ok_recs += r.ok ? 1 : 0;
  t.title = g.experiment + ": " + std::to_string(ok_recs) + " recording(s), errors in degrees" +
            (sink.remove_offset ? " (each filter's mean error removed)" : "") +
            (sink.group_by == "recording" ? "" : ", mean over the recordings of each " + sink.group_by);
  t.columns = {"filter", sink.group_by};
  t.numeric = {false, false};
  for (const auto &m : sink.metrics) {
    t.columns.push_back(find_metric(m)->header);
    t.numeric.push_back(true);
  }
  if (sink.timing) {
    t.columns.insert(t.columns.end(), {"us/sample", "relative"});
    t.numeric.insert(t.numeric.end(), {true, true});
  }
  t.columns.push_back(sink.group_by == "recording" ? "n" : "recordings");
  t.numeric.push_back(true);

  // Time per sample of each filter label over all its jobs, for the "relative" column.
  std::map<std::string, Cell> label_time;
  for (const auto &j : s.jobs)
    if (j.ok && j.samples) {
      label_time[j.filter_label].sum += us_per_sample(j);
      label_time[j.filter_label].n += 1;
    }
  double fastest = std::numeric_limits<double>::infinity();
  for (const auto &[l, c] : label_time) fastest = std::min(fastest, c.sum / static_cast<double>(c.n));

  for (const std::string &label : labels_in_order(s)) {
    std::vector<const JobResult *> jobs;
    for (const auto &j : s.jobs)
      if (j.filter_label == label) jobs.push_back(&j);
    // Groups in order of appearance.
    std::vector<std::string> groups;
    for (const auto *j : jobs) {
      const std::string gv = group_value(s, *j, sink.group_by);
      if (std::find(groups.begin(), groups.end(), gv) == groups.end()) groups.push_back(gv);
    }
    auto row_for = [&](const std::string &name, const std::vector<const JobResult *> &members, bool single) {
      std::vector<std::string> row = {label, name};
      for (const auto &m : sink.metrics) {
        Cell c;
        for (const auto *j : members) {
          const Scores &sc = scores_of(*j, sink);
          if (j->ok && sc.n) {
            c.sum += sc.*(find_metric(m)->field);
            ++c.n;
          } else {
            c.partial = true;
          }
        }
        if (single) row.push_back(members[0]->ok ? (scores_of(*members[0], sink).n ? fmt(c.sum) : "nan") : "FAILED");
        else row.push_back(c.text());
      }
      if (sink.timing) {
        Cell c;
        for (const auto *j : members)
          if (j->ok && j->samples) {
            c.sum += us_per_sample(*j);
            ++c.n;
          }
        row.push_back(c.n ? fmt(c.sum / static_cast<double>(c.n), 3) : "-");
        row.push_back(c.n && fastest > 0 ? fmt(c.sum / static_cast<double>(c.n) / fastest, 2) : "-");
      }
      std::size_t ok = 0;
      for (const auto *j : members) ok += j->ok ? 1 : 0;
      row.push_back(single ? std::to_string(scores_of(*members[0], sink).n) : std::to_string(ok));
      return row;
    };
    for (const std::string &gv : groups) {
      std::vector<const JobResult *> members;
      for (const auto *j : jobs)
        if (group_value(s, *j, sink.group_by) == gv) members.push_back(j);
      t.rows.push_back(row_for(gv, members, sink.group_by == "recording" && members.size() == 1));
    }
    if (groups.size() > 1) t.rows.push_back(row_for("mean (" + std::to_string(jobs.size()) + ")", jobs, false));
  }
  return t;
}

// Per filter with several parameter sets: the mean of every metric over the recordings, and the best set
// (lowest first metric), as BROAD's trial-agnostic good parameters (TAGP).
Table sweep_table(const Graph &g, const SinkSpec &sink, const RunSummary &s, std::vector<std::string> &best_lines) {
  Table t;
  t.title = g.experiment + ": parameter sweep, mean over recordings (best set first metric: *)";
  t.columns = {"filter", "parameters"};
  t.numeric = {false, false};
  for (const auto &m : sink.metrics) {
    t.columns.push_back(find_metric(m)->header);
    t.numeric.push_back(true);
  }
  t.columns.push_back("recordings");
  t.numeric.push_back(true);
  for (std::size_t fi = 0; fi < g.filters.size(); ++fi) {
    std::map<std::size_t, std::vector<const JobResult *>> sets;
    for (const auto &j : s.jobs)
      if (j.filter_index == fi) sets[j.param_set].push_back(&j);
    if (sets.size() < 2) continue;
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_set = 0, first_row = t.rows.size();
    std::vector<std::size_t> row_set;
    for (const auto &[ps, jobs] : sets) {
      std::string params;
      for (const auto &[k, v] : jobs[0]->param_labels) params += (params.empty() ? "" : ",") + k + "=" + v;
      std::vector<std::string> row = {g.filters[fi].name, params};
      bool complete = true;
      double first_metric = std::numeric_limits<double>::infinity();
      for (std::size_t m = 0; m < sink.metrics.size(); ++m) {
        Cell c;
        for (const auto *j : jobs) {
          const Scores &sc = scores_of(*j, sink);
          if (j->ok && sc.n) {
            c.sum += sc.*(find_metric(sink.metrics[m])->field);
            ++c.n;
          } else {
            c.partial = true;
            complete = false;
          }
        }
        if (m == 0 && c.n) first_metric = c.sum / static_cast<double>(c.n);
        row.push_back(c.text());
      }
      std::size_t ok = 0;
      for (const auto *j : jobs) ok += j->ok ? 1 : 0;
      row.push_back(std::to_string(ok));
      if (complete && first_metric < best) {
        best = first_metric;
        best_set = ps;
      }
      t.rows.push_back(row);
      row_set.push_back(ps);
    }
    for (std::size_t r = 0; r < row_set.size(); ++r)
      if (row_set[r] == best_set && std::isfinite(best)) {
        t.rows[first_row + r][1] += " *";
        best_lines.push_back("best " + g.filters[fi].name + ": " + t.rows[first_row + r][1].substr(0, t.rows[first_row + r][1].size() - 2) +
                             " (" + t.columns[2] + " " + fmt(best) + ")");
      }
  }
  return t;
}

Table recording_stats_table(const Graph &g, const SinkSpec &sink, const RunSummary &s) {
  Table t;
  t.title = g.experiment + ": recording statistics" +
            (sink.group_by == "recording" ? "" : ", mean over the recordings of each " + sink.group_by);
  t.columns = {sink.group_by};
  t.numeric = {false};
  for (const auto &id : sink.metrics) {
    t.columns.push_back(find_recording_stat(id)->header);
    t.numeric.push_back(true);
  }
  t.columns.push_back("recordings");
  t.numeric.push_back(true);
  std::vector<std::string> groups;
  std::map<std::string, std::vector<const RecordingSummary *>> members;
  for (const auto &r : s.recordings) {
    if (!r.ok) continue;
    std::string gv = sink.group_by == "recording" ? r.name : sink.group_by == "input" ? r.input : "-";
    if (sink.group_by != "recording" && sink.group_by != "input")
      if (auto it = r.info.find(sink.group_by); it != r.info.end()) gv = it->second;
    if (!members.count(gv)) groups.push_back(gv);
    members[gv].push_back(&r);
  }
  for (const auto &gv : groups) {
    std::vector<std::string> row = {gv};
    for (const auto &id : sink.metrics) {
      double sum = 0;
      for (const auto *r : members[gv]) sum += r->stats.*(find_recording_stat(id)->field);
      row.push_back(fmt(sum / static_cast<double>(members[gv].size())));
    }
    row.push_back(std::to_string(members[gv].size()));
    t.rows.push_back(row);
  }
  return t;
}

void emit(const Table &t, const SinkSpec &sink, const std::string &suffix, RunSummary &s, const std::string &out_dir,
          const std::function<void(const std::string &)> &print) {
  if (sink.print && print) print(t.to_text());
  if (sink.out.empty()) return;
  std::string base = sink.out;
  for (const char *ext : {".csv", ".md", ".json"})
    if (base.size() > std::strlen(ext) && base.compare(base.size() - std::strlen(ext), std::strlen(ext), ext) == 0)
      base.resize(base.size() - std::strlen(ext));
  base = (fs::path(out_dir) / (base + suffix)).string();
  try {
    write_file_atomic(base + ".csv", t.to_csv());
    write_file_atomic(base + ".md", t.to_markdown());
    write_file_atomic(base + ".json", t.to_json());
    for (const char *ext : {".csv", ".md", ".json"}) s.files.push_back(base + ext);
  } catch (const std::exception &e) {
    s.problems.push_back(e.what());
  }
}

// A metrics sink's cross-validated selection: <out>-selection (per filter, every fold) and <out>-cv (the
// filters compared by their out-of-fold scores).
void emit_selection(const Graph &g, const SinkSpec &sink, RunSummary &s, const std::string &out_dir,
                    const std::function<void(const std::string &)> &print) {
  std::vector<std::string> names;
  for (const auto &f : g.filters) names.push_back(f.name);
  std::vector<FilterSelection> sel;
  try {
    sel = cross_validate(s, names, sink.select);
  } catch (const std::exception &e) {
    s.problems.push_back(e.what());
    if (print) print(std::string(e.what()) + "\n");
    return;
  }
  emit(selection_table(g.experiment, sel, sink.select), sink, "-selection", s, out_dir, print);
  emit(selection_comparison_table(g.experiment, sel, sink.select), sink, "-cv", s, out_dir, print);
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

std::string run_to_json(const RunSummary &s) {
  std::ostringstream o;
  o << "{\n  \"format\": \"attitude-run/1\",\n  \"experiment\": " << json_quote(s.experiment)
    << ",\n  \"attitude_version\": " << json_quote(s.attitude_version) << ",\n  \"graph\": " << json_quote(s.graph_path)
    << ",\n  \"graph_hash\": " << json_quote(s.graph_hash) << ",\n  \"graph_text\": " << json_quote(s.graph_text)
    << ",\n  \"filters\": " << filters_json(s.filters)
    << ",\n  \"shard\": " << s.shard << ",\n  \"shards\": " << s.shards << ",\n  \"jobs_total\": " << s.jobs_total
    << ",\n  \"recordings\": [";
  for (std::size_t i = 0; i < s.recordings.size(); ++i) {
    const RecordingSummary &r = s.recordings[i];
    o << (i ? "," : "") << "\n    {\"name\": " << json_quote(r.name) << ", \"input\": " << json_quote(r.input)
      << ", \"ok\": " << (r.ok ? "true" : "false") << ", \"error\": " << json_quote(r.error) << ", \"info\": {";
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
  m.filters = a.filters;
  m.shards = 1;
  m.jobs_total = a.jobs_total;
  m.recordings = a.recordings;
  std::map<std::size_t, JobResult> jobs;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const RunSummary &s = shards[i];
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
  for (const auto &sink : g.sinks) {
    if (sink.type == "metrics") {
      emit(metrics_table(g, sink, s), sink, "", s, out_dir, print);
      std::vector<std::string> best;
      const Table sw = sweep_table(g, sink, s, best);
      if (!sw.rows.empty()) {
        emit(sw, sink, "-sweep", s, out_dir, print);
        if (sink.print && print && !best.empty()) {
          std::string lines;
          for (const auto &b : best) lines += b + "\n";
          print(lines);
        }
      }
      if (!sink.select.by.empty()) emit_selection(g, sink, s, out_dir, print);
    } else if (sink.type == "recording-stats") {
      emit(recording_stats_table(g, sink, s), sink, "", s, out_dir, print);
    }
  }
}

}  // namespace attitude
