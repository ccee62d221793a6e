// What run.json records about what ran (every parameter as applied, the plugin, the versions, the graph), the
// output folder checked before any job, and plugin_paths relative to the graph file.
#include <sys/wait.h>
#include <unistd.h>

#include <attitude/core/sha256.hpp>
#include <attitude/experiment/builtin_kinds.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/provenance.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/io/output_files.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/report/report.hpp>
#include <attitude/runner/output_dir.hpp>
#include <attitude/runner/runner.hpp>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include "support.hpp"

using namespace attitude;
namespace fs = std::filesystem;

namespace {

const std::string kTrial = test::source_dir() + "/datasets/broad/01_undisturbed_slow_rotation_A.mat";


const std::string &value_of(const std::vector<std::pair<std::string, std::string>> &set, const std::string &key) {
  for (const auto &kv : set)
    if (kv.first == key) return kv.second;
  FAIL("no parameter " << key);
  static const std::string none;
  return none;
}

}  // namespace

TEST_CASE("param_value_text reads back to the same value", "[provenance]") {
  att_param_desc d{};
  d.type = ATT_PARAM_F64;
  d.count = 1;
  for (double v : {0.1, 0.12, 10.0, 1e-7, 3e20, -2.5, 0.0, 1.0 / 3.0, 286.0}) {
    const std::string s = param_value_text(d, {v});
    CHECK(std::strtod(s.c_str(), nullptr) == v);
  }
  CHECK(param_value_text(d, {10.0}) == "10");
  CHECK(param_value_text(d, {0.003}) == "0.003");
  d.count = 3;
  CHECK(param_value_text(d, {1, 0.5, -2}) == "[1, 0.5, -2]");
  d.count = 1;
  d.type = ATT_PARAM_BOOL;
  CHECK(param_value_text(d, {1}) == "true");
  d.type = ATT_PARAM_ENUM;
  const char *labels[] = {"full", "half", nullptr};
  d.enum_labels = labels;
  CHECK(param_value_text(d, {1}) == "half");
}

TEST_CASE("run.json records every parameter as applied, the plugin and the versions, and reads them back",
          "[provenance]") {
  const RunSummary s = test::run_graph_text(
      "prov", "experiment: prov\ninputs: [{type: broad, paths: [\"" + kTrial +
                  "\"]}]\nfilters:\n  - {plugin: madgwick, params: {beta: [0.05, 0.1], zeta: 0}}\n  - gyro\n"
                  "sinks: [{type: metrics, metrics: [total_rmse], print: false}]\n");
  REQUIRE(s.ok());
  CHECK(s.attitude_version == std::string(attitude_version()));
  CHECK(fs::path(s.graph_path).is_absolute());
  CHECK(s.graph_text.find("experiment: prov") != std::string::npos);
  REQUIRE(s.filters.size() == 2);
  const FilterProvenance &mw = s.filters[0];
  const FilterEntry &entry = test::filter("madgwick");
  CHECK(mw.plugin == "madgwick");
  CHECK(mw.version == entry.desc->version);
  CHECK(fs::path(mw.file).is_absolute());
  CHECK(fs::equivalent(mw.file, entry.library->path));
  CHECK(mw.frame == "enu");
  CHECK_FALSE(mw.gated);
  // Two sets (by the jobs' param_set), each with every writable parameter of the descriptor, in its order.
  REQUIRE(mw.param_sets.size() == 2);
  std::size_t writable = 0;
  for (uint32_t k = 0; k < entry.desc->param_count; ++k)
    writable += (entry.desc->params[k].flags & ATT_PF_READONLY) ? 0 : 1;
  for (const auto &set : mw.param_sets) CHECK(set.size() == writable);
  CHECK(value_of(mw.param_sets[0], "beta") == "0.05");
  CHECK(value_of(mw.param_sets[1], "beta") == "0.1");
  CHECK(value_of(mw.param_sets[0], "zeta") == "0");
  // A parameter the graph does not name is recorded with its default.
  for (uint32_t k = 0; k < entry.desc->param_count; ++k) {
    const att_param_desc &p = entry.desc->params[k];
    if (std::string(p.key) == "beta" || std::string(p.key) == "zeta" || (p.flags & ATT_PF_READONLY)) continue;
    CHECK(value_of(mw.param_sets[0], p.key) ==
          param_value_text(p, std::vector<double>(p.default_value, p.default_value + p.count)));
  }
  for (const auto &j : s.jobs)
    if (j.filter_index == 0) CHECK(value_of(mw.param_sets[j.param_set], "beta") == j.param_labels.at(0).second);
  // Written and read back whole.
  const std::string path =
      (fs::temp_directory_path() / ("attitude-test-" + std::to_string(::getpid()) + "-prov") / "out" / "run.json")
          .string();
  const RunSummary back = read_run_json(path);
  CHECK(back.attitude_version == s.attitude_version);
  CHECK(back.graph_text == s.graph_text);
  REQUIRE(back.filters.size() == 2);
  CHECK(back.filters[0].param_sets == mw.param_sets);
  CHECK(back.filters[1].plugin == "gyro");
  CHECK(run_to_json(back) == run_to_json(s));
}

