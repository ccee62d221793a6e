// Inputs and sinks as kinds behind a registry (attitude/experiment/kinds.hpp): the graph reads each entry
// through the kind its `type` names, and its messages list the registered kinds.
#include <attitude/experiment/builtin_kinds.hpp>
#include <attitude/experiment/graph.hpp>
#include <catch2/catch.hpp>

using namespace attitude;

namespace {

std::vector<std::string> structure_problems(const std::string &yaml) {
  try {
    parse_graph_text(yaml, "g.yaml", "/graphs");
  } catch (const GraphError &e) {
    return e.problems();
  }
  return {};
}

}  // namespace

TEST_CASE("kinds: the registry holds the built-in kinds in their order") {
  CHECK(input_kind_names() == std::vector<std::string>{"broad", "tyrex"});
  CHECK(sink_kind_names() == std::vector<std::string>{"metrics", "recording-stats", "estimates", "series", "report"});
}

TEST_CASE("kinds: an unknown or missing type names every registered kind, in the messages of before the registry") {
  const auto p = structure_problems(R"(experiment: t
inputs:
  - {type: tape}
  - {paths: [x.mat]}
filters: []
sinks:
  - {type: plot}
  - {out: x}
)");
  REQUIRE(p.size() == 4);
  CHECK(p[0] == "g.yaml:3:12: inputs[0].type: 'tape' is not a known input type (expected: broad or tyrex)");
  CHECK(p[1] == "g.yaml:4:5: inputs[1].type: missing (expected: broad or tyrex)");
  CHECK(p[2] ==
        "g.yaml:7:12: sinks[0].type: 'plot' is not a sink type (expected metrics, recording-stats, estimates, "
        "series or report)");
  CHECK(p[3] == "g.yaml:8:5: sinks[1].type: missing (expected metrics or estimates)");
}

TEST_CASE("kinds: each kind accepts its own keys, and the common ones of an input") {
  const auto p = structure_problems(R"(experiment: t
inputs:
  - {type: broad, paths: [x.mat], root: /data}
filters: []
sinks:
  - {type: metrics, dir: d}
  - {type: report, every: 2}
)");
  REQUIRE(p.size() == 3);
  CHECK(p[0] == "g.yaml:3:35: inputs[0].root: unknown key; expected one of: name, type, paths, fallback, detectors");
  CHECK(p[1] ==
        "g.yaml:6:21: sinks[0].dir: unknown key; expected one of: type, metrics, out, print, group_by, remove_offset, "
        "timing, select");
  CHECK(p[2] == "g.yaml:7:20: sinks[1].every: unknown key; expected one of: type, out");
}

TEST_CASE("kinds: what each kind parsed is its own options") {
  const Graph g = parse_graph_text(R"(experiment: t
inputs:
  - {type: broad, name: b, paths: [x.mat], fallback: [y.mat], detectors: [{type: mag-norm}]}
filters: []
sinks:
  - {type: metrics, metrics: [qad_mean], group_by: device, remove_offset: true}
  - {type: recording-stats, stats: [duration_s]}
  - {type: estimates, recordings: ["a*"]}
  - {type: series, dir: s, every: 10}
  - {type: report}
)",
                                   "g.yaml", "/graphs");
  REQUIRE(g.inputs.size() == 1);
  CHECK(g.inputs[0].name == "b");
  CHECK(g.inputs[0].detectors.size() == 1);
  const auto &broad = dynamic_cast<const BroadInput &>(*g.inputs[0].config);
  CHECK(broad.paths == std::vector<std::string>{"x.mat"});
  CHECK(broad.fallback == std::vector<std::string>{"y.mat"});
  REQUIRE(g.sinks.size() == 5);
  const auto &m = dynamic_cast<const MetricsSink &>(*g.sinks[0].sink);
  CHECK(m.metrics == std::vector<std::string>{"qad_mean"});
  CHECK(m.group_by == "device");
  CHECK(m.wants_offset_removed());
  CHECK_FALSE(m.reads_every_recording());
  const auto &st = dynamic_cast<const RecordingStatsSink &>(*g.sinks[1].sink);
  CHECK(st.stats == std::vector<std::string>{"duration_s"});
  CHECK(st.reads_every_recording());
  CHECK(dynamic_cast<const EstimatesSink &>(*g.sinks[2].sink).recordings == std::vector<std::string>{"a*"});
  const auto &se = dynamic_cast<const SeriesSink &>(*g.sinks[3].sink);
  CHECK(se.dir == "s");
  CHECK(se.every == 10);
  const auto &r = dynamic_cast<const ReportSink &>(*g.sinks[4].sink);
  CHECK(r.out == "report.html");
  CHECK(r.after_tables());
  for (std::size_t i = 0; i + 1 < g.sinks.size(); ++i) CHECK_FALSE(g.sinks[i].sink->after_tables());
}
