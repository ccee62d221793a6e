// The shard/merge contract that sweeps on a cluster rely on (tools/slurm/, docs/slurm.md), without Slurm:
// `--shard K/N` runs exactly the jobs whose index (in the whole run's filter x parameter set x recording
// order) is K modulo N, so the N shards together hold every job exactly once; `merge` of the N run.json
// files rebuilds byte for byte the tables of the unsharded run; and merge refuses, with a message naming
// the problem, anything that is not exactly the N shards of one run.
//
// Why "byte for byte" is the right bound: a job's scores depend only on its filter, parameter set and
// recording (each job owns its plugin instance, the recording is read by the same code in every shard),
// and the tables are computed from run.json alone, whose numbers are written with %.17g, which reads back
// to the same double. So nothing may differ, apart from the jobs' wall times, which no table here shows.
#include <sys/wait.h>

#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/core/synthetic.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/io/table_writer.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/runner/journal.hpp>
#include <attitude/runner/runner.hpp>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include "support.hpp"

using namespace attitude;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// A synthetic recording as a BROAD CSV + meta.json (every sample scored).

// Three noisy recordings and a sweep: madgwick x 4 betas, mahony x 2 kp, gyro = 7 parameter sets, 21 jobs.
struct Sweep {
  std::string dir = test::temp_dir("shard-merge");
  static constexpr std::size_t kJobs = 21;

  Sweep() {
    for (int i = 0; i < 3; ++i) {
      SyntheticSpec s;
      s.segments = {{4, Vec3(0.3, -0.1, 0.2 * (i + 1))}, {4, Vec3(-0.2, 0.4, 0.1)}};
      s.gyro_noise = 0.01;
      s.accel_noise = 0.05;
      s.mag_noise = 0.5;
      s.gyro_bias = Vec3(0.002, -0.001, 0.003);
      s.seed = static_cast<uint64_t>(10 + i);
      test::write_broad_csv(synthesize(s), dir + "/rec" + std::to_string(i) + ".csv");
    }
  }
  // The graph file; `betas` lets a test make a different run of the same experiment.
  std::string graph(const std::string &name = "g.yaml", const std::string &betas = "[0.02, 0.05, 0.1, 0.2]") const {
    const std::string p = dir + "/" + name;
    std::ofstream(p)
        << "experiment: shards\n"
        << "inputs:\n  - {name: synth, type: broad, paths: [\"${GRAPH_DIR}/rec*.csv\"]}\n"
        << "filters:\n"
        << "  - {plugin: madgwick, params: {beta: " << betas << "}}\n"
        << "  - {plugin: mahony, params: {kp: [0.5, 1.0]}}\n"
        << "  - gyro\n"
        << "sinks:\n"
        << "  - {type: metrics, metrics: [broad, qad_mean, yaw_std], out: scores.csv}\n"
        << "  - {type: metrics, metrics: [total_rmse], remove_offset: true, group_by: input, out: offset}\n"
        << "  - {type: recording-stats, stats: [acc_norm_std, mag_norm_mean, duration_s], out: stats}\n";
    return p;
  }
  // Madgwick's four betas and the gyro, chosen leaving one recording out (three folds).
  std::string selection_graph() const {
    const std::string p = dir + "/selection.yaml";
    std::ofstream(p) << "experiment: selection\n"
                     << "inputs:\n  - {name: synth, type: broad, paths: [\"${GRAPH_DIR}/rec*.csv\"]}\n"
                     << "filters:\n  - {plugin: madgwick, params: {beta: [0.02, 0.05, 0.1, 0.2]}}\n  - gyro\n"
                     << "sinks:\n  - {type: metrics, metrics: [total_rmse], out: scores, select: {by: recording}}\n";
    return p;
  }
};

Graph load(const std::string &path) {
  PluginRegistry reg;
  reg.scan({ATTITUDE_TEST_BUILD_PLUGIN_DIR});
  Graph g = parse_graph(path);
  resolve_graph(g, reg);
  return g;
}

RunSummary run(const Graph &g, const std::string &out, std::size_t shard = 0, std::size_t shards = 1) {
  RunOptions opt;
  opt.output_dir = out;
  opt.threads = 2;
  opt.shard = shard;
  opt.shards = shards;
  return run_graph(g, opt);
}

