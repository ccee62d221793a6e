// The `metrics` sink: the filters' scores as a table (one row per filter and group, the mean over the
// groups), and with a parameter sweep, the sweep table and each filter's best set.
#include <algorithm>
#include <attitude/experiment/builtin_kinds.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/results.hpp>
#include <cmath>
#include <limits>
#include <map>

#include "../kind_registry.hpp"
#include "sink_common.hpp"

namespace attitude {
namespace {

using namespace graph_yaml;

std::vector<std::string> expand_metric_groups(const std::string &id) {
  if (id == "broad") return {"total_rmse", "heading_rmse", "inclination_rmse"};
  if (id == "paper")
    return {"qad_mean", "qad_std", "yaw_mean", "yaw_std", "pitch_mean", "pitch_std", "roll_mean", "roll_std"};
  return {id};
}

// select: {by: PROPERTY, metric: ID}: the folds must be a property every input provides.
void parse_select(Ctx &c, const YAML::Node &n, const std::string &f, MetricsSink &s) {
  if (!n.IsMap()) {
    c.error(n, f, "expected a mapping {by: PROPERTY, metric: METRIC}");
    return;
  }
  check_keys(c, n, f, {"by", "metric"});
  const std::vector<std::string> &common = c.recording_properties;
  if (!n["by"])
    c.error(n, f + ".by", "missing (the recording property that names the folds: " + join(common, ", ") + ")");
  else if (get_string(c, n["by"], f + ".by", s.select.by) &&
           std::find(common.begin(), common.end(), s.select.by) == common.end()) {
    c.error(
        n["by"], f + ".by",
        "'" + s.select.by + "' is not a property of every input's recordings; expected one of: " + join(common, ", "));
    s.select.by.clear();
  }
  s.select.metric = s.metrics.empty() ? "qad_mean" : s.metrics.front();
  if (n["metric"] && get_string(c, n["metric"], f + ".metric", s.select.metric) && !find_metric(s.select.metric)) {
    std::vector<std::string> all;
    for (const auto &mi : metric_catalog()) all.push_back(mi.id);
    c.error(n["metric"], f + ".metric",
            "'" + s.select.metric + "' is not a metric; expected one of: " + join(all, ", "));
  }
  s.select.offset_removed = s.remove_offset;
}

std::shared_ptr<const Sink> parse(Ctx &c, const YAML::Node &e, const std::string &f) {
  auto s = std::make_shared<MetricsSink>();
  std::vector<std::string> ids;
  if (e["metrics"])
    get_string_list(c, e["metrics"], f + ".metrics", ids);
  else
    ids = {"broad"};
  for (const auto &id : ids)
    for (const auto &m : expand_metric_groups(id)) {
      if (!find_metric(m)) {
        std::vector<std::string> all = {"broad", "paper"};
        for (const auto &mi : metric_catalog()) all.push_back(mi.id);
        c.error(e["metrics"], f + ".metrics", "'" + m + "' is not a metric; expected one of: " + join(all, ", "));
      } else if (std::find(s->metrics.begin(), s->metrics.end(), m) == s->metrics.end()) {
        s->metrics.push_back(m);
      }
    }
  if (e["out"] && get_string(c, e["out"], f + ".out", s->out)) check_output_path(c, e["out"], f + ".out", s->out, true);
  parse_print(c, e, f, s->print);
  parse_group_by(c, e, f, s->group_by);
  if (e["remove_offset"]) get_bool(c, e["remove_offset"], f + ".remove_offset", s->remove_offset);
  if (e["timing"]) get_bool(c, e["timing"], f + ".timing", s->timing);
  if (const YAML::Node sel = e["select"]) parse_select(c, sel, f + ".select", *s);
  return s;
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

const Scores &scores_of(const JobResult &j, const MetricsSink &sink) {
  return sink.remove_offset ? j.scores_offset_removed : j.scores;
}

double us_per_sample(const JobResult &j) {
  return j.samples ? j.seconds / static_cast<double>(j.samples) * 1e6 : 0.0;
}

// Filter labels in job order.
std::vector<std::string> labels_in_order(const RunSummary &s) {
  std::vector<std::string> v;
  for (const auto &j : s.jobs)
    if (std::find(v.begin(), v.end(), j.filter_label) == v.end()) v.push_back(j.filter_label);
  return v;
}

Table metrics_table(const Graph &g, const MetricsSink &sink, const RunSummary &s) {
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
        if (single)
          row.push_back(members[0]->ok ? (scores_of(*members[0], sink).n ? fmt(c.sum) : "nan") : "FAILED");
        else
          row.push_back(c.text());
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
Table sweep_table(const Graph &g, const MetricsSink &sink, const RunSummary &s, std::vector<std::string> &best_lines) {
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
        best_lines.push_back("best " + g.filters[fi].name + ": " +
                             t.rows[first_row + r][1].substr(0, t.rows[first_row + r][1].size() - 2) + " (" +
                             t.columns[2] + " " + fmt(best) + ")");
      }
  }
  return t;
}

// A non-causal filter (ATT_CAP_NON_CAUSAL, e.g. a smoother): scored apart from the causal ones.
// Whether the filter is non-causal: from its plugin when the graph is resolved (a run), else from the run
// files' record (`attitude merge` and `attitude report DIR` parse the graph without loading plugins).
bool non_causal(const Graph &g, const RunSummary &s, std::size_t filter_index) {
  if (filter_index < g.filters.size())
    if (const att_filter_desc *d = g.filters[filter_index].entry.desc) return d->capabilities & ATT_CAP_NON_CAUSAL;
  return filter_index < s.filters.size() && s.filters[filter_index].non_causal;
}

// The jobs of the causal (offline = false) or the non-causal filters only.
RunSummary part_of(const Graph &g, const RunSummary &s, bool offline) {
  RunSummary p = s;
  p.jobs.clear();
  for (const auto &j : s.jobs)
    if (non_causal(g, s, j.filter_index) == offline) p.jobs.push_back(j);
  return p;
}

// The tables of one part: the scores, the cross-validated selection and the sweep, as <out><suffix>...
void emit_part(const MetricsSink &sink, const RunSummary &part, bool offline, RunEnd &end) {
  const std::string suffix = offline ? "-offline" : "";
  Table t = metrics_table(end.graph, sink, part);
  if (offline) t.title += "; non-causal filters (smoothers), apart from the causal ones";
  emit_table(t, sink.out, sink.print, suffix, end);
  if (!sink.select.by.empty()) {
    // The cross-validated selection (attitude/experiment/selection.hpp), from the jobs' scores (a filter
    // without jobs in this part has no row).
    std::vector<std::string> names;
    for (const auto &fs : end.graph.filters) names.push_back(fs.name);
    try {
      const auto sel = cross_validate(part, names, sink.select);
      emit_table(selection_table(end.graph.experiment, sel, sink.select), sink.out, sink.print, suffix + "-selection",
                 end);
      emit_table(selection_comparison_table(end.graph.experiment, sel, sink.select), sink.out, sink.print,
                 suffix + "-cv", end);
    } catch (const std::exception &e) {
      end.summary.problems.push_back(e.what());
      if (end.print) end.print(std::string(e.what()) + "\n");
    }
  }
  std::vector<std::string> best;
  const Table sw = sweep_table(end.graph, sink, part, best);
  if (!sw.rows.empty()) {
    emit_table(sw, sink.out, sink.print, suffix + "-sweep", end);
    if (sink.print && end.print && !best.empty()) {
      std::string lines;
      for (const auto &b : best) lines += b + "\n";
      end.print(lines);
    }
  }
}

}  // namespace

std::vector<std::string> MetricsSink::end_files() const {
  return table_files(
      out, {"", "-sweep", "-selection", "-cv", "-offline", "-offline-sweep", "-offline-selection", "-offline-cv"});
}

// Non-causal filters are never ranked with causal ones: their rows, selection and sweep go to
// <out>-offline, <out>-offline-selection, -offline-cv and -offline-sweep. Without any, the tables are as before.
void MetricsSink::finish(RunEnd &end) const {
  bool any_offline = false, any_causal = false;
  for (const auto &j : end.summary.jobs)
    (non_causal(end.graph, end.summary, j.filter_index) ? any_offline : any_causal) = true;
  if (any_causal || !any_offline)
    emit_part(*this, any_offline ? part_of(end.graph, end.summary, false) : end.summary, false, end);
  if (any_offline) emit_part(*this, part_of(end.graph, end.summary, true), true, end);
}

SinkKind metrics_sink_kind() {
  return {"metrics", {"type", "metrics", "out", "print", "group_by", "remove_offset", "timing", "select"}, parse};
}

}  // namespace attitude
