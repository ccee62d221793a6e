#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/experiment/builtin_kinds.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/selection.hpp>
#include <cmath>
#include <limits>
#include <map>

namespace attitude {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One filter's scores: per parameter set, per recording, the metric (absent = not scored).
struct Grid {
  std::map<std::size_t, std::map<std::string, double>> by_set;  // param_set -> recording -> metric
  std::map<std::size_t, std::string> labels;                    // param_set -> "beta=0.1,zeta=0"
};

std::string params_label(const JobResult &j) {
  std::string p;
  for (const auto &[k, v] : j.param_labels) p += (p.empty() ? "" : ",") + k + "=" + v;
  return p.empty() ? "-" : p;
}

Grid grid_of(const RunSummary &s, std::size_t filter, double Scores::*field, bool offset_removed) {
  Grid g;
  for (const JobResult &j : s.jobs) {
    if (j.filter_index != filter) continue;
    g.labels.emplace(j.param_set, params_label(j));
    auto &row = g.by_set[j.param_set];
    const Scores &sc = offset_removed ? j.scores_offset_removed : j.scores;
    if (j.ok && sc.n && std::isfinite(sc.*field)) row[j.recording] = sc.*field;
  }
  return g;
}

// The mean of a set over `recordings`; +inf when it misses one of them.
double mean_over(const std::map<std::string, double> &scores, const std::vector<std::string> &recordings) {
  if (recordings.empty()) return kInf;
  double sum = 0.0;
  for (const std::string &r : recordings) {
    const auto it = scores.find(r);
    if (it == scores.end()) return kInf;
    sum += it->second;
  }
  return sum / static_cast<double>(recordings.size());
}

// Among the sets scored on every recording of `all` (the candidates), the one with the lowest mean over
// `recordings` (ties: the lower set); false when there is no candidate.
bool best_on(const Grid &g, const std::vector<std::string> &all, const std::vector<std::string> &recordings,
             std::size_t &set, double &mean) {
  mean = kInf;
  for (const auto &[ps, scores] : g.by_set) {
    if (!std::isfinite(mean_over(scores, all))) continue;
    const double m = mean_over(scores, recordings);
    if (m < mean) {
      mean = m;
      set = ps;
    }
  }
  return std::isfinite(mean);
}

void select_filter(const Grid &g, const std::vector<std::string> &fold_names,
                   const std::map<std::string, std::vector<std::string>> &folds, FilterSelection &f) {
  std::vector<std::string> all;
  for (const std::string &fold : fold_names) all.insert(all.end(), folds.at(fold).begin(), folds.at(fold).end());
  if (!best_on(g, all, all, f.in_sample_set, f.in_sample)) {
    f.problem = "no parameter set was scored on every recording";
    return;
  }
  f.in_sample_params = g.labels.at(f.in_sample_set);
  double sum = 0.0;
  std::size_t n = 0;
  for (const std::string &fold : fold_names) {
    std::vector<std::string> train;
    for (const std::string &other : fold_names)
      if (other != fold) train.insert(train.end(), folds.at(other).begin(), folds.at(other).end());
    FoldChoice c;
    c.fold = fold;
    best_on(g, all, train, c.param_set, c.train);  // the in-sample set is a candidate
    c.params = g.labels.at(c.param_set);
    const auto &scores = g.by_set.at(c.param_set);
    double fold_sum = 0.0;
    for (const std::string &r : folds.at(fold)) {
      fold_sum += scores.at(r);
      ++c.recordings;
    }
    c.score = fold_sum / static_cast<double>(c.recordings);
    sum += fold_sum;
    n += c.recordings;
    f.folds.push_back(c);
  }
  f.recordings = n;
  f.out_of_fold = sum / static_cast<double>(n);
  // The same set in every fold: the same figure (not the same sum in another order, a gap of -1e-16).
  if (std::all_of(f.folds.begin(), f.folds.end(), [&](const FoldChoice &c) { return c.param_set == f.in_sample_set; }))
    f.out_of_fold = f.in_sample;
}

std::string join_keys(const std::map<std::string, std::string> &m) {
  std::string s;
  for (const auto &[k, v] : m) s += (s.empty() ? "" : ", ") + k;
  return s.empty() ? "none" : s;
}

}  // namespace

std::string fold_of(const RecordingSummary &r, const std::string &by) {
  if (by == "recording") return r.name;
  if (by == "input") return r.input;
  const auto it = r.info.find(by);
  if (it == r.info.end() || it->second.empty())
    throw Error("select.by: recording '" + r.name + "' (input '" + r.input + "') has no property '" + by +
                "'; it has: recording, input, " + join_keys(r.info));
  return it->second;
}

