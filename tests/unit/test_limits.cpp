// Limits before work (docs/graph.md, "Limits"): ${NAME} expansion and the graph's text are capped, and a
// graph making more jobs than the limit is refused, before anything is built, with the job count and a
// time measured on this machine.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/sweep.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/runner/job_limit.hpp>
#include <attitude/runner/runner.hpp>

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sys/wait.h>

using namespace attitude;
using Catch::Matchers::Contains;

namespace {

// The issue's expansion bomb: 10 levels, each variable eight copies of the previous one (8^10 bytes, 1 GiB).
std::string vars_bomb() {
  std::string y = "experiment: t\nvars:\n  v0: \"xxxxxxxx\"\n";
  for (int k = 1; k <= 10; ++k) {
    y += "  v" + std::to_string(k) + ": \"";
    for (int i = 0; i < 8; ++i) y += "${v" + std::to_string(k - 1) + "}";
    y += "\"\n";
  }
  return y + "description: \"${v10}\"\n";
}

// Madgwick's parameters swept over 100000 values each (steps exact in binary): 10^10 parameter sets.
const char *kHugeSweep =
    "{beta: {from: 0, to: 6.10345458984375, step: 0.00006103515625}, "
    "zeta_start_s: {from: 0, to: 99999, step: 1}}";

}  // namespace

TEST_CASE("substitute stops at its byte limit and says so", "[graph][limits]") {
  const std::map<std::string, std::string> vars = {{"A", "abcd"}};
  bool cut = true;
  CHECK(substitute("x${A}y", vars, nullptr, 6, &cut) == "xabcdy");
  CHECK_FALSE(cut);
  CHECK(substitute("x${A}y", vars, nullptr, 4, &cut) == "x");  // the whole value, or none of it
  CHECK(cut);
  CHECK(substitute("xyz", vars, nullptr, 2, &cut) == "xy");
  CHECK(cut);
}

TEST_CASE("a vars expansion bomb is refused at 1 MiB, naming the field", "[graph][limits]") {
  const std::string y = vars_bomb();
  REQUIRE(y.size() < 800);  // the issue's bomb is 737 bytes
  const auto p = test::graph_problems(y, false);
  REQUIRE(p.size() == 1);  // refused at the first field past the budget: nothing after it is read
  // v_k has 8^(k+1) bytes: v6 (2 MiB) is the first past the budget (v0..v5 make 8 + 64 + ... + 8^6 = 299592).
  CHECK_THAT(p[0],
             Contains("g.yaml:9:") && Contains("vars.v6: substituting ${...} would make more than 1048576 bytes"));
}

TEST_CASE("variables expanding to less than 1 MiB in all are accepted", "[graph][limits]") {
  // 5 levels of x8 from 8 bytes: v5 has 8^6 = 262144 bytes; v0..v5 and one use make 2 * 299592 bytes < 1 MiB.
  std::string y = "experiment: t\nvars:\n  v0: \"xxxxxxxx\"\n";
  for (int k = 1; k <= 5; ++k) {
    y += "  v" + std::to_string(k) + ": \"";
    for (int i = 0; i < 8; ++i) y += "${v" + std::to_string(k - 1) + "}";
    y += "\"\n";
  }
  y += "description: \"${v5}\"\ninputs: [{type: broad, paths: [a.csv]}]\nfilters: [madgwick]\n";
  const Graph g = parse_graph_text(y, "g.yaml", "/graphs");
  CHECK(g.description.size() == 262144);
}