TEST_CASE("run.json records SHA-256 of the graph and the plugin files, the git revision and the input files",
          "[provenance]") {
  const RunSummary s = test::run_graph_text(
      "prov-sha", "experiment: prov-sha\ninputs: [{type: broad, paths: [\"" + kTrial +
                      "\"]}]\nfilters: [madgwick]\nsinks: [{type: metrics, metrics: [total_rmse], print: false}]\n");
  REQUIRE(s.ok());
  // The graph's hash is SHA-256 of its text (64 hex digits), no longer FNV-1a.
  CHECK(s.graph_hash == sha256_hex(s.graph_text));
  CHECK(s.graph_hash.size() == 64);
  CHECK_FALSE(is_legacy_graph_hash(s.graph_hash));
  CHECK(is_legacy_graph_hash("15891a1156cc4ca1"));
  // The plugin file's SHA-256, as its bytes on disk.
  REQUIRE(s.filters.size() == 1);
  CHECK(s.filters[0].sha256 == sha256_file(test::filter("madgwick").library->path));
  // The revision as built (`git describe`; "" outside a git checkout, and then not written).
  CHECK(s.attitude_revision == std::string(attitude_revision()));
  const std::string dir =
      fs::temp_directory_path() / ("attitude-test-" + std::to_string(::getpid()) + "-prov-sha") / "out";
  const std::string text = read_file(dir + "/run.json");
  CHECK((text.find("\"attitude_revision\"") != std::string::npos) == !s.attitude_revision.empty());
  // The recording's file, absolute, with its size.
  REQUIRE(s.recordings.size() == 1);
  REQUIRE(s.recordings[0].files.size() == 1);
  CHECK(s.recordings[0].files[0].path == absolute_path(kTrial));
  CHECK(s.recordings[0].files[0].bytes == fs::file_size(kTrial));
  const RunSummary back = read_run_json(dir + "/run.json");
  CHECK(back.recordings[0].files == s.recordings[0].files);
  CHECK(back.filters[0].sha256 == s.filters[0].sha256);
  CHECK(back.attitude_revision == s.attitude_revision);
  // The report shows them.
  const std::string html = report_html(dir);
  CHECK(html.find("sha256 " + s.filters[0].sha256) != std::string::npos);
  CHECK(html.find(s.recordings[0].files[0].path + "</td><td class=\"num\">" +
                  std::to_string(s.recordings[0].files[0].bytes)) != std::string::npos);
  CHECK(html.find("SHA-256 " + s.graph_hash) != std::string::npos);
  if (!s.attitude_revision.empty()) CHECK(html.find("(" + s.attitude_revision + ")") != std::string::npos);
}

TEST_CASE("a run.json with an FNV-1a graph hash: resume, merge and report say it is from an older attitude",
          "[provenance][cli]") {
  const std::string dir = test::temp_dir("prov-legacy");
  std::ofstream(dir + "/g.yaml") << "experiment: legacy\ninputs: [{type: broad, paths: [\"" << kTrial
                                 << "\"]}]\nfilters: [gyro]\nsinks: [{type: metrics, metrics: [total_rmse]}]\n";
  REQUIRE(test::run_cli("run -q " + dir + "/g.yaml -o " + dir + "/out") == 0);
  const std::string current = read_file(dir + "/out/run.json");
  const std::string legacy = std::regex_replace(current, std::regex("\"graph_hash\": \"[0-9a-f]{64}\""),
                                                "\"graph_hash\": \"15891a1156cc4ca1\"");
  REQUIRE(legacy != current);
  write_file_atomic(dir + "/out/run.json", legacy);
  // The report names the hash as FNV-1a.
  CHECK(report_html(dir + "/out").find("FNV-1a (an older run file) 15891a1156cc4ca1") != std::string::npos);
  // Merge: a shard with the old hash beside one with the new is refused with the reason.
  RunSummary a = read_run_json(dir + "/out/run.json"), b = a;
  a.graph_hash = sha256_hex("x");
  a.shards = b.shards = 2;
  b.shard = 1;
  try {
    merge_runs({a, b}, {"new", "old"});
    FAIL("merge accepted shards with an FNV-1a and a SHA-256 graph hash");
  } catch (const Error &e) {
    CHECK(std::string(e.what()) ==
          "merge: old was written by an older attitude (its graph hash is FNV-1a, the other "
          "shards' SHA-256): run its shard again with this attitude");
  }
  // Resume reads the results journal, not run.json: a folder of an older attitude has none, so every job runs
  // again, and the notes say so.
  fs::remove(dir + "/out/results.sqlite");
  std::string out;
  CHECK(test::run_cli("run --resume " + dir + "/g.yaml -o " + dir + "/out", &out) == 0);
  CHECK(out.find(dir + "/out/results.sqlite: 0 finished job(s) stored") != std::string::npos);
  CHECK(out.find("resumed: 0 of 1 jobs reused") != std::string::npos);
  CHECK_FALSE(is_legacy_graph_hash(read_run_json(dir + "/out/run.json").graph_hash));
}

