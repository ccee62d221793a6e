// The runner and the command-line program on recordings written here (BROAD CSV format from synthetic
// data): tables, files written whole, failures isolated to their job, exit statuses.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/runner/runner.hpp>

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace attitude;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

struct Fixture {
  std::string dir = test::temp_dir("runner");
  Fixture() {
    SyntheticSpec a;
    a.duration_s = 5;
    a.segments = {{5, Vec3(0.1, 0.2, 0.3)}};
    test::write_broad_csv(synthesize(a), dir + "/a_short.csv");
    SyntheticSpec b;
    b.segments = {{20, Vec3(-0.2, 0.1, 0.1)}};
    test::write_broad_csv(synthesize(b), dir + "/b_long.csv");
    std::ofstream(dir + "/c_broken.csv") << "t,gx\n1,2\n";  // unreadable: wrong header
  }
  std::string graph(const std::string &filters, const std::string &pattern = "*.csv") const {
    const std::string p = dir + "/g.yaml";
    std::ofstream(p) << "experiment: rt\ninputs:\n  - {type: broad, paths: [\"${GRAPH_DIR}/" << pattern << "\"]}\n"
                     << "plugin_paths: [\"" << test::test_plugin_dir() << "\"]\n"
                     << "filters:\n" << filters
                     << "sinks:\n  - {type: metrics, metrics: [broad, qad_mean], out: table.csv}\n"
                     << "  - {type: estimates}\n";
    return p;
  }
};


}  // namespace

TEST_CASE("a run isolates a failing recording and a failing filter, and finishes the rest", "[runner]") {
  Fixture fx;
  PluginRegistry reg;
  reg.scan({test::test_plugin_dir(), ATTITUDE_TEST_BUILD_PLUGIN_DIR});
  Graph g = parse_graph(fx.graph("  - gyro\n  - {plugin: test.sdk-probe, name: probe, params: {fail_at_s: 10}}\n"));
  resolve_graph(g, reg);
  RunOptions opt;
  opt.output_dir = fx.dir + "/out";
  const RunSummary s = run_graph(g, opt);
  REQUIRE(s.recordings.size() == 3);
  CHECK(s.recordings[0].name == "a_short");
  CHECK(s.recordings[1].name == "b_long");
  CHECK_FALSE(s.recordings[2].ok);  // c_broken.csv
  REQUIRE(s.jobs.size() == 6);      // 2 filters x 3 recordings, in that order
  CHECK(s.jobs[0].ok);              // gyro on a
  CHECK(s.jobs[1].ok);              // gyro on b
  CHECK_FALSE(s.jobs[2].ok);        // gyro on c: the recording could not be read
  CHECK(s.jobs[3].ok);              // probe on a (5 s: never reaches 10 s)
  CHECK_FALSE(s.jobs[4].ok);
  CHECK_THAT(s.jobs[4].error, Contains("ATT_E_NUMERIC") && Contains("failed on purpose") && Contains("sample 1000 (t = 10.000000 s)"));
  // Gyro integration of exact, noise-free rates reproduces the truth (exact exponential).
  CHECK(s.jobs[0].scores.total_rmse < 1e-6);
  CHECK(s.jobs[1].scores.n == 2001);
  REQUIRE(s.problems.size() == 2);
  CHECK_THAT(s.problems[0], Contains("c_broken.csv:2: 2 columns, expected 14"));
  CHECK_THAT(s.problems[1], Contains("probe") && Contains("b_long"));
  // The table files are complete: a header and one row per job plus a mean row per filter.
  const std::string csv = read_file(fx.dir + "/out/table.csv");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 9);
  CHECK_THAT(csv, Contains("probe,b_long,FAILED"));
  CHECK_THAT(read_file(fx.dir + "/out/table.md"), Contains("| probe | b_long | FAILED |"));
  CHECK_THAT(read_file(fx.dir + "/out/table.json"), Contains("\"rows\": [") && Contains("[\"probe\", \"b_long\", \"FAILED\""));
  // run.json holds every job and reads back.
  const RunSummary back = read_run_json(fx.dir + "/out/run.json");
  REQUIRE(back.jobs.size() == 6);
  CHECK(back.jobs[1].scores.total_rmse == s.jobs[1].scores.total_rmse);
  CHECK(back.jobs[4].error == s.jobs[4].error);
  // Estimates exist for the jobs that ran, one row per sample.
  const std::string est = read_file(fx.dir + "/out/estimates/a_short/gyro.csv");
  CHECK(std::count(est.begin(), est.end(), '\n') == 502);
  CHECK_FALSE(fs::exists(fx.dir + "/out/estimates/b_long/probe.csv"));
  for (const auto &e : fs::recursive_directory_iterator(fx.dir + "/out"))
    CHECK(e.path().string().find(".tmp-") == std::string::npos);  // no partial files left
}

