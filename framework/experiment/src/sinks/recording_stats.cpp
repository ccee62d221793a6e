// The `recording-stats` sink: statistics of the recordings' own data (norms of the accelerometer and the
// magnetometer, duration), one row per recording or group.
#include <attitude/experiment/builtin_kinds.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/results.hpp>
#include <map>

#include "../kind_registry.hpp"
#include "sink_common.hpp"

namespace attitude {
namespace {

using namespace graph_yaml;

std::shared_ptr<const Sink> parse(Ctx &c, const YAML::Node &e, const std::string &f) {
  auto s = std::make_shared<RecordingStatsSink>();
  std::vector<std::string> ids;
  if (e["stats"])
    get_string_list(c, e["stats"], f + ".stats", ids);
  else
    ids = {"acc_norm_mean", "acc_norm_std", "mag_norm_mean", "mag_norm_std"};
  for (const auto &id : ids) {
    if (!find_recording_stat(id)) {
      std::vector<std::string> all;
      for (const auto &st : recording_stat_catalog()) all.push_back(st.id);
      c.error(e["stats"], f + ".stats",
              "'" + id + "' is not a recording statistic; expected one of: " + join(all, ", "));
    } else {
      s->stats.push_back(id);
    }
  }
  if (e["out"] && get_string(c, e["out"], f + ".out", s->out)) check_output_path(c, e["out"], f + ".out", s->out, true);
  parse_print(c, e, f, s->print);
  parse_group_by(c, e, f, s->group_by);
  return s;
}

Table recording_stats_table(const Graph &g, const RecordingStatsSink &sink, const RunSummary &s) {
  Table t;
  t.title = g.experiment + ": recording statistics" +
            (sink.group_by == "recording" ? "" : ", mean over the recordings of each " + sink.group_by);
  t.columns = {sink.group_by};
  t.numeric = {false};
  for (const auto &id : sink.stats) {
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
    for (const auto &id : sink.stats) {
      double sum = 0;
      for (const auto *r : members[gv]) sum += r->stats.*(find_recording_stat(id)->field);
      row.push_back(fmt(sum / static_cast<double>(members[gv].size())));
    }
    row.push_back(std::to_string(members[gv].size()));
    t.rows.push_back(row);
  }
  return t;
}

}  // namespace

std::vector<std::string> RecordingStatsSink::end_files() const { return table_files(out, {""}); }

void RecordingStatsSink::finish(RunEnd &end) const {
  emit_table(recording_stats_table(end.graph, *this, end.summary), out, print, "", end);
}

SinkKind recording_stats_sink_kind() {
  return {"recording-stats", {"type", "stats", "out", "print", "group_by"}, parse};
}

}  // namespace attitude