// Every file under dir but run.json, by path relative to dir.
std::set<std::string> table_files(const std::string &dir) {
  std::set<std::string> f;
  for (const auto &e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "run.json" &&
        e.path().filename().string().rfind(kJournalFile, 0) != 0)  // the journal is not a table
      f.insert(fs::relative(e.path(), dir).string());
  return f;
}

std::string without_times(const std::string &run_json) {
  return std::regex_replace(run_json, std::regex("\"seconds\": [^,]*,"), "\"seconds\": -,");
}

// The message merge_runs throws for these run.json files ("" if it does not throw).
std::string merge_error(const std::vector<std::string> &dirs) {
  std::vector<RunSummary> runs;
  for (const auto &d : dirs) runs.push_back(read_run_json(d + "/run.json"));
  try {
    merge_runs(runs, dirs);
  } catch (const Error &e) {
    return e.what();
  }
  return "";
}

// Through the CLI: the whole run into <dir>/whole, three shards into <dir>/s0..s2, their merge into
// <dir>/merged.
void run_whole_shards_merge(const Sweep &sw, const std::string &graph, std::string &err) {
  REQUIRE(test::run_cli("run -q -o " + sw.dir + "/whole " + graph, nullptr, &err) == 0);
  std::string dirs;
  for (int k = 0; k < 3; ++k) {
    CHECK(test::run_cli(
              "run -q --shard " + std::to_string(k) + "/3 -o " + sw.dir + "/s" + std::to_string(k) + " " + graph,
              nullptr, &err) == 0);
    dirs += " " + sw.dir + "/s" + std::to_string(k);
  }
  CHECK(test::run_cli("merge" + dirs + " -o " + sw.dir + "/merged", nullptr, &err) == 0);
}

}  // namespace

TEST_CASE("shards 1 to 7 hold every job exactly once and merge into the unsharded tables", "[shard]") {
  Sweep sw;
  const Graph g = load(sw.graph());
  const RunSummary whole = run(g, sw.dir + "/whole");
  REQUIRE(whole.ok());
  REQUIRE(whole.jobs.size() == Sweep::kJobs);
  const std::set<std::string> files = table_files(sw.dir + "/whole");
  // scores, scores-sweep (two filters have several sets), offset, offset-sweep, stats; .csv/.md/.json each.
  REQUIRE(files.size() == 15);
  const std::string whole_json = without_times(read_file(sw.dir + "/whole/run.json"));

  for (std::size_t n = 1; n <= 7; ++n) {
    INFO("N = " << n);
    std::vector<std::string> dirs;
    std::vector<RunSummary> shards;
    std::vector<int> times_seen(Sweep::kJobs, 0);
    for (std::size_t k = 0; k < n; ++k) {
      dirs.push_back(sw.dir + "/n" + std::to_string(n) + "/shard-" + std::to_string(k));
      const RunSummary s = run(g, dirs.back(), k, n);
      INFO("shard " << k);
      CHECK(s.ok());
      CHECK(s.jobs_total == Sweep::kJobs);
      CHECK(s.jobs.size() == (Sweep::kJobs - k + n - 1) / n);  // the indices k, k + n, ... below 21
      for (const auto &j : s.jobs) {
        REQUIRE(j.index < Sweep::kJobs);
        CHECK(j.index % n == k);
        ++times_seen[j.index];
        // The same job as in the unsharded run, with the same scores (bitwise).
        const JobResult &w = whole.jobs[j.index];
        CHECK(j.filter_label == w.filter_label);
        CHECK(j.recording == w.recording);
        CHECK(j.scores.total_rmse == w.scores.total_rmse);
      }
      shards.push_back(read_run_json(dirs.back() + "/run.json"));
      CHECK(shards.back().shard == k);
      CHECK(shards.back().shards == n);
    }
    CHECK(std::all_of(times_seen.begin(), times_seen.end(), [](int c) { return c == 1; }));

    // Merged in reverse order: the order of the folders does not matter.
    std::reverse(shards.begin(), shards.end());
    std::reverse(dirs.begin(), dirs.end());
    RunSummary merged = merge_runs(shards, dirs);
    const std::string out = sw.dir + "/n" + std::to_string(n) + "/merged";
    write_file_atomic(out + "/run.json", run_to_json(merged));
    write_tables(g, merged, out);
    CHECK(merged.ok());
    REQUIRE(table_files(out) == files);
    for (const auto &f : files) {
      INFO(f);
      CHECK(read_file(out + "/" + f) == read_file(sw.dir + "/whole/" + f));
    }
    CHECK(without_times(read_file(out + "/run.json")) == whole_json);
  }
}

