// Outputs confined to the results folder (docs/robustness.md, "Outputs"): sink paths are checked, names from
// data become safe file names, files are written whole and durably, a killed run's temporaries and an
// earlier run's tables are removed, and one run at a time writes into a folder.
#include "support.hpp"

#include <attitude/core/synthetic.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/io/output_files.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/runner/runner.hpp>

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sys/wait.h>
#include <unistd.h>

using namespace attitude;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

const char *kMinimal = "experiment: t\ninputs: [{type: broad, paths: [a.csv]}]\nfilters: [madgwick]\n";

std::vector<std::string> sink_problems(const std::string &sink) {
  try {
    parse_graph_text(std::string(kMinimal) + "sinks:\n  - " + sink + "\n", "g.yaml", "/graphs");
  } catch (const GraphError &e) {
    return e.problems();
  }
  return {};
}

// A folder with two short synthetic BROAD recordings, one of them named "..".
std::string recordings(const std::string &name) {
  const std::string dir = test::temp_dir(name);
  SyntheticSpec spec;
  spec.duration_s = 2;
  spec.segments = {{2, Vec3(0.1, 0.2, 0.3)}};
  test::write_broad_csv(synthesize(spec), dir + "/a.csv");
  test::write_broad_csv(synthesize(spec), dir + "/...csv");  // its stem is ".."
  return dir;
}

Graph graph_of(const std::string &dir, const std::string &sinks) {
  Graph g = parse_graph_text("experiment: out\ninputs: [{type: broad, paths: [\"" + dir + "/a.csv\", \"" + dir +
                                 "/...csv\"]}]\n"
                                 "filters: [madgwick]\nsinks:\n" +
                                 sinks,
                             dir + "/g.yaml", dir);
  resolve_graph(g, test::plugins());
  return g;
}

}  // namespace

TEST_CASE("sink paths outside the results folder are graph errors naming the field", "[graph][outputs]") {
  auto one = [](const std::string &sink) {
    const auto p = sink_problems(sink);
    return p.size() == 1 ? p[0] : std::string("(") + std::to_string(p.size()) + " problems)";
  };
  CHECK_THAT(
      one("{type: metrics, out: /etc/passwd}"),
      Contains("g.yaml:5:") && Contains("sinks[0].out: '/etc/passwd': expected a path relative to the results folder"));
  CHECK_THAT(one("{type: metrics, out: ../../t}"), Contains("sinks[0].out: '../../t': leaves the results folder"));
  CHECK_THAT(one("{type: recording-stats, out: a/../../t}"),
             Contains("sinks[0].out: 'a/../../t': leaves the results folder"));
  CHECK_THAT(one("{type: estimates, dir: /tmp/x}"), Contains("sinks[0].dir: '/tmp/x': expected a path relative"));
  CHECK_THAT(one("{type: series, dir: ..}"), Contains("sinks[0].dir: '..': leaves the results folder"));
  CHECK_THAT(one("{type: series, dir: a/..}"), Contains("sinks[0].dir: 'a/..': names the results folder itself"));
  CHECK_THAT(one("{type: estimates, dir: \"\"}"), Contains("sinks[0].dir: empty"));
  CHECK_THAT(one("{type: report, out: ../../home/x.html}"),
             Contains("sinks[0].out: '../../home/x.html': leaves the results folder"));
  CHECK_THAT(one("{type: report, out: \"r\\x01.html\"}"), Contains("sinks[0].out:") && Contains("control characters"));
  // Inside the folder after normalisation: accepted.
  CHECK(sink_problems("{type: metrics, out: tables/t.csv}").empty());
  CHECK(sink_problems("{type: metrics, out: a/../t}").empty());
  CHECK(sink_problems("{type: metrics, out: \"\"}").empty());  // printed only
  CHECK(sink_problems("{type: estimates, dir: est/./x}").empty());
  CHECK(sink_problems("{type: report, out: reports/r.html}").empty());
}

TEST_CASE("an experiment name is a folder name, not . or ..", "[graph][outputs]") {
  for (const char *name : {"..", ".", ".hidden"}) {
    try {
      parse_graph_text(std::string("experiment: \"") + name + "\"\n" + (kMinimal + 14), "g.yaml", "/graphs");
      FAIL(name);
    } catch (const GraphError &e) {
      CHECK_THAT(e.what(), Contains("experiment: '" + std::string(name) +
                                    "': use letters, digits, '-', '_' and '.' (not first)"));
    }
  }
  CHECK(parse_graph_text(std::string("experiment: a.b-c_1\n") + (kMinimal + 14), "g.yaml", "/graphs").experiment ==
        "a.b-c_1");
}

