// Plugins scanned apart (tests/plugins/scan/): a plugin file that crashes, hangs, exits or lies while it is
// scanned is listed as broken with its file and the reason, and every command goes on; the scan runs in child
// processes, its results are cached by file, size and modification time; with --isolate no plugin code runs in
// the parent; in process only the plugins a graph uses are loaded. And the guards of a run: exit() during a
// call, a time limit that kills what a plugin started, gated filters under the same limit and guards.
#include <sys/wait.h>

#include <attitude/core/error.hpp>
#include <attitude/core/synthetic.hpp>
#include <attitude/hosting/plugin_description.hpp>
#include <attitude/io/text_reader.hpp>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "support.hpp"

using namespace attitude;
using Catch::Matchers::Contains;

namespace {

namespace fs = std::filesystem;

const std::string kScanDir = ATTITUDE_TEST_SCAN_PLUGIN_DIR;

// Sets an environment variable for the scope of a test.
class Env {
 public:
  Env(const char *name, const std::string &value) : name_(name) {
    if (const char *old = std::getenv(name)) old_ = old, had_ = true;
    ::setenv(name, value.c_str(), 1);
  }
  ~Env() {
    if (had_)
      ::setenv(name_, old_.c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char *name_;
  std::string old_;
  bool had_ = false;
};

// "<pid> <parent pid>" per process that loaded records_load.so.
std::vector<std::pair<long, long>> loads(const std::string &log) {
  std::vector<std::pair<long, long>> out;
  std::ifstream f(log);
  long pid = 0, ppid = 0;
  while (f >> pid >> ppid) out.emplace_back(pid, ppid);
  return out;
}

// No process that loaded the plugin is the parent of another that did: the parent (which forks the scanners
// and the jobs) never loaded it.
bool parent_never_loaded(const std::vector<std::pair<long, long>> &l) {
  std::set<long> pids, parents;
  for (const auto &[pid, ppid] : l) {
    pids.insert(pid);
    parents.insert(ppid);
  }
  for (long p : pids)
    if (parents.count(p)) return false;
  return true;
}

struct Cli {
  int status = -1;
  std::string out, err;
};

// Runs the program with `env` ("NAME=value ..." prefix) in the shell.
Cli cli(const std::string &env, const std::string &args) {
  static const std::string dir = test::temp_dir("scan-cli");
  const std::string cmd = env + " " + std::string(ATTITUDE_CLI) + " " + args + " > " + dir + "/out 2> " + dir + "/err";
  const int rc = std::system(cmd.c_str());
  Cli c;
  c.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  c.out = read_file(dir + "/out");
  c.err = read_file(dir + "/err");
  return c;
}

// A folder with two synthetic recordings (10 s at 100 Hz) and graph.yaml running `filters` on them, with the
// scan plugins and the test plugins on the search path. Returns the graph's path.
std::string graph(const std::string &name, const std::string &filters) {
  const std::string dir = test::temp_dir(name);
  SyntheticSpec spec;
  spec.duration_s = 10;
  test::write_broad_csv(synthesize(spec), dir + "/a.csv");
  spec.seed = 2;
  test::write_broad_csv(synthesize(spec), dir + "/b.csv");
  std::ofstream(dir + "/graph.yaml") << "experiment: scan\ninputs: [{type: broad, paths: [\"" << dir
                                     << "/*.csv\"]}]\nplugin_paths: [\"" << kScanDir << "\", \""
                                     << test::test_plugin_dir() << "\"]\nfilters:\n"
                                     << filters << "sinks: [{type: metrics, out: table, print: false}]\n";
  return dir + "/graph.yaml";
}

std::string env_for(const std::string &name) {
  const std::string dir = test::temp_dir(name);
  return "ATTITUDE_CACHE=" + dir + "/cache ATTITUDE_TEST_LOAD_LOG=" + dir + "/loads ATTITUDE_PLUGIN_SCAN_TIMEOUT=1";
}

}  // namespace

TEST_CASE("hostile plugin files are listed as broken with the file and the reason; the others load", "[scan]") {
  const std::string dir = test::temp_dir("scan-registry");
  const Env cache("ATTITUDE_CACHE", dir + "/cache"), log("ATTITUDE_TEST_LOAD_LOG", dir + "/loads"),
      timeout("ATTITUDE_PLUGIN_SCAN_TIMEOUT", "1");
  PluginRegistry reg;
  reg.scan({kScanDir, ATTITUDE_TEST_BUILD_PLUGIN_DIR});
  std::map<std::string, std::string> why;
  for (const auto &p : reg.problems()) why[fs::path(p.path).filename().string()] = p.message;
  REQUIRE(why.size() == 5);
  for (const auto &[file, message] : why) {
    INFO(message);
    CHECK_THAT(message, Contains(kScanDir + "/" + file));
  }
  CHECK_THAT(why["scan_hangs.so"],
             Contains("broken: exceeded the time limit of 1") && Contains("while it was scanned"));
  CHECK_THAT(why["scan_exits.so"], Contains("broken: a plugin called exit() during a call into it"));
  CHECK_THAT(why["ctor_aborts.so"], Contains("broken: crashed with signal 6 (SIGABRT)"));
  CHECK_THAT(why["garbage_tables.so"], Contains("broken: crashed with signal"));
  // One parameter behind a count of 1000: the scan reads past the array and finds garbage or faults.
  CHECK((why["lying_count.so"].find("parameter #1") != std::string::npos ||
         why["lying_count.so"].find("crashed with signal") != std::string::npos));
  for (const char *id : {"test.thread-aborts", "test.records-load", "madgwick", "gyro"}) {
    INFO(id);
    CHECK(reg.find(id) != nullptr);
  }
  // Scanned in a child process (this one never loaded it), once: the second scan reads the cache, a changed
  // file is scanned again.
  CHECK(loads(dir + "/loads").size() == 1);
  CHECK(loads(dir + "/loads")[0].first != ::getpid());
  PluginRegistry again;
  again.scan({kScanDir, ATTITUDE_TEST_BUILD_PLUGIN_DIR});
  CHECK(again.problems().size() == 5);
  CHECK(again.find("test.records-load") != nullptr);
  CHECK(loads(dir + "/loads").size() == 1);
  const fs::path copy = fs::path(dir) / "plugins" / "records_load.so";
  fs::create_directories(copy.parent_path());
  fs::copy_file(kScanDir + "/records_load.so", copy);
  PluginRegistry moved;
  moved.scan({copy.parent_path().string()});
  CHECK(loads(dir + "/loads").size() == 2);
  fs::last_write_time(copy, fs::last_write_time(copy) + std::chrono::seconds(5));
  PluginRegistry touched;
  touched.scan({copy.parent_path().string()});
  CHECK(loads(dir + "/loads").size() == 3);
  REQUIRE(touched.find("test.records-load") != nullptr);
  // The description is the host's copy: its descriptor is what the plugin declared.
  const att_filter_desc &d = *touched.find("test.records-load")->desc;
  CHECK(d.param_count == 2);
  CHECK(std::string(d.params[0].key) == "gain");
  CHECK(d.params[0].default_value[0] == 0.02);
  CHECK(std::string(d.params[1].key) == "order");
  CHECK(d.params[1].type == ATT_PARAM_I64);
}

TEST_CASE("the scan's description survives a round trip through its byte form, and damaged bytes are refused",
          "[scan]") {
  const att_filter_desc &madgwick = *test::filter("madgwick").desc;
  const std::string bytes = serialise_descriptors(1, {&madgwick});
  DescriptorCopies copies;
  CHECK(deserialise_descriptors(bytes, copies) == 1);
  REQUIRE(copies.all().size() == 1);
  const att_filter_desc &c = *copies.all()[0];
  CHECK(validate_filter_desc(&c).empty());
  CHECK(std::string(c.id) == madgwick.id);
  REQUIRE(c.param_count == madgwick.param_count);
  for (uint32_t i = 0; i < c.param_count; ++i) {
    CHECK(std::string(c.params[i].key) == madgwick.params[i].key);
    CHECK(c.params[i].min_value == madgwick.params[i].min_value);
    CHECK(c.params[i].max_value == madgwick.params[i].max_value);
    CHECK(c.params[i].default_value[0] == madgwick.params[i].default_value[0]);
    CHECK((c.params[i].enum_labels == nullptr) == (madgwick.params[i].enum_labels == nullptr));
  }
  CHECK(serialise_descriptors(1, copies.all()) == bytes);
  for (std::size_t cut : {std::size_t{0}, std::size_t{3}, bytes.size() / 2, bytes.size() - 1}) {
    DescriptorCopies none;
    CHECK_THROWS_AS(deserialise_descriptors(bytes.substr(0, cut), none), Error);
  }
  DescriptorCopies extra;
  CHECK_THROWS_WITH(deserialise_descriptors(bytes + "x", extra), Contains("bytes after the last filter"));
}

TEST_CASE("broken plugins no graph uses stop no command, in process or isolated", "[scan][cli]") {
  const std::string env = env_for("scan-commands");
  const std::string g = graph("scan-commands-graph", "  - gyro\n");
  for (const char *mode : {"", "--isolate "}) {
    INFO(mode);
    const Cli run = cli(env, std::string("run -q ") + mode + "-o " + fs::path(g).parent_path().string() + "/out " + g);
    CHECK(run.status == 0);
    CHECK(run.err.empty());
  }
  const Cli list = cli(env, "plugins -p " + kScanDir);
  CHECK(list.status == 0);
  CHECK_THAT(list.out, Contains("test.records-load") && Contains("madgwick") && Contains("5 plugin file problem(s):"));
  for (const char *file : {"lying_count.so", "garbage_tables.so", "scan_hangs.so", "scan_exits.so", "ctor_aborts.so"}) {
    INFO(file);
    CHECK_THAT(list.out, Contains(kScanDir + "/" + file + ": "));
  }
  const Cli describe = cli(env, "describe test.records-load -p " + kScanDir);
  CHECK(describe.status == 0);
  CHECK_THAT(describe.out, Contains("gain") && Contains("order") && Contains("records_load.so"));
}

TEST_CASE("with --isolate no plugin code runs in the parent; in process only the plugins used are loaded",
          "[scan][cli]") {
  const std::string env = env_for("scan-parent");
  const std::string log = test::temp_dir("scan-parent") + "/loads";
  const std::string g = graph("scan-parent-graph", "  - gyro\n  - test.records-load\n");
  const std::string out = fs::path(g).parent_path().string();
  const Cli isolated = cli(env, "run -q --isolate -o " + out + "/isolated " + g);
  CHECK(isolated.status == 0);
  const auto l = loads(log);
  CHECK(l.size() == 3);  // its scan, its two jobs
  CHECK(parent_never_loaded(l));
  // In process, a graph that does not use it does not load it (its scan is cached).
  const Cli unused = cli(env, "run -q -o " + out + "/unused " + graph("scan-parent-unused", "  - gyro\n"));
  CHECK(unused.status == 0);
  CHECK(loads(log).size() == 3);
  // A graph that uses it loads it once, in the process that runs the jobs.
  const Cli used = cli(env, "run -q -o " + out + "/used " + g);
  CHECK(used.status == 0);
  CHECK(loads(log).size() == 4);
}

TEST_CASE("a plugin whose negotiate starts a thread that aborts later fails only its own jobs with --isolate",
          "[scan][cli]") {
  const std::string env = env_for("scan-thread");
  const std::string g = graph("scan-thread-graph", "  - gyro\n  - test.thread-aborts\n");
  const Cli run = cli(env, "run --isolate -o " + fs::path(g).parent_path().string() + "/out " + g);
  CHECK(run.status == 1);
  CHECK_THAT(run.err, Contains("filter 'test.thread-aborts' on 'a'") &&
                          Contains("filter 'test.thread-aborts' on 'b'") &&
                          Contains("crashed with signal 6 (SIGABRT)"));
  CHECK_THAT(run.err, !Contains("filter 'gyro'"));
  CHECK(fs::exists(fs::path(g).parent_path() / "out" / "run.json"));
}

TEST_CASE("a plugin calling exit() during a call fails the run with a message, in process and isolated",
          "[scan][cli]") {
  const std::string env = env_for("scan-exit");
  const std::string g = graph("scan-exit-graph", "  - gyro\n  - test.hostile-exit\n");
  const std::string out = fs::path(g).parent_path().string();
  const Cli in_process = cli(env, "run -j1 -o " + out + "/in " + g);
  CHECK(in_process.status == 1);
  CHECK_THAT(in_process.err, Contains("error: test.hostile-exit: the plugin called exit() during update_batch"));
  CHECK_FALSE(fs::exists(out + "/in/run.json"));
  const Cli isolated = cli(env, "run --isolate -o " + out + "/iso " + g);
  CHECK(isolated.status == 1);
  CHECK_THAT(isolated.err,
             Contains("filter 'test.hostile-exit' on 'a'") && Contains("a plugin called exit() during a call into it"));
  CHECK_THAT(isolated.err, !Contains("filter 'gyro'"));
  CHECK(fs::exists(out + "/iso/run.json"));
}

TEST_CASE("a job's time limit and its end kill what the plugin started (its process group)", "[scan][cli]") {
  const std::string env = env_for("scan-fork");
  const std::string g = graph("scan-fork-graph", "  - gyro\n  - test.hostile-fork\n");
  const auto t0 = std::chrono::steady_clock::now();
  const Cli run = cli(env, "run -q --isolate --job-timeout 30 -o " + fs::path(g).parent_path().string() + "/out " + g);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Each job forks `sleep 40`, which holds the job's pipe: the jobs finished, and the run did not wait for the
  // sleeps (nor report them as killed).
  CHECK(run.status == 0);
  CHECK_THAT(run.err, !Contains("time limit"));
  CHECK(seconds < 25.0);
}

TEST_CASE("gated filters go through the time limit and the guards of any filter", "[scan][cli]") {
  const std::string env = env_for("scan-gate");
  const std::string gate = ", gate: {replay: false}}\n";
  const std::string g = graph("scan-gate-graph", "  - gyro\n  - {plugin: test.hostile-slow" + gate +
                                                     "  - {plugin: test.hostile-overflow" + gate +
                                                     "  - {plugin: test.hostile-throw" + gate);
  const Cli run = cli(env, "run --job-timeout 1 -o " + fs::path(g).parent_path().string() + "/out " + g);
  CHECK(run.status == 1);
  for (const char *rec : {"a", "b"}) {
    INFO(rec);
    CHECK_THAT(run.err,
               Contains("filter 'test.hostile-slow' on '" + std::string(rec) + "': test.hostile-slow: sample 1") &&
                   Contains("exceeded the time limit of 1"));
    CHECK_THAT(run.err,
               Contains("filter 'test.hostile-overflow' on '" + std::string(rec) +
                        "': test.hostile-overflow: sample 100 (t = 1.000000 s): wrote past the end of its output"));
  }
  // An exception across the C interface: caught where the unwinder reaches the host.
  CHECK_THAT(run.err, Contains("test.hostile-throw: sample 100 (t = 1.000000 s): a C++ exception crossed"));
  CHECK_THAT(run.err, !Contains("filter 'gyro'"));
}

TEST_CASE("a plugin writing into its const samples is caught, in process and isolated", "[scan][cli]") {
  const std::string env = env_for("scan-write");
  const std::string g = graph("scan-write-graph", "  - test.hostile-write\n  - gyro\n");
  const std::string out = fs::path(g).parent_path().string();
  const Cli in_process = cli(env, "run -j1 -o " + out + "/in " + g);
  CHECK(in_process.status == 1);
  CHECK_THAT(in_process.err, Contains("error: test.hostile-write: wrote into its input samples, which are read-only"));
  CHECK_FALSE(fs::exists(out + "/in/run.json"));
  const Cli isolated = cli(env, "run --isolate -o " + out + "/iso " + g);
  CHECK(isolated.status == 1);
  CHECK_THAT(isolated.err, Contains("filter 'test.hostile-write' on 'a'") &&
                               Contains("the plugin wrote into its input samples, which are read-only while it runs"));
  CHECK_THAT(isolated.err, !Contains("filter 'gyro'"));
}
