// YAML graphs: every problem is reported with file:line:col and what was expected; nothing runs partly.
#include "support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/experiment/builtin_kinds.hpp>
#include <attitude/experiment/graph.hpp>

#include <catch2/catch.hpp>

using namespace attitude;
using Catch::Matchers::Contains;

namespace {

const char *kGood = R"(experiment: t
inputs:
  - {type: broad, paths: [a.mat]}
filters:
  - plugin: madgwick
    params: {beta: 0.1, mag_reference_scale: half}
  - mahony
sinks:
  - {type: metrics, metrics: [broad, qad_mean], out: t.csv}
)";

}  // namespace

TEST_CASE("a valid graph parses and resolves", "[graph]") {
  Graph g = parse_graph_text(kGood, "g.yaml", "/graphs");
  resolve_graph(g, test::plugins());
  REQUIRE(g.filters.size() == 2);
  CHECK(g.filters[0].params[0].alternatives == std::vector<std::vector<double>>{{0.1}});
  CHECK(g.filters[0].params[1].alternatives == std::vector<std::vector<double>>{{1.0}});  // "half" = index 1
  CHECK(g.filters[1].name == "mahony");
  CHECK(dynamic_cast<const MetricsSink &>(*g.sinks[0].sink).metrics == std::vector<std::string>{"total_rmse", "heading_rmse", "inclination_rmse", "qad_mean"});
}

TEST_CASE("syntax errors carry the position", "[graph]") {
  const auto p = test::graph_problems("experiment: t\ninputs: [\n", false);
  REQUIRE(p.size() == 1);
  CHECK_THAT(p[0], Contains("g.yaml:") && Contains("YAML syntax error"));
}

TEST_CASE("unknown keys are reported with a suggestion", "[graph]") {
  const auto p = test::graph_problems(R"(experiment: t
inputs:
  - {type: broad, pathz: [a.mat]}
filters: [madgwick]
)", false);
  REQUIRE(p.size() == 2);
  CHECK_THAT(p[0], Contains("g.yaml:3:") && Contains("inputs[0].pathz: unknown key (did you mean 'paths'?)"));
  CHECK_THAT(p[1], Contains("inputs[0].paths: missing"));
}

TEST_CASE("every problem of a graph is collected, each at its line", "[graph]") {
  const auto p = test::graph_problems(R"(experiment: t
inputs:
  - {type: tape, paths: [a.mat]}
filters:
  - plugin: madgwick
    params: {beta: 30}
  - plugin: madgwik
  - plugin: mahony
    params: {kp: fast, k_i: 0.1, mag_reference: sometimes}
sinks:
  - {type: metrics, metrics: [rmse]}
)");
  std::string all;
  for (const auto &s : p) all += s + "\n";
  INFO(all);
  // The structure is checked first: an unknown input type and an unknown metric stop before plugins.
  REQUIRE(p.size() == 2);
  CHECK_THAT(p[0], Contains("g.yaml:3:") && Contains("'tape' is not a known input type"));
  CHECK_THAT(p[1], Contains("g.yaml:11:") && Contains("'rmse' is not a metric"));
  const auto q = test::graph_problems(R"(experiment: t
inputs:
  - {type: broad, paths: [a.mat]}
filters:
  - plugin: madgwick
    params: {beta: 30}
  - plugin: madgwik
  - plugin: mahony
    params: {kp: fast, k_i: 0.1, mag_reference: sometimes}
)");
  all.clear();
  for (const auto &s : q) all += s + "\n";
  INFO(all);
  REQUIRE(q.size() == 5);
  CHECK_THAT(q[0], Contains("g.yaml:6:") && Contains("filters[0].params.beta (madgwick): 30 is outside [0, 10] rad/s"));
  CHECK_THAT(q[1], Contains("g.yaml:7:") && Contains("no plugin provides filter 'madgwik' (did you mean 'madgwick'?)"));
  CHECK_THAT(q[2], Contains("g.yaml:9:") && Contains("params.kp (mahony): 'fast': expected a finite number"));
  CHECK_THAT(q[3], Contains("g.yaml:9:") && Contains("has no parameter 'k_i' (did you mean 'ki'?)"));
  CHECK_THAT(q[4], Contains("'sometimes' is not one of: fixed, measured"));
}

TEST_CASE("wrong types and counts are errors", "[graph]") {
  const auto p = test::graph_problems(R"(experiment: t
inputs: {type: broad}
filters:
  - plugin: gyro
    params: {gyro_bias: [0.1, 0.2]}
)", false);
  REQUIRE(p.size() == 1);
  CHECK_THAT(p[0], Contains("g.yaml:2:") && Contains("inputs: expected a non-empty list"));
  const auto q = test::graph_problems(R"(experiment: t
inputs: [{type: broad, paths: a.mat}]
filters:
  - plugin: gyro
    params: {gyro_bias: [0.1, 0.2]}
)");
  REQUIRE(q.size() == 1);
  CHECK_THAT(q[0], Contains("g.yaml:5:") && Contains("expected a list of 3 values"));
}