TEST_CASE("names from data become safe file names", "[outputs]") {
  CHECK(safe_file_name("..") == "_.");
  CHECK(safe_file_name(".") == "_");
  CHECK(safe_file_name("") == "_");
  CHECK(safe_file_name(".hidden") == "_hidden");
  CHECK(safe_file_name("a/b\\c") == "a_b_c");
  CHECK(safe_file_name("../../etc/passwd") == "_._.._etc_passwd");  // one name: the separators are gone
  CHECK(safe_file_name(std::string("a\x01\n\x7f"
                                   "b")) == "a___b");
  CHECK(safe_file_name("caf\xc3\xa9") == "caf__");
  CHECK(safe_file_name("madgwick[beta=0.1,zeta=0]") == "madgwick_beta=0.1,zeta=0_");  // as before
  // Long names are cut to 200 bytes; two that share their first 183 stay distinct.
  const std::string a = safe_file_name(std::string(300, 'x') + "1"), b = safe_file_name(std::string(300, 'x') + "2");
  CHECK(a.size() == 200);
  CHECK(b.size() == 200);
  CHECK(a != b);
  CHECK(a.substr(0, 184) == std::string(183, 'x') + "~");
  CHECK(safe_file_name(std::string(200, 'y')) == std::string(200, 'y'));
}

TEST_CASE("write_file_atomic leaves the file whole and no temporary", "[outputs]") {
  const std::string dir = test::temp_dir("atomic");
  write_file_atomic(dir + "/sub/f.txt", "one");
  write_file_atomic(dir + "/sub/f.txt", "two, longer");
  CHECK(read_file(dir + "/sub/f.txt") == "two, longer");
  std::size_t entries = 0;
  for (const auto &e : fs::directory_iterator(dir + "/sub")) entries += e.path().filename() == "f.txt" ? 1 : 100;
  CHECK(entries == 1);
  // A folder where the file cannot be: an error naming the path, nothing left.
  std::ofstream(dir + "/plain") << "x";
  CHECK_THROWS_WITH(write_file_atomic(dir + "/plain/f.txt", "x"), Contains(dir + "/plain/f.txt: cannot create folder"));
}

TEST_CASE("the temporaries of a killed run are recognised and removed, and nothing else", "[outputs]") {
  CHECK(is_atomic_temporary("scores.csv.tmp-1234-0"));
  CHECK(is_atomic_temporary("a.tmp-1-22"));
  CHECK_FALSE(is_atomic_temporary(".tmp-1-2"));
  CHECK_FALSE(is_atomic_temporary("a.tmp-1"));
  CHECK_FALSE(is_atomic_temporary("a.tmp-1-"));
  CHECK_FALSE(is_atomic_temporary("a.tmp--1"));
  CHECK_FALSE(is_atomic_temporary("a.tmp-1-2-3"));
  CHECK_FALSE(is_atomic_temporary("a.tmp-1x-2"));
  CHECK_FALSE(is_atomic_temporary("notes.tmp"));
  const std::string dir = test::temp_dir("stale-tmp");
  for (const char *f :
       {"/t.csv.tmp-99999-0", "/estimates/r/m.csv.tmp-4-7", "/t.csv", "/keep.tmp-x", "/shard/x.tmp-1-1"}) {
    fs::create_directories(fs::path(dir + f).parent_path());
    std::ofstream(dir + f) << "x";
  }
  std::ofstream(dir + "/shard/.attitude.lock");  // another run's folder
  CHECK(remove_stale_temporaries(dir) == 2);
  CHECK_FALSE(fs::exists(dir + "/t.csv.tmp-99999-0"));
  CHECK_FALSE(fs::exists(dir + "/estimates/r/m.csv.tmp-4-7"));
  CHECK(fs::exists(dir + "/t.csv"));
  CHECK(fs::exists(dir + "/keep.tmp-x"));
  CHECK(fs::exists(dir + "/shard/x.tmp-1-1"));
}