TEST_CASE("a graph of more than 1 MiB of text is refused, with its bases", "[graph][limits]") {
  const std::string dir = test::temp_dir("graph-size");
  const std::string pad = "# " + std::string(600 * 1024, 'p') + "\n";
  {
    std::ofstream(dir + "/big.yaml") << "experiment: t\n" << pad << pad;
    std::ofstream(dir + "/base.yaml") << "experiment: t\n" << pad;
    std::ofstream(dir + "/child.yaml") << "base: base.yaml\n" << pad;
    std::ofstream(dir + "/small.yaml") << "base: base.yaml\ndescription: d\ninputs: [{type: broad, paths: [a.csv]}]\n"
                                       << "filters: [madgwick]\n";
  }
  try {
    parse_graph(dir + "/big.yaml");
    FAIL("a 1.2 MiB graph was accepted");
  } catch (const GraphError &e) {
    CHECK_THAT(e.what(), Contains("big.yaml: 1228820 bytes, more than the limit of 1048576 for a graph"));
  }
  try {
    parse_graph(dir + "/child.yaml");
    FAIL("a graph and base of 1.2 MiB were accepted");
  } catch (const GraphError &e) {
    CHECK_THAT(
        e.what(),
        Contains("base.yaml: the graph and its bases make 1228836 bytes of text, more than the limit of 1048576"));
  }
  CHECK(parse_graph(dir + "/small.yaml").description == "d");
}

TEST_CASE("parameter sets are counted without being built, saturating", "[graph][sweep][limits]") {
  // Two ranges of 100000 values each: 10^10 sets, a million times the limit.
  Graph g = parse_graph_text(
      "experiment: t\ninputs: [{type: broad, paths: [a.csv]}]\nfilters:\n"
      "  - plugin: madgwick\n    params: " +
          std::string(kHugeSweep) + "\n",
      "g.yaml", "/graphs");
  resolve_graph(g, test::plugins());
  REQUIRE(g.filters[0].params[0].alternatives.size() == 100000);
  REQUIRE(g.filters[0].params[1].alternatives.size() == 100000);
  CHECK(param_set_count(g.filters[0]) == 10000000000ull);
  CHECK(job_count(g, 126) == 1260000000000ull);
  CHECK(job_count(g, SIZE_MAX) == SIZE_MAX);  // saturates instead of wrapping
  CHECK(saturating_mul(SIZE_MAX / 2, 3) == SIZE_MAX);
  CHECK(saturating_mul(0, SIZE_MAX) == 0);
  try {
    param_sets(g.filters[0]);
    FAIL("10^10 parameter sets were built");
  } catch (const GraphError &e) {
    CHECK_THAT(e.what(), Contains("filter 'madgwick': 10000000000 parameter sets, more than the limit of 100000"));
  }
  // Below the limit the sets are built in order, the last parameter fastest.
  g.filters[0].params[0].alternatives.resize(2);
  g.filters[0].params[1].alternatives.resize(3);
  const auto sets = param_sets(g.filters[0]);
  REQUIRE(sets.size() == 6);
  CHECK(param_set_label(g.filters[0], sets[4]) == "madgwick[beta=6.103515625e-05,zeta_start_s=1]");
}

TEST_CASE("human_duration", "[limits]") {
  CHECK(human_duration(40) == "40 s");
  CHECK(human_duration(725) == "12 min");
  CHECK(human_duration(5.1 * 3600) == "5.1 h");
  CHECK(human_duration(3.25 * 86400) == "3.2 days");
  CHECK(human_duration(1e10) == "317 years");
}

