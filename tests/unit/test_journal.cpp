// The results journal (results.sqlite): jobs stored and read back exactly, queryable with SQL, resumed by
// identity (a changed recording, plugin parameter or graph entry runs again; nothing else does), a damaged
// journal set aside, shards merged, and SIGKILL at random moments followed by --resume giving the tables of
// an uninterrupted run byte for byte.
#include <fcntl.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <attitude/core/synthetic.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/runner/journal.hpp>
#include <attitude/runner/runner.hpp>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "support.hpp"

using namespace attitude;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

JobResult sample_job(std::size_t index, bool scored) {
  JobResult j;
  j.index = index;
  j.filter_index = 1;
  j.filter_label = "madgwick[beta=0.1]";
  j.param_labels = {{"beta", "0.1"}};
  j.param_set = 2;
  j.recording_index = 3;
  j.recording = "01_undisturbed";
  j.ok = true;
  j.seconds = 0.125;
  j.samples = 1000;
  if (scored) {
    j.scores.n = 900;
    j.scores.total_rmse = 1.0 / 3.0;  // not exactly representable in decimal: the round trip must be exact
    j.scores.heading_rmse = 2.5;
    j.scores.qad_mean = std::sqrt(2.0);
  }
  return j;
}

// One value of an SQL query on the journal file (text), "" if no row, "NULL" for NULL.
std::string query(const std::string &file, const std::string &sql) {
  sqlite3 *db = nullptr;
  REQUIRE(sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt *st = nullptr;
  REQUIRE(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK);
  std::string out;
  if (sqlite3_step(st) == SQLITE_ROW) {
    const unsigned char *t = sqlite3_column_text(st, 0);
    out = t ? reinterpret_cast<const char *>(t) : "NULL";
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}


// Two short recordings and a graph over them with two filters (one swept): 2 x (1 + 2) = 6 jobs.
struct Fixture {
  std::string dir = test::temp_dir("journal");
  Fixture() {
    write("a_walk", 0.1);
    write("b_turn", -0.2);
  }
  void write(const std::string &name, double rate) const {
    SyntheticSpec s;
    s.duration_s = 4;
    s.segments = {{4, Vec3(rate, 0.1, 0.05)}};
    test::write_broad_csv(synthesize(s), dir + "/" + name + ".csv");
  }
  std::string graph(const std::string &beta = "[0.05, 0.2]") const {
    const std::string p = dir + "/g.yaml";
    std::ofstream(p) << "experiment: journal\ninputs: [{type: broad, paths: [\"${GRAPH_DIR}/*.csv\"]}]\n"
                     << "filters:\n  - gyro\n  - {plugin: madgwick, params: {beta: " << beta << "}}\n"
                     << "sinks: [{type: metrics, metrics: [broad, qad_mean], out: table, print: false}]\n";
    return p;
  }
};

RunSummary run(const std::string &graph, const std::string &out, bool resume,
               std::vector<std::string> *notes = nullptr) {
  PluginRegistry reg;
  reg.scan({ATTITUDE_TEST_BUILD_PLUGIN_DIR});
  Graph g = parse_graph(graph);
  resolve_graph(g, reg);
  RunOptions opt;
  opt.output_dir = out;
  opt.resume = resume;
  opt.threads = 2;
  opt.log = [notes](RunMessage kind, const std::string &text) {
    if (notes && kind == RunMessage::note) notes->push_back(text);
  };
  return run_graph(g, opt);
}

std::size_t count_containing(const std::vector<std::string> &v, const std::string &s) {
  std::size_t n = 0;
  for (const auto &x : v) n += x.find(s) != std::string::npos;
  return n;
}

}  // namespace

TEST_CASE("journal: a job is stored and read back exactly, and its scores are queryable", "[journal]") {
  const std::string dir = test::temp_dir("journal-unit");
  JournalJob j;
  j.identity = std::string(64, 'a');
  j.identity_text = "attitude test\n";
  j.result = sample_job(7, true);
  j.files = {dir + "/estimates/01/madgwick.csv"};
  j.params = {{"beta", "0.1"}, {"zeta", "0"}};
  JournalJob unscored = j;
  unscored.identity = std::string(64, 'b');
  unscored.result = sample_job(8, false);
  {
    Journal journal(dir, false);
    JournalRun h;
    h.experiment = "unit";
    h.shards = 3;
    h.jobs_total = 42;
    journal.set_run(h);
    journal.commit(j);
    journal.commit(unscored);
    CHECK(journal.size() == 2);
  }
  const Journal reopened(dir, true);
  CHECK(reopened.size() == 2);
  CHECK(reopened.run().experiment == "unit");
  CHECK(reopened.run().shards == 3);
  CHECK(reopened.run().jobs_total == 42);
  const auto back = reopened.find(j.identity);
  REQUIRE(back);
  CHECK(job_to_json(back->result, back->files) == job_to_json(j.result, j.files));  // bit for bit
  CHECK(back->result.scores.total_rmse == 1.0 / 3.0);
  CHECK(back->params == j.params);
  CHECK(back->identity_text == j.identity_text);
  CHECK_FALSE(reopened.find(std::string(64, 'c')));
  const std::vector<JournalJob> all = reopened.jobs();
  REQUIRE(all.size() == 2);
  CHECK(all[0].result.index == 7);  // by job index
  CHECK(all[1].result.index == 8);
  // SQL sees the same numbers; nothing scored is NULL, not 0.
  const std::string file = dir + "/results.sqlite";
  CHECK(query(file, "SELECT value = 1.0 / 3.0 FROM job_scores WHERE job_index = 7 AND metric = 'total_rmse'") == "1");
  CHECK(query(file, "SELECT value FROM job_scores WHERE job_index = 8 AND metric = 'total_rmse'") == "NULL");
  CHECK(query(file, "SELECT value FROM params WHERE key = 'zeta'") == "0");
  CHECK(query(file, "SELECT value FROM meta WHERE key = 'schema'") == std::to_string(kJournalSchema));
  CHECK(query(file, "PRAGMA journal_mode") == "wal");
}

TEST_CASE("journal: a fresh run empties it, retain drops the others, a damaged file is set aside", "[journal]") {
  const std::string dir = test::temp_dir("journal-fresh");
  JournalJob j;
  j.identity = std::string(64, '1');
  j.result = sample_job(0, true);
  {
    Journal journal(dir, false);
    journal.commit(j);
    j.identity = std::string(64, '2');
    journal.commit(j);
    CHECK(journal.retain({std::string(64, '2')}) == 1);
    CHECK(journal.size() == 1);
    CHECK(journal.find(std::string(64, '2')));
  }
  CHECK(Journal(dir, false).size() == 0);
  // Not a database: refused for a resume (naming the file), set aside for a fresh run.
  fs::remove(dir + "/results.sqlite-wal");
  fs::remove(dir + "/results.sqlite-shm");
  std::ofstream(dir + "/results.sqlite", std::ios::trunc) << std::string(4096, 'x');
  CHECK_THROWS_WITH(Journal(dir, true), Contains(dir + "/results.sqlite: cannot resume from it"));
  CHECK(Journal(dir, false).size() == 0);
  CHECK(fs::exists(dir + "/results.sqlite.damaged-1"));
}

TEST_CASE("a resumed run reuses exactly the jobs whose identity is unchanged", "[journal][runner]") {
  Fixture fx;
  const std::string out = fx.dir + "/out";
  const RunSummary first = run(fx.graph(), out, false);
  REQUIRE(first.ok());
  REQUIRE(first.jobs.size() == 6);
  CHECK(Journal(out, true).size() == 6);
  const std::string table = read_file(out + "/table.csv");

  // Nothing changed: every job reused, the same table.
  std::vector<std::string> notes;
  RunSummary again = run(fx.graph(), out, true, &notes);
  CHECK(count_containing(notes, "resumed: 6 of 6 jobs reused") == 1);
  CHECK(read_file(out + "/table.csv") == table);
  for (std::size_t k = 0; k < 6; ++k) CHECK(again.jobs[k].seconds == first.jobs[k].seconds);  // not run again

  // One recording replaced under the same name: its 3 jobs run, the other 3 are reused.
  fx.write("b_turn", 0.3);
  notes.clear();
  again = run(fx.graph(), out, true, &notes);
  CHECK(count_containing(notes, "resumed: 3 of 6 jobs reused") == 1);
  const std::string changed = read_file(out + "/table.csv");
  CHECK(changed != table);
  // ... and equals a fresh run on the new files.
  REQUIRE(run(fx.graph(), fx.dir + "/fresh", false).ok());
  CHECK(read_file(fx.dir + "/fresh/table.csv") == changed);

  // One value of the sweep changed: the 2 jobs of that parameter set run, the other 4 are reused (the
  // parameter sets are keyed by their values, not by their place in the sweep).
  notes.clear();
  run(fx.graph("[0.05, 0.3]"), out, true, &notes);
  CHECK(count_containing(notes, "resumed: 4 of 6 jobs reused") == 1);
  // An uninterrupted run keeps only its own jobs.
  CHECK(Journal(out, true).size() == 6);
  // A run without --resume runs everything.
  notes.clear();
  run(fx.graph("[0.05, 0.3]"), out, false, &notes);
  CHECK(count_containing(notes, "resumed:") == 0);
}

TEST_CASE("attitude merge combines the shards' journals", "[journal][cli]") {
  Fixture fx;
  const std::string g = fx.graph();
  for (const char *k : {"0/2", "1/2"})
    REQUIRE(test::run_cli("run -q --shard " + std::string(k) + " -o " + fx.dir + "/s" + k[0] + " " + g) == 0);
  CHECK(Journal(fx.dir + "/s0", true).size() + Journal(fx.dir + "/s1", true).size() == 6);
  REQUIRE(test::run_cli("merge -o " + fx.dir + "/merged " + fx.dir + "/s0 " + fx.dir + "/s1") == 0);
  const Journal merged(fx.dir + "/merged", true);
  CHECK(merged.size() == 6);
  CHECK(merged.run().shards == 1);
  CHECK(merged.run().jobs_total == 6);
  std::vector<std::size_t> indices;
  for (const auto &j : merged.jobs()) indices.push_back(j.result.index);
  CHECK(indices == std::vector<std::size_t>{0, 1, 2, 3, 4, 5});
}

// SIGKILL at random moments of a sweep: each time, --resume finishes the run and its tables are those of an
// uninterrupted run, byte for byte, and the journal holds every job once.
TEST_CASE("a run killed at random moments resumes to byte-identical tables", "[journal][cli][signal]") {
  Fixture fx;
  const std::string graph = fx.dir + "/slow.yaml";
  std::ofstream(graph) << "experiment: slow\ninputs: [{type: broad, paths: [\"" << fx.dir << "/*.csv\"]}]\n"
                       << "plugin_paths: [\"" << test::test_plugin_dir() << "\"]\nthreads: 2\n"
                       << "filters: [{plugin: test.sdk-probe, name: probe, "
                       << "params: {gain: {from: 0, to: 1, step: 0.05}, sleep_us: 100}}]\n"
                       << "sinks: [{type: metrics, out: table, print: false}, {type: estimates}]\n";
  REQUIRE(test::run_cli("run -q -o " + fx.dir + "/whole " + graph) == 0);
  const std::string whole = read_file(fx.dir + "/whole/table.csv");
  // 21 x 2 = 42 jobs of 401 samples sleeping 100 us each (40 ms a job, ~0.9 s on two threads): killed
  // between 30 and 600 ms, before the end (no table yet), at a different moment each time.
  std::mt19937 rng(20261222);
  std::uniform_int_distribution<int> delay_ms(30, 600);
  for (int attempt = 0; attempt < 4; ++attempt) {
    const std::string out = fx.dir + "/killed" + std::to_string(attempt);
    const int ms = delay_ms(rng);
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::execl(ATTITUDE_CLI, ATTITUDE_CLI, "run", "-q", "-o", out.c_str(), graph.c_str(), static_cast<char *>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    INFO("attempt " << attempt << ": killed after " << ms << " ms");
    REQUIRE(WIFSIGNALED(status));
    CHECK_FALSE(fs::exists(out + "/table.csv"));  // killed before the end
    std::string text;
    CHECK(test::run_cli("run --resume -o " + out + " " + graph, &text) == 0);
    CHECK_THAT(text, Contains("of 42 jobs reused"));
    CHECK(read_file(out + "/table.csv") == whole);
    CHECK(Journal(out, true).size() == 42);
    for (const auto &e : fs::recursive_directory_iterator(out))
      CHECK(e.path().string().find(".tmp-") == std::string::npos);
  }
}