TEST_CASE("more shards than jobs: the extra shards are empty and the merge is still whole", "[shard]") {
  Sweep sw;
  const Graph g = load(sw.graph());
  run(g, sw.dir + "/whole");
  const std::size_t n = Sweep::kJobs + 2;
  std::vector<RunSummary> shards;
  std::vector<std::string> dirs;
  for (std::size_t k = 0; k < n; ++k) {
    dirs.push_back(sw.dir + "/shard-" + std::to_string(k));
    const RunSummary s = run(g, dirs.back(), k, n);
    CHECK(s.jobs.size() == (k < Sweep::kJobs ? 1u : 0u));
    shards.push_back(read_run_json(dirs.back() + "/run.json"));
  }
  RunSummary merged = merge_runs(shards, dirs);
  write_tables(g, merged, sw.dir + "/merged");
  for (const auto &f : table_files(sw.dir + "/whole")) {
    INFO(f);
    CHECK(read_file(sw.dir + "/merged/" + f) == read_file(sw.dir + "/whole/" + f));
  }
}

TEST_CASE("merge refuses a missing shard, a duplicated shard, shards of another run and a corrupt run.json",
          "[shard]") {
  Sweep sw;
  const Graph g = load(sw.graph());
  std::vector<std::string> d;
  for (std::size_t k = 0; k < 3; ++k) {
    d.push_back(sw.dir + "/shard-" + std::to_string(k));
    run(g, d.back(), k, 3);
  }
  REQUIRE(merge_error({d[0], d[1], d[2]}).empty());

  SECTION("a missing shard") {
    CHECK(merge_error({d[0], d[2]}) == "merge: shard(s) 1 of 3 are missing");
    CHECK(merge_error({d[1]}) == "merge: shard(s) 0, 2 of 3 are missing");
  }
  SECTION("a duplicated shard") {
    CHECK(merge_error({d[0], d[1], d[1], d[2]}) == "merge: shard 1 is given twice (" + d[1] + ")");
    // A copy of shard 0 that claims to be shard 1: caught by its jobs.
    fs::create_directories(sw.dir + "/fake-1");
    write_file_atomic(sw.dir + "/fake-1/run.json",
                      std::regex_replace(read_file(d[0] + "/run.json"), std::regex("\"shard\": 0,"), "\"shard\": 1,"));
    CHECK_THAT(merge_error({d[0], sw.dir + "/fake-1", d[2]}),
               Contains("merge: job 0 (madgwick[beta=0.02] on rec0) is in two shards"));
  }
  SECTION("shards of another run: a different graph, or another shard count") {
    const Graph other = load(sw.graph("other.yaml", "[0.02, 0.05, 0.1, 0.3]"));
    run(other, sw.dir + "/other-1", 1, 3);
    CHECK(merge_error({d[0], sw.dir + "/other-1", d[2]}) ==
          "merge: " + sw.dir + "/other-1 is from another run (experiment 'shards', graph " + sw.dir +
              "/other.yaml) than " + d[0]);
    run(g, sw.dir + "/of2-1", 1, 2);
    CHECK(merge_error({d[0], sw.dir + "/of2-1", d[2]}) ==
          "merge: " + sw.dir + "/of2-1 is shard 1/2 but " + d[0] + " is one of 3 shards");
  }
  SECTION("a corrupt run.json") {
    const std::string text = read_file(d[1] + "/run.json");
    const std::string path = sw.dir + "/bad/run.json";
    fs::create_directories(sw.dir + "/bad");
    auto read_error = [&](const std::string &content) {
      write_file_atomic(path, content);
      try {
        read_run_json(path);
      } catch (const Error &e) {
        return std::string(e.what());
      }
      return std::string();
    };
    CHECK_THAT(read_error(text.substr(0, text.size() / 2)), Contains(path + ":") && Contains("not valid JSON"));
    CHECK_THAT(read_error("[1, 2, 3]\n"),
               Contains(path + ": not an attitude run file (format attitude-run/1 expected)"));
    CHECK_THAT(read_error(std::regex_replace(text, std::regex("\"jobs_total\": [0-9]+"), "\"jobs_total\": \"many\"")),
               Contains(path + ": malformed run file"));
    // Shard 1 of 3 holds jobs 1, 4, ..., all on the second of the three recordings.
    CHECK_THAT(read_error(std::regex_replace(text, std::regex("\"recording_index\": 1"), "\"recording_index\": 9",
                                             std::regex_constants::format_first_only)),
               Contains(path + ": job 1: unknown recording"));
    CHECK(read_error("") != "");
    CHECK_THAT(read_error(""), Contains(path));
  }
}