TEST_CASE("an unwritable output folder or a sink writing outside it fails before any job", "[provenance]") {
  Graph g = parse_graph_text(
      "experiment: o\ninputs: [{type: broad, paths: [x.mat]}]\nfilters: [gyro]\n"
      "sinks: [{type: metrics, metrics: [total_rmse], out: t}, {type: estimates}]\n",
      "o.yaml", "/tmp");
  // parse_graph refuses these paths already (test_outputs.cpp); the run checks them again.
  auto metrics = std::make_shared<MetricsSink>(dynamic_cast<const MetricsSink &>(*g.sinks[0].sink));
  auto estimates = std::make_shared<EstimatesSink>(dynamic_cast<const EstimatesSink &>(*g.sinks[1].sink));
  metrics->out = "../../escape";
  estimates->dir = "/abs";
  g.sinks[0].sink = metrics;
  g.sinks[1].sink = estimates;
  const std::string ok_dir = test::temp_dir("outdir") + "/a/b";
  const auto bad = check_output_dir(g, ok_dir);
  REQUIRE(bad.size() == 2);
  CHECK(bad[0].find("sinks[0].out: '../../escape' would be written outside the output folder") != std::string::npos);
  CHECK(bad[1].find("sinks[1].dir: '/abs'") != std::string::npos);
  CHECK(fs::is_directory(ok_dir));  // created
  CHECK(fs::is_empty(ok_dir));      // the probe removed
  std::const_pointer_cast<MetricsSink>(std::dynamic_pointer_cast<const MetricsSink>(g.sinks[0].sink))->out = "sub/../fine";
  std::const_pointer_cast<EstimatesSink>(std::dynamic_pointer_cast<const EstimatesSink>(g.sinks[1].sink))->dir = "estimates";
  CHECK(check_output_dir(g, ok_dir).empty());
  const auto nope = check_output_dir(g, "/proc/attitude-nope");
  REQUIRE(nope.size() == 1);
  CHECK(nope[0].rfind("/proc/attitude-nope: cannot create the output folder", 0) == 0);
  // A file where the folder should be.
  std::ofstream(ok_dir + "/file") << "x";
  const auto file = check_output_dir(g, ok_dir + "/file");
  REQUIRE(file.size() == 1);
  CHECK(file[0].find(ok_dir + "/file") == 0);
}

TEST_CASE("attitude run -o /proc/nope fails at once with exit 2 and runs nothing", "[provenance][cli]") {
  const std::string dir = test::temp_dir("prov-cli-graph");
  std::ofstream(dir + "/g.yaml") << "experiment: nope\ninputs: [{type: broad, paths: [\"" << kTrial
                                 << "\"]}]\nfilters: [madgwick]\nsinks: [{type: metrics, metrics: [total_rmse]}]\n";
  std::string out;
  CHECK(test::run_cli("run -q " + dir + "/g.yaml -o /proc/nope", &out) == 2);
  CHECK(out.find("error: /proc/nope: cannot create the output folder") != std::string::npos);
  CHECK(out.find("madgwick") == std::string::npos);  // no table: nothing ran
}

TEST_CASE("plugin_paths are relative to the graph file and an unknown filter lists the folders searched",
          "[provenance]") {
  const std::string dir = test::temp_dir("prov-paths");
  fs::create_directories(dir + "/graphs");
  const Graph g = parse_graph_text(
      "experiment: p\nplugin_paths: [./plugins, ../other, /abs/x]\ninputs: [{type: broad, "
      "paths: [x.mat]}]\nfilters: [nosuch]\nsinks: [{type: metrics, metrics: [total_rmse]}]\n",
      dir + "/graphs/g.yaml", dir + "/graphs");
  REQUIRE(g.plugin_paths.size() == 3);
  CHECK(g.plugin_paths[0] == dir + "/graphs/plugins");
  CHECK(g.plugin_paths[1] == dir + "/other");
  CHECK(g.plugin_paths[2] == "/abs/x");
  PluginRegistry reg;
  reg.scan({g.plugin_paths[0], test::test_plugin_dir()});
  Graph copy = g;
  try {
    resolve_graph(copy, reg);
    FAIL("resolve_graph accepted an unknown filter");
  } catch (const GraphError &e) {
    REQUIRE(e.problems().size() == 1);
    CHECK(e.problems()[0].find("no plugin provides filter 'nosuch'") != std::string::npos);
    CHECK(e.problems()[0].find("folders searched: " + dir + "/graphs/plugins (missing), " + test::test_plugin_dir()) !=
          std::string::npos);
  }
}