TEST_CASE("a results folder is locked: a second process is refused with a clear message", "[outputs]") {
  const std::string dir = test::temp_dir("lock") + "/out";
  auto child_tries = [&](std::string *message) {
    int fds[2];
    REQUIRE(::pipe(fds) == 0);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(fds[0]);
      int rc = 0;
      std::string m;
      try {
        OutputLock l(dir);
      } catch (const OutputBusy &e) {
        m = e.what();
        rc = 3;
      } catch (...) {
        rc = 4;
      }
      (void)!::write(fds[1], m.data(), m.size());
      ::_exit(rc);
    }
    ::close(fds[1]);
    char buf[512];
    ssize_t n;
    while ((n = ::read(fds[0], buf, sizeof buf)) > 0) message->append(buf, static_cast<std::size_t>(n));
    ::close(fds[0]);
    int st = 0;
    ::waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  };
  std::string m;
  {
    const OutputLock held(dir);
    CHECK(child_tries(&m) == 3);
    CHECK_THAT(m, Contains(dir + ": another run is writing into this results folder (process " +
                           std::to_string(::getpid()) + ", started ") &&
                      Contains("); wait for it to finish, or give this run another folder with -o"));
  }
  CHECK_FALSE(fs::exists(dir + "/.attitude.lock"));  // removed with the lock: the folder is as the run left it
  m.clear();
  CHECK(child_tries(&m) == 0);  // released with its holder
  // A killed run leaves the file, unlocked: the next run takes it.
  std::ofstream(dir + "/.attitude.lock") << "started long ago\n";
  { const OutputLock again(dir); }
  CHECK_FALSE(fs::exists(dir + "/.attitude.lock"));
}

TEST_CASE("the CLI refuses to run into a folder another run holds (exit 2)", "[outputs][cli]") {
  const std::string dir = recordings("lock-cli");
  std::ofstream(dir + "/g.yaml") << "experiment: l\ninputs: [{type: broad, paths: [\"${GRAPH_DIR}/a.csv\"]}]\n"
                                 << "filters: [madgwick]\nsinks: [{type: metrics, out: t}]\n";
  const OutputLock held(dir + "/out");
  const std::string cmd =
      std::string(ATTITUDE_CLI) + " run " + dir + "/g.yaml -q -o " + dir + "/out > /dev/null 2> " + dir + "/err";
  const int rc = std::system(cmd.c_str());
  CHECK((WIFEXITED(rc) ? WEXITSTATUS(rc) : -1) == 2);
  CHECK_THAT(read_file(dir + "/err"),
             Contains("error: " + dir + "/out: another run is writing into this results folder"));
  CHECK_FALSE(fs::exists(dir + "/out/run.json"));
}

TEST_CASE("a run removes a killed run's temporaries and an earlier run's tables first", "[outputs][runner]") {
  const std::string dir = recordings("stale-run");
  const Graph g = graph_of(dir, "  - {type: metrics, out: scores, print: false}\n  - {type: report}\n");
  RunOptions opt;
  opt.output_dir = dir + "/out";
  fs::create_directories(opt.output_dir + "/estimates/x");
  for (const char *f : {"/scores.csv", "/scores.md", "/scores.json", "/scores-sweep.csv", "/report.html",
                        "/scores.csv.tmp-12345-0", "/estimates/x/m.csv.tmp-12345-1", "/mine.txt"})
    std::ofstream(opt.output_dir + f) << "old";
  std::vector<std::string> notes;
  opt.log = [&](RunMessage k, const std::string &t) {
    if (k == RunMessage::note) notes.push_back(t);
  };
  // Interrupted before the first job: run.json only, and no table of the earlier run beside it.
  const std::atomic<bool> stop{true};
  opt.interrupt = &stop;
  const RunSummary sum = run_graph(g, opt);
  CHECK(sum.interrupted);
  CHECK(fs::exists(opt.output_dir + "/run.json"));
  for (const char *f : {"/scores.csv", "/scores.md", "/scores.json", "/scores-sweep.csv", "/report.html",
                        "/scores.csv.tmp-12345-0", "/estimates/x/m.csv.tmp-12345-1"})
    CHECK_FALSE(fs::exists(opt.output_dir + f));
  CHECK(read_file(opt.output_dir + "/mine.txt") == "old");  // not the run's: kept
  CHECK(std::find(notes.begin(), notes.end(),
                  "removed 2 temporary file(s) a killed run left under " + opt.output_dir) != notes.end());
}

TEST_CASE("a recording named .. writes its estimates inside the sink's folder", "[outputs][runner]") {
  const std::string dir = recordings("dotdot");
  const Graph g = graph_of(dir, "  - {type: estimates}\n");
  RunOptions opt;
  opt.output_dir = dir + "/out";
  const RunSummary sum = run_graph(g, opt);
  REQUIRE(sum.ok());
  std::set<std::string> files;
  for (const auto &f : sum.files) files.insert(fs::relative(f, opt.output_dir).string());
  CHECK(files == std::set<std::string>{"estimates/_./madgwick.csv", "estimates/a/madgwick.csv", "results.sqlite",
                                      "run.json"});
}