// The same contract through the program the Slurm scripts call: `attitude run --shard K/N -o DIR` and
// `attitude merge DIR... -o OUT` (exit 0, the unsharded tables), and exit 2 with the message otherwise.
TEST_CASE("the CLI: run --shard and merge give the unsharded tables, merge exits 2 with the reason", "[shard][cli]") {
  Sweep sw;
  const std::string graph = sw.graph();
  std::string err;
  run_whole_shards_merge(sw, graph, err);
  const std::set<std::string> files = table_files(sw.dir + "/whole");
  CHECK(files.size() == 15);
  CHECK(table_files(sw.dir + "/merged") == files);
  for (const auto &f : files) {
    INFO(f);
    CHECK(read_file(sw.dir + "/merged/" + f) == read_file(sw.dir + "/whole/" + f));
  }
  // Refusals: nothing is written.
  CHECK(test::run_cli("merge " + sw.dir + "/s0 " + sw.dir + "/s2 -o " + sw.dir + "/m2", nullptr, &err) == 2);
  CHECK_THAT(err, Contains("error: merge: shard(s) 1 of 3 are missing"));
  CHECK(test::run_cli(
            "merge " + sw.dir + "/s0 " + sw.dir + "/s1 " + sw.dir + "/s1 " + sw.dir + "/s2 -o " + sw.dir + "/m2",
            nullptr, &err) == 2);
  CHECK_THAT(err, Contains("error: merge: shard 1 is given twice (" + sw.dir + "/s1)"));
  CHECK(test::run_cli("merge " + sw.dir + "/s0 " + sw.dir + "/nowhere -o " + sw.dir + "/m2", nullptr, &err) == 2);
  CHECK_THAT(err, Contains("error: " + sw.dir + "/nowhere/run.json: cannot read"));
  CHECK_FALSE(fs::exists(sw.dir + "/m2"));
  CHECK(test::run_cli("run -q --shard 3/3 " + graph, nullptr, &err) == 2);
  CHECK_THAT(err, Contains("--shard 3/3: expected K/N with 0 <= K < N"));
}

// A cross-validated selection is computed from the jobs' scores alone, so the merged shards give its
// tables byte for byte, and run.json records the rule and its folds (three recordings: three folds).
TEST_CASE("the CLI: a cross-validated selection from merged shards equals the unsharded one",
          "[shard][cli][selection]") {
  Sweep sw;
  const std::string graph = sw.selection_graph();
  std::string err;
  run_whole_shards_merge(sw, graph, err);
  const std::set<std::string> files = table_files(sw.dir + "/whole");
  for (const char *f : {"scores-selection.csv", "scores-selection.md", "scores-selection.json", "scores-cv.csv",
                        "scores-cv.md", "scores-cv.json"})
    CHECK(files.count(f) == 1);
  CHECK(table_files(sw.dir + "/merged") == files);
  for (const auto &f : files) {
    INFO(f);
    CHECK(read_file(sw.dir + "/merged/" + f) == read_file(sw.dir + "/whole/" + f));
  }
  const std::string folds =
      "\"selections\": [\n    {\"by\": \"recording\", \"metric\": \"total_rmse\", \"offset_removed\": false, "
      "\"problem\": \"\", \"folds\": {\"rec0\": [\"rec0\"], \"rec1\": [\"rec1\"], \"rec2\": [\"rec2\"]}}";
  CHECK_THAT(read_file(sw.dir + "/whole/run.json"), Contains(folds));
  CHECK_THAT(read_file(sw.dir + "/merged/run.json"), Contains(folds));
  // Each fold's row: madgwick's set chosen on the two other recordings; the gyro's only set everywhere.
  const std::string cv = read_file(sw.dir + "/whole/scores-cv.csv");
  CHECK_THAT(cv, Contains("filter,sets,total out of fold,total in-sample,gap,recordings"));
  CHECK_THAT(cv, Contains("\nmadgwick,4,"));
  CHECK_THAT(cv, Contains("\ngyro,1,"));
}