TEST_CASE("parallel and serial runs give identical results", "[runner]") {
  Fixture fx;
  PluginRegistry reg;
  reg.scan({ATTITUDE_TEST_BUILD_PLUGIN_DIR});
  Graph g = parse_graph(fx.graph("  - {plugin: madgwick, params: {beta: [0.02, 0.05, 0.1]}}\n  - mahony\n", "[ab]_*.csv"));
  resolve_graph(g, reg);
  RunOptions opt;
  opt.output_dir = fx.dir + "/serial";
  opt.threads = 1;
  const RunSummary a = run_graph(g, opt);
  opt.output_dir = fx.dir + "/parallel";
  opt.threads = 4;
  const RunSummary b = run_graph(g, opt);
  REQUIRE(a.jobs.size() == 8);
  REQUIRE(b.jobs.size() == 8);
  for (std::size_t i = 0; i < a.jobs.size(); ++i) {
    CHECK(a.jobs[i].filter_label == b.jobs[i].filter_label);
    CHECK(a.jobs[i].scores.total_rmse == b.jobs[i].scores.total_rmse);  // bitwise
  }
  CHECK(a.jobs[0].filter_label == "madgwick[beta=0.02]");
  CHECK(read_file(fx.dir + "/serial/estimates/b_long/mahony.csv") == read_file(fx.dir + "/parallel/estimates/b_long/mahony.csv"));
}

TEST_CASE("the CLI: exit 0 on success, 1 when a job failed, 2 on a bad graph or usage", "[runner][cli]") {
  Fixture fx;
  std::string out;
  CHECK(test::run_cli("run -q -o " + fx.dir + "/o1 " + fx.graph("  - gyro\n", "[ab]_*.csv"), &out) == 0);
  CHECK_THAT(out, Contains("gyro") && Contains("a_short") && Contains("b_long") && Contains("mean (2)"));
  CHECK(test::run_cli("run -q -o " + fx.dir + "/o2 " + fx.graph("  - gyro\n"), &out) == 1);  // c_broken.csv
  CHECK_THAT(out, Contains("recording skipped") && Contains("c_broken.csv"));
  CHECK(test::run_cli("run " + fx.graph("  - {plugin: gyro, params: {nope: 1}}\n"), &out) == 2);
  CHECK_THAT(out, Contains("g.yaml:") && Contains("has no parameter 'nope'"));
  CHECK(test::run_cli("run /nonexistent.yaml", &out) == 2);
  CHECK(test::run_cli("frobnicate", &out) == 2);
  CHECK(test::run_cli("run", &out) == 2);
  CHECK(test::run_cli("--help", &out) == 0);
  CHECK_THAT(out, Contains("run") && Contains("plugins") && Contains("describe"));
}

