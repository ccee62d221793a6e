// robust-smoother (plugins/smoother) at its defaults on the 13 BROAD trials of mat/ and the 84 recordings of
// the smartphone development set (configs/tyrex/benchmark.yaml's input, 100 Hz, own calibration). The tables
// below are measured (plugins/smoother/README.md; with robust's mag_delay_every default 0.02 s, which the
// smoother's passes inherit); the runs are deterministic, so each value is asserted to 0.01 deg. Issue 13
// part 7: BROAD's mean total RMSE at most 0.9 x offline VQF's (baselines_dev.json, offlineVQF_9D: 2.645) is
// reached and asserted, with both groups below offline VQF's; the phones' mean QAD under 3.5 deg is reached
// (3.367) and asserted. Without the shared datasets the program exits 77
// (CTest: skipped); without the development set its case says so and passes.
#include <yaml-cpp/yaml.h>

#include <attitude/core/metrics.hpp>
#include <attitude/io/broad.hpp>
#include <attitude/runner/runner.hpp>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "support.hpp"

using namespace attitude;
using namespace attitude::test;

TEST_CASE("robust-smoother on the BROAD trials of mat/ against offline VQF", "[broad][smoother][dev]") {
  const YAML::Node trials = YAML::LoadFile(dataset_file("broad/mat/trials.json"))["trials"];
  const YAML::Node ref = YAML::LoadFile(dataset_file("broad/baselines_dev.json"))["trials"];
  // Measured: mean 9D total RMSE per group (offline VQF: 3.105 / 2.108 / 2.645).
  const std::map<std::string, double> expect = {{"undisturbed", 2.270}, {"disturbed", 1.591}, {"all_trials", 1.957}};
  std::map<std::string, std::pair<double, double>> sum;  // group -> (smoother, offline VQF)
  std::map<std::string, int> count;
  std::ostringstream table;
  table << std::fixed << std::setprecision(3);
  for (const auto &kv : trials) {
    const std::string name = kv.first.as<std::string>();
    const std::string file = dataset_file("broad/mat/" + name + ".mat");
    if (!std::filesystem::exists(file)) continue;
    const Recording r = read_broad(file);
    FilterInstance f = make_filter("robust-smoother");
    const double total = score(run_filter(f, r), r.truth, r.score_mask).total_rmse;
    const double offline = ref[name]["offlineVQF_9D"]["total_rmse_deg"].as<double>();
    table << name << " smoother " << total << " offline vqf " << offline << "\n";
    for (const auto &gn : kv.second["groups"]) {
      const std::string gname = gn.as<std::string>();
      if (!expect.count(gname)) continue;
      sum[gname].first += total;
      sum[gname].second += offline;
      ++count[gname];
    }
  }
  INFO(table.str());
  REQUIRE(count["all_trials"] == 13);
  REQUIRE(count["undisturbed"] + count["disturbed"] == 13);
  for (const auto &[gname, value] : expect) {
    INFO(gname);
    const double mean = sum[gname].first / count[gname], offline = sum[gname].second / count[gname];
    CHECK(mean == Approx(value).margin(0.01));
    CHECK(mean < offline);
  }
  CHECK(sum["all_trials"].first <= 0.9 * sum["all_trials"].second);
  SUCCEED(table.str());
}

TEST_CASE("robust-smoother on the development set, every group of the manifest", "[tyrex][smoother][dev]") {
  const std::string dev = tyrex_dev();
  if (dev.empty()) {
    WARN("the development set is not unpacked (tools/dev-datasets.sh): skipped");
    return;
  }
  setenv("ATTITUDE_DATASETS", datasets().c_str(), 1);
  setenv("TYREX_ROOT", dev.c_str(), 1);
  const RunSummary s =
      run_graph_text("smoother-dev", "experiment: smoother-dev\nbase: " + source_dir() +
                                         "/configs/tyrex/benchmark.yaml\nfilters:\n  - {plugin: robust-smoother}\n");
  REQUIRE(s.problems.empty());
  REQUIRE(s.recordings.size() == 84);
  // Measured: mean QAD per group of the manifest (user, device, mag_perturbation, motion).
  const std::map<std::string, double> expect = {{"all", 3.367},
                                                {"user=guillaume", 3.136},
                                                {"user=thibaud", 3.599},
                                                {"device=iPhone4S", 3.023},
                                                {"device=iPhone5", 3.633},
                                                {"device=Nexus5", 3.446},
                                                {"dist=0", 3.218},
                                                {"dist=1", 3.566},
                                                {"motion=ar", 4.539},
                                                {"motion=backpocket", 2.782},
                                                {"motion=frontpocket", 2.656},
                                                {"motion=phoning", 3.031},
                                                {"motion=runninghand", 4.180},
                                                {"motion=runningpocket", 4.860},
                                                {"motion=swinging", 3.547},
                                                {"motion=texting", 2.497}};
  std::map<std::string, std::vector<std::string>> groups;
  {
    std::ifstream in(dev + "/manifest.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      const auto f = csv_fields(line);
      if (f.size() < 8) continue;
      groups[f[0]] = {"all", "user=" + f[4], "device=" + f[5], "dist=" + f[6], "motion=" + f[7]};
    }
  }
  std::map<std::string, double> sum;
  std::map<std::string, int> count;
  for (const JobResult &j : s.jobs) {
    REQUIRE(j.ok);
    REQUIRE(groups.count(j.recording));
    for (const auto &gname : groups.at(j.recording)) {
      sum[gname] += j.scores.qad_mean;
      ++count[gname];
    }
  }
  std::ostringstream table;
  table << std::fixed << std::setprecision(3);
  for (const auto &[gname, v] : sum) table << gname << " (" << count[gname] << "): " << v / count[gname] << "\n";
  INFO(table.str());
  CHECK(count["all"] == 84);
  CHECK(sum.size() == expect.size());
  for (const auto &[gname, value] : expect) {
    INFO(gname);
    REQUIRE(count[gname] > 0);
    CHECK(sum[gname] / count[gname] == Approx(value).margin(0.01));
  }
  CHECK(sum["all"] / count["all"] < 3.5);  // issue 13 part 7's goal on the phones
  SUCCEED(table.str());
}
