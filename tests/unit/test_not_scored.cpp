// A job with nothing to score (docs/robustness.md, "Damaged values"): a warning, and its scores null in
// run.json rather than 0 (a script must not read them as perfect); scores that were not computed
// (scores_offset_removed without remove_offset) are null too.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/runner/runner.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <regex>

using namespace attitude;
using Catch::Matchers::Contains;

namespace {

struct Run {
  RunSummary sum;
  std::vector<std::string> warnings;
  std::string run_json, dir;
};

// Two recordings: one with ground truth, one whose ground truth is all NaN.
Run run_with_nan_truth(bool remove_offset) {
  const std::string dir = test::temp_dir(remove_offset ? "not-scored-offset" : "not-scored");
  SyntheticSpec spec;
  spec.duration_s = 3;
  spec.segments = {{3, Vec3(0.1, 0.2, 0.3)}};
  Recording r = synthesize(spec);
  test::write_broad_csv(r, dir + "/a_truth.csv");
  for (Quat &q : r.truth) q = nan_quat();
  test::write_broad_csv(r, dir + "/b_nan.csv");
  Graph g = parse_graph_text("experiment: ns\ninputs: [{type: broad, paths: [\"" + dir +
                                 "/*.csv\"]}]\n"
                                 "filters: [madgwick]\nsinks: [{type: metrics, print: false, remove_offset: " +
                                 (remove_offset ? std::string("true") : std::string("false")) + ", out: t}]\n",
                             dir + "/g.yaml", dir);
  resolve_graph(g, test::plugins());
  RunOptions opt;
  opt.output_dir = dir + "/out";
  Run out;
  out.dir = dir;
  opt.log = [&](RunMessage k, const std::string &t) {
    if (k == RunMessage::warning) out.warnings.push_back(t);
  };
  out.sum = run_graph(g, opt);
  out.run_json = read_file(dir + "/out/run.json");
  return out;
}

// The "scores" object of the job on `recording` in run.json's text.
std::string scores_text(const std::string &run_json, const std::string &recording, const char *key = "scores") {
  const std::size_t at = run_json.find("\"recording\": \"" + recording + "\"");
  REQUIRE(at != std::string::npos);
  const std::size_t s = run_json.find(std::string("\"") + key + "\": {", at);
  REQUIRE(s != std::string::npos);
  return run_json.substr(s, run_json.find('}', s) - s + 1);
}

}  // namespace

TEST_CASE("ground truth with nothing to score: a warning, the job not scored, null in run.json", "[runner][damaged]") {
  const Run r = run_with_nan_truth(false);
  REQUIRE(r.sum.jobs.size() == 2);
  CHECK(r.sum.jobs[0].scores.n > 0);
  CHECK(r.sum.jobs[1].ok);  // the filter ran: its job did not fail
  CHECK(r.sum.jobs[1].scores.n == 0);
  CHECK(r.warnings ==
        std::vector<std::string>{
            "filter 'madgwick': nothing to score on 1 of 2 recording(s) (b_nan): no scored sample has both "
            "an estimate and finite ground truth; not scored (null in run.json)"});
  const std::string unscored = scores_text(r.run_json, "b_nan");
  CHECK_THAT(unscored, Contains("\"n\": 0, \"total_rmse\": null, \"heading_rmse\": null"));
  CHECK_FALSE(
      std::regex_search(unscored.substr(unscored.find("\"n\": 0,") + 7), std::regex(": [-0-9]")));  // no number but n
  CHECK_THAT(unscored,
             Contains("\"not_scored\": \"no scored sample has both an estimate and finite ground truth\"}"));
  CHECK_THAT(scores_text(r.run_json, "a_truth"), !Contains("null") && !Contains("not_scored"));
  // Not computed (no sink removes the offset): null as well, with that reason.
  CHECK_THAT(scores_text(r.run_json, "a_truth", "scores_offset_removed"),
             Contains("\"n\": 0, \"total_rmse\": null") &&
                 Contains("\"not_scored\": \"not computed: no sink of the graph sets remove_offset\"}"));
  // Read back: NaN, n = 0; written again: the same text.
  const RunSummary back = read_run_json(r.dir + "/out/run.json");
  CHECK(back.jobs[1].scores.n == 0);
  CHECK(std::isnan(back.jobs[1].scores.total_rmse));
  CHECK(run_to_json(back) == r.run_json);
}

TEST_CASE("offset removal on a recording with nothing to score is null too", "[runner][damaged]") {
  const Run r = run_with_nan_truth(true);
  CHECK_THAT(scores_text(r.run_json, "b_nan", "scores_offset_removed"), Contains("\"n\": 0, \"total_rmse\": null"));
  CHECK_THAT(scores_text(r.run_json, "a_truth", "scores_offset_removed"), !Contains("null"));
  REQUIRE(r.warnings.size() == 1);
}