TEST_CASE("the CLI lists plugins and describes parameters", "[runner][cli]") {
  std::string out;
  CHECK(test::run_cli("plugins", &out) == 0);
  for (const char *id : {"madgwick", "mahony", "gyro", "triad", "c_complementary"}) CHECK_THAT(out, Contains(id));
  CHECK_THAT(out, Contains("realtime") && Contains("madgwick.so"));
  CHECK(test::run_cli("describe madgwick", &out) == 0);
  CHECK_THAT(out, Contains("beta") && Contains("rad/s") && Contains("[0, 10]") && Contains("0.08") &&
                      Contains("full|half") && Contains("runtime"));
  CHECK(test::run_cli("describe madgwik", &out) == 2);
  CHECK_THAT(out, Contains("did you mean 'madgwick'"));
  CHECK(test::run_cli("plugins -p " + test::test_plugin_dir(), &out) == 0);
  CHECK_THAT(out, Contains("4 plugin file problem(s):") && Contains("duplicate_id.so") && Contains("test.sdk-probe"));
}

// SIGINT in the middle of a sweep: the finished jobs are kept in run.json, no partial file is left under a
// final name (nor any temporary file), the exit status is 130; --resume then finishes the run.
TEST_CASE("an interrupted run keeps its finished jobs and resumes", "[runner][cli][signal]") {
  Fixture fx;
  const std::string graph = fx.dir + "/slow.yaml";
  {
    std::ofstream g(graph);
    g << "experiment: slow\ninputs: [{type: broad, paths: [\"" << fx.dir << "/b_long.csv\"]}]\n"
      << "plugin_paths: [\"" << test::test_plugin_dir() << "\"]\n"
      << "threads: 1\n"
      << "filters: [{plugin: test.sdk-probe, name: probe, params: {gain: {from: 0, to: 1, step: 0.025}, sleep_us: 30}}]\n"
      << "sinks: [{type: metrics, out: table, print: false}, {type: estimates}]\n";
  }
  const std::string out = fx.dir + "/slow-out";
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(ATTITUDE_CLI, ATTITUDE_CLI, "run", "-q", "-o", out.c_str(), graph.c_str(), static_cast<char *>(nullptr));
    ::_exit(127);
  }
  // 41 jobs of 2001 samples, each sleeping at least 30 us per sample: interrupt once the first jobs are done.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  std::size_t written = 0;
  while (written < 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    written = 0;
    std::error_code ec;
    if (fs::exists(out + "/estimates/b_long", ec))
      for (const auto &e : fs::directory_iterator(out + "/estimates/b_long", ec)) written += e.path().extension() == ".csv";
  }
  REQUIRE(written >= 3);
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 130);
  const RunSummary part = read_run_json(out + "/run.json");
  CHECK(part.interrupted);
  std::size_t ok = 0, not_run = 0;
  for (const auto &j : part.jobs) {
    ok += j.ok ? 1 : 0;
    not_run += j.error.rfind("not run:", 0) == 0 ? 1 : 0;
  }
  INFO(ok << " jobs finished, " << not_run << " not run");
  CHECK(ok > 0);
  CHECK(not_run > 0);
  CHECK(ok + not_run == 41);
  CHECK_FALSE(fs::exists(out + "/table.csv"));  // no table from a partial run
  for (const auto &e : fs::recursive_directory_iterator(out)) CHECK(e.path().string().find(".tmp-") == std::string::npos);
  // Every estimates file under its final name is complete: a header and one row per sample.
  std::size_t complete = 0;
  for (const auto &e : fs::recursive_directory_iterator(out + "/estimates")) {
    if (!e.is_regular_file()) continue;
    const std::string text = read_file(e.path().string());
    CHECK(std::count(text.begin(), text.end(), '\n') == 2002);
    ++complete;
  }
  CHECK(complete >= ok);
  // Resume: only the rest runs; the result equals a run from scratch.
  std::string text;
  CHECK(test::run_cli("run --resume -o " + out + " " + graph, &text) == 0);
  CHECK_THAT(text, Contains("resumed: " + std::to_string(ok) + " of 41 jobs reused (identity unchanged)"));
  const RunSummary whole = read_run_json(out + "/run.json");
  CHECK_FALSE(whole.interrupted);
  for (const auto &j : whole.jobs) CHECK(j.ok);
  CHECK(test::run_cli("run -q -o " + fx.dir + "/fresh " + graph) == 0);
  CHECK(read_file(out + "/table.csv") == read_file(fx.dir + "/fresh/table.csv"));
}