TEST_CASE("a graph making more jobs than the limit is refused with the count and a measured time", "[runner][limits]") {
  const std::string dir = test::temp_dir("job-limit");
  SyntheticSpec spec;
  spec.duration_s = 10;  // 1001 samples at 100 Hz
  spec.segments = {{10, Vec3(0.1, 0.2, 0.3)}};
  test::write_broad_csv(synthesize(spec), dir + "/a.csv");
  test::write_broad_csv(synthesize(spec), dir + "/b.csv");
  const std::string yaml = "experiment: lim\ninputs: [{name: syn, type: broad, paths: [\"" + dir +
                           "/*.csv\"]}]\nfilters:\n  - plugin: madgwick\n    params: " + kHugeSweep +
                           "\nsinks: [{type: metrics, out: t}]\n";
  Graph g = parse_graph_text(yaml, dir + "/g.yaml", dir);
  resolve_graph(g, test::plugins());
  RunOptions opt;
  opt.output_dir = dir + "/out";
  opt.threads = 2;
  std::string msg;
  try {
    run_graph(g, opt);
    FAIL("2 * 10^10 jobs started");
  } catch (const GraphError &e) {
    msg = e.what();
  }
  CHECK_THAT(msg, Contains("g.yaml: the graph makes 20000000000 jobs ('madgwick': 10000000000 parameter sets, x 2 "
                           "recordings), more than the limit of 100000 (`attitude run --max-jobs N` raises it)."));
  CHECK_THAT(msg, Contains("syn: 1001 samples (a)"));
  CHECK_THAT(msg, Contains("on 2 worker threads."));
  CHECK_FALSE(std::filesystem::exists(dir + "/out/run.json"));  // nothing ran
  // The time follows from the rate printed: 2 * 10^10 jobs x 1001 samples / rate / 2 threads.
  std::smatch m;
  REQUIRE(std::regex_search(msg, m, std::regex("madgwick ([0-9.e+]+) samples/s")));
  const double rate = std::stod(m[1]);
  CHECK(rate > 1e4);  // any machine runs madgwick faster than 10^4 samples/s
  const double seconds = 2e10 * 1001 / rate / 2;
  // The duration printed, back in seconds: within the rounding of the rate (3 digits) and of the duration.
  INFO(msg);
  REQUIRE(std::regex_search(msg, m, std::regex("about ([0-9.e+]+) (years|days|h|min|s) on")));
  const std::map<std::string, double> unit = {
      {"years", 365.25 * 86400}, {"days", 86400}, {"h", 3600}, {"min", 60}, {"s", 1}};
  CHECK(std::stod(m[1]) * unit.at(m[2]) == Approx(seconds).epsilon(0.01));

  // At the limit it runs: 2 x 3 sets x 2 recordings = 12 jobs with max_jobs 12; 13 would be refused at 12.
  g.filters[0].params[0].alternatives.resize(2);
  g.filters[0].params[0].labels.resize(2);
  g.filters[0].params[1].alternatives.resize(3);
  g.filters[0].params[1].labels.resize(3);
  opt.max_jobs = 12;
  const RunSummary sum = run_graph(g, opt);
  CHECK(sum.jobs_total == 12);
  CHECK(sum.ok());
  opt.max_jobs = 11;
  CHECK_THROWS_AS(run_graph(g, opt), GraphError);
}

TEST_CASE("the CLI: too many jobs is a graph error (exit 2) unless --max-jobs raises the limit",
          "[runner][cli][limits]") {
  const std::string dir = test::temp_dir("job-limit-cli");
  SyntheticSpec spec;
  spec.duration_s = 2;
  test::write_broad_csv(synthesize(spec), dir + "/a.csv");
  std::ofstream(dir + "/g.yaml") << "experiment: lim\ninputs: [{type: broad, paths: [\"${GRAPH_DIR}/a.csv\"]}]\n"
                                 << "filters:\n  - plugin: madgwick\n    params: {beta: [0.01, 0.02, 0.03]}\n"
                                 << "sinks: [{type: metrics, out: t}]\n";
  auto run = [&](const std::string &args, std::string &err) {
    const std::string cmd = std::string(ATTITUDE_CLI) + " run " + dir + "/g.yaml -q -o " + dir + "/out " + args +
                            " > /dev/null 2> " + dir + "/err";
    const int rc = std::system(cmd.c_str());
    err = read_file(dir + "/err");
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  std::string err;
  CHECK(run("--max-jobs 2", err) == 2);
  CHECK_THAT(err, Contains("error: " + dir +
                           "/g.yaml: the graph makes 3 jobs ('madgwick': 3 parameter sets, x 1 "
                           "recording), more than the limit of 2"));
  CHECK(run("--max-jobs 3", err) == 0);
  CHECK(run("--max-jobs 0", err) == 2);  // not a limit
}