std::vector<SelectionRecord> selection_records(const Graph &g, const RunSummary &s) {
  std::vector<SelectionRecord> out;
  for (const SinkSpec &spec : g.sinks) {
    const auto *sink = dynamic_cast<const MetricsSink *>(spec.sink.get());
    if (!sink || sink->select.by.empty()) continue;
    SelectionRecord rec;
    rec.by = sink->select.by;
    rec.metric = sink->select.metric;
    rec.offset_removed = sink->select.offset_removed;
    try {
      for (const RecordingSummary &r : s.recordings) {
        if (!r.ok) continue;
        const std::string fold = fold_of(r, rec.by);
        auto it = std::find_if(rec.folds.begin(), rec.folds.end(), [&](const auto &f) { return f.first == fold; });
        if (it == rec.folds.end()) it = rec.folds.insert(rec.folds.end(), {fold, {}});
        it->second.push_back(r.name);
      }
    } catch (const std::exception &e) {
      rec.folds.clear();
      rec.problem = e.what();
    }
    out.push_back(rec);
  }
  return out;
}

std::vector<FilterSelection> cross_validate(const RunSummary &s, const std::vector<std::string> &filter_names,
                                            const SelectionRule &rule) {
  // Candidates are the sets scored on every recording read (as the sweep table's best set).
  const MetricInfo *metric = find_metric(rule.metric);
  if (!metric) throw Error("select.metric: '" + rule.metric + "' is not a metric");
  // The folds: every recording that was read, by its property, in order of first appearance.
  std::vector<std::string> fold_names;
  std::map<std::string, std::vector<std::string>> folds;
  for (const RecordingSummary &r : s.recordings) {
    if (!r.ok) continue;
    const std::string fold = fold_of(r, rule.by);
    if (!folds.count(fold)) fold_names.push_back(fold);
    folds[fold].push_back(r.name);
  }
  std::vector<FilterSelection> out;
  for (std::size_t fi = 0; fi < filter_names.size(); ++fi) {
    FilterSelection f;
    f.filter_index = fi;
    f.filter = filter_names[fi];
    const Grid g = grid_of(s, fi, metric->field, rule.offset_removed);
    f.sets = g.by_set.size();
    if (g.by_set.empty()) continue;  // no job of this filter in the run
    if (fold_names.size() < 2)
      f.problem = "one fold only ('" + (fold_names.empty() ? std::string("-") : fold_names[0]) +
                  "'): cross-validation needs two values of " + rule.by;
    else
      select_filter(g, fold_names, folds, f);
    out.push_back(f);
  }
  return out;
}

Table selection_table(const std::string &title, const std::vector<FilterSelection> &sel, const SelectionRule &rule) {
  const std::string m = find_metric(rule.metric) ? find_metric(rule.metric)->header : rule.metric;
  Table t;
  t.title = title + ": parameters chosen by " + rule.by + " (" + rule.metric +
            (rule.offset_removed ? ", offset removed" : "") +
            "): each fold scored with the set chosen on the other folds";
  t.columns = {"filter", "held out", "parameters", m + " on the others", m + " out of fold", "recordings"};
  t.numeric = {false, false, false, true, true, true};
  for (const FilterSelection &f : sel) {
    if (!f.ok()) {
      t.rows.push_back({f.filter, "-", f.problem, "-", "-", "0"});
      continue;
    }
    t.rows.push_back(
        {f.filter, "in-sample", f.in_sample_params, fmt(f.in_sample), fmt(f.in_sample), std::to_string(f.recordings)});
    for (const FoldChoice &c : f.folds)
      t.rows.push_back(
          {f.filter, rule.by + "=" + c.fold, c.params, fmt(c.train), fmt(c.score), std::to_string(c.recordings)});
    t.rows.push_back({f.filter, "out-of-fold", "-", "-", fmt(f.out_of_fold), std::to_string(f.recordings)});
    t.rows.push_back({f.filter, "gap", "-", "-", fmt(f.gap()), std::to_string(f.recordings)});
  }
  return t;
}

Table selection_comparison_table(const std::string &title, const std::vector<FilterSelection> &sel,
                                 const SelectionRule &rule) {
  const std::string m = find_metric(rule.metric) ? find_metric(rule.metric)->header : rule.metric;
  Table t;
  t.title = title + ": filters compared by out-of-fold " + rule.metric + " only (each filter's parameters chosen by " +
            rule.by + " on the other folds)";
  t.columns = {"filter", "sets", m + " out of fold", m + " in-sample", "gap", "recordings"};
  t.numeric = {false, true, true, true, true, true};
  for (const FilterSelection &f : sel)
    t.rows.push_back({f.filter, std::to_string(f.sets), f.ok() ? fmt(f.out_of_fold) : "-",
                      f.ok() ? fmt(f.in_sample) : "-", f.ok() ? fmt(f.gap()) : "-", std::to_string(f.recordings)});
  return t;
}

}  // namespace attitude
