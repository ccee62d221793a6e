// Misbehaving plugins (tests/plugins/hostile.cpp): the host flags their output, stops that filter on that
// recording with a message, and finishes every other job; with isolation even a crash, an exception across
// the C boundary or a hang is only a failed job.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/io/table_writer.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/runner/runner.hpp>

#include <catch2/catch.hpp>

#include <chrono>
#include <fstream>

using namespace attitude;
using Catch::Matchers::Contains;

namespace {

RunSummary run(const std::string &name, const std::vector<std::string> &filters, bool isolate, double timeout,
               std::string *out_dir = nullptr) {
  const std::string dir = test::temp_dir(name);
  if (out_dir) *out_dir = dir + "/out";
  SyntheticSpec spec;
  spec.duration_s = 10;
  test::write_broad_csv(synthesize(spec), dir + "/a.csv");
  spec.seed = 2;
  test::write_broad_csv(synthesize(spec), dir + "/b.csv");
  std::string yaml = "experiment: hostile\ninputs: [{type: broad, paths: [\"" + dir + "/*.csv\"]}]\nplugin_paths: [\"" +
                     test::test_plugin_dir() + "\"]\nfilters:\n";
  for (const auto &f : filters) yaml += "  - " + f + "\n";
  yaml += "sinks: [{type: metrics, out: table, print: false}]\n";
  Graph g = parse_graph_text(yaml, "hostile.yaml", dir);
  PluginRegistry reg;
  reg.scan({test::test_plugin_dir(), ATTITUDE_TEST_BUILD_PLUGIN_DIR});
  resolve_graph(g, reg);
  RunOptions opt;
  opt.output_dir = dir + "/out";
  opt.isolate = isolate;
  opt.job_timeout_s = timeout;
  return run_graph(g, opt);
}

const JobResult &job(const RunSummary &s, const std::string &filter, const std::string &recording) {
  for (const auto &j : s.jobs)
    if (j.filter_label == filter && j.recording == recording) return j;
  FAIL("no job " << filter << " on " << recording);
  return s.jobs.front();
}

}  // namespace

TEST_CASE("bad output and errors stop only that filter on that recording", "[hostile]") {
  std::string out;
  const RunSummary s = run("hostile-inproc", {"gyro", "test.hostile-nan", "test.hostile-nonunit", "test.hostile-error",
                                              "test.hostile-overflow", "madgwick"},
                           false, 0.0, &out);
  REQUIRE(s.jobs.size() == 12);
  for (const char *rec : {"a", "b"}) {
    INFO(rec);
    CHECK(job(s, "gyro", rec).ok);
    CHECK(job(s, "madgwick", rec).ok);
    CHECK_THAT(job(s, "test.hostile-nan", rec).error, Contains("sample 100") && Contains("non-finite or non-unit attitude"));
    CHECK_THAT(job(s, "test.hostile-nonunit", rec).error, Contains("sample 100") && Contains("non-finite or non-unit"));
    CHECK_THAT(job(s, "test.hostile-error", rec).error, Contains("sample 100") && Contains("ATT_E_NUMERIC") &&
                                                             Contains("hostile filter failed on purpose"));
    CHECK_THAT(job(s, "test.hostile-overflow", rec).error, Contains("sample 100") && Contains("wrote past the end of its output"));
  }
  // The table is complete: the failures are marked, the good filters scored.
  const std::string csv = read_file(out + "/table.csv");
  CHECK_THAT(csv, Contains("test.hostile-nan,a,FAILED") && Contains("gyro,a,"));
}

TEST_CASE("with isolation a crash, an exception across the boundary and a hang are failed jobs", "[hostile]") {
  const auto t0 = std::chrono::steady_clock::now();
  const RunSummary s = run("hostile-isolated", {"gyro", "test.hostile-crash", "test.hostile-throw", "test.hostile-slow",
                                                "test.hostile-nan"},
                           true, 3.0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  REQUIRE(s.jobs.size() == 10);
  for (const char *rec : {"a", "b"}) {
    INFO(rec);
    CHECK(job(s, "gyro", rec).ok);
    CHECK(job(s, "gyro", rec).scores.total_rmse < 1e-6);  // exact integration of noise-free rates
    CHECK_THAT(job(s, "test.hostile-crash", rec).error, Contains("crashed with signal 11 (SIGSEGV)"));
    // An exception across the C interface is undefined behaviour; when the unwinder reaches the host it
    // is caught and reported, otherwise the process aborts (a crash, contained the same way).
    const std::string thrown = job(s, "test.hostile-throw", rec).error;
    CHECK((thrown.find("a C++ exception crossed the plugin's C interface") != std::string::npos ||
           thrown.find("crashed with signal 6 (SIGABRT)") != std::string::npos));
    CHECK_THAT(job(s, "test.hostile-slow", rec).error, Contains("exceeded the time limit of 3"));
    CHECK_THAT(job(s, "test.hostile-nan", rec).error, Contains("non-finite or non-unit attitude"));
  }
  // Two slow jobs killed after 3 s each, in parallel at best: the run does not wait for them to finish
  // (each would take 2 s x 900 samples).
  CHECK(seconds < 20.0);
}