TEST_CASE("variables come from vars, GRAPH_DIR or the environment, and unknown ones are errors", "[graph]") {
  setenv("ATTITUDE_TEST_VAR", "/from/env", 1);
  Graph g = parse_graph_text(R"(experiment: t
vars:
  A: {env: ATTITUDE_TEST_UNSET_VAR, default: "${GRAPH_DIR}/data"}
  B: {env: ATTITUDE_TEST_VAR, default: nope}
inputs:
  - {type: broad, paths: ["${A}/x.mat", "${B}/y.mat", "${ATTITUDE_TEST_VAR}/z.mat"]}
filters: [gyro]
)", "g.yaml", "/graphs");
  CHECK(dynamic_cast<const BroadInput &>(*g.inputs[0].config).paths == std::vector<std::string>{"/graphs/data/x.mat", "/from/env/y.mat", "/from/env/z.mat"});
  const auto p = test::graph_problems(R"(experiment: t
inputs: [{type: broad, paths: "${NOPE_NOT_SET_ANYWHERE}/x.mat"}]
filters: [gyro]
)", false);
  REQUIRE(p.size() == 1);
  CHECK_THAT(p[0], Contains("g.yaml:2:") && Contains("unknown variable ${NOPE_NOT_SET_ANYWHERE}"));
}

TEST_CASE("sweeps: lists and ranges become alternatives", "[graph]") {
  Graph g = parse_graph_text(R"(experiment: t
inputs: [{type: broad, paths: a.mat}]
filters:
  - plugin: madgwick
    params: {beta: {from: 0.1, to: 0.5, step: 0.1}, mag_reference_scale: [full, half]}
  - plugin: gyro
    params: {gyro_bias: [[0, 0, 0], [0.01, 0, 0]]}
)", "g.yaml", "/graphs");
  resolve_graph(g, test::plugins());
  const auto &beta = g.filters[0].params[0];
  REQUIRE(beta.alternatives.size() == 5);
  CHECK(beta.alternatives[4][0] == Approx(0.5));
  CHECK(beta.labels[1] == "0.2");
  CHECK(g.filters[0].params[1].labels == std::vector<std::string>{"full", "half"});
  CHECK(g.filters[1].params[0].alternatives.size() == 2);
  const auto p = test::graph_problems(R"(experiment: t
inputs: [{type: broad, paths: a.mat}]
filters:
  - plugin: madgwick
    params: {beta: {from: 0.5, to: 0.1, step: 0}}
)", false);
  REQUIRE(p.size() == 2);
  CHECK_THAT(p[0], Contains("step: must be positive"));
  CHECK_THAT(p[1], Contains("'to' is below 'from'"));
}

TEST_CASE("duplicate filter names and a top level that is not a mapping are errors", "[graph]") {
  const auto p = test::graph_problems(R"(experiment: t
inputs: [{type: broad, paths: a.mat}]
filters: [madgwick, madgwick]
)", false);
  REQUIRE(p.size() == 1);
  CHECK_THAT(p[0], Contains("g.yaml:3:") && Contains("'madgwick' is used by another filter"));
  const auto q = test::graph_problems("- a\n- b\n", false);
  REQUIRE(q.size() == 1);
  CHECK_THAT(q[0], Contains("expected a mapping at the top level"));
}

TEST_CASE("a missing graph file is an error naming it", "[graph]") {
  CHECK_THROWS_WITH(parse_graph("/nonexistent/graph.yaml"), Contains("/nonexistent/graph.yaml") && Contains("cannot read"));
}

TEST_CASE("select: the folds must be a property of every input's recordings; the metric must exist", "[graph][selection]") {
  const std::string head = R"(experiment: t
inputs:
  - {type: broad, paths: [a.mat]}
filters: [madgwick]
sinks:
  - type: metrics
    metrics: [total_rmse]
)";
  auto p = test::graph_problems(head + "    select: {by: user}\n", false);
  REQUIRE(p.size() == 1);
  CHECK_THAT(p[0], Contains("g.yaml:8:") &&
                       Contains("sinks[0].select.by: 'user' is not a property of every input's recordings; expected one "
                                "of: recording, input, dataset, group, condition"));
  p = test::graph_problems(head + "    select: {by: group, metric: qad}\n", false);
  REQUIRE(p.size() == 1);
  CHECK_THAT(p[0], Contains("sinks[0].select.metric: 'qad' is not a metric; expected one of: total_rmse"));
  p = test::graph_problems(head + "    select: {metric: total_rmse}\n", false);
  REQUIRE(p.size() == 1);
  CHECK_THAT(p[0], Contains("sinks[0].select.by: missing (the recording property that names the folds"));
  p = test::graph_problems(head + "    select: user\n", false);
  REQUIRE(p.size() == 1);
  CHECK_THAT(p[0], Contains("sinks[0].select: expected a mapping {by: PROPERTY, metric: METRIC}"));

  Graph g = parse_graph_text(head + "    select: {by: group}\n", "g.yaml", "/graphs");
  const auto *metrics = dynamic_cast<const MetricsSink *>(g.sinks[0].sink.get());
  REQUIRE(metrics);
  CHECK(metrics->select.by == "group");
  CHECK(metrics->select.metric == "total_rmse");  // the sink's first metric
  // Two inputs: only what both provide.
  p = test::graph_problems(R"(experiment: t
inputs:
  - {type: broad, paths: [a.mat]}
  - {type: tyrex, root: /x, wmm: /w}
filters: [madgwick]
sinks:
  - {type: metrics, select: {by: group}}
)", false);
  REQUIRE(p.size() == 1);
  CHECK_THAT(p[0], Contains("expected one of: recording, input, dataset"));
}
