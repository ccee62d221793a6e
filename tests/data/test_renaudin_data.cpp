// Renaudin on the shared smartphone recordings: the benchmark model against the authors' own scores.
#include <unistd.h>

#include <attitude/experiment/graph.hpp>
#include <attitude/runner/runner.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "support.hpp"

using namespace attitude;
using namespace attitude::test;
namespace fs = std::filesystem;

namespace {

struct RefScores {
  double qad, yaw, pitch, roll;
};

// tyrex/reference_scores.csv: the authors' benchmark's per-recording scores (mean QAD and |yaw|, |pitch|,
// |roll| errors after 5 s, degrees, 4 decimals), rows of one algorithm at 100 Hz with the own calibration.
std::map<std::string, RefScores> reference_scores(const std::string &algorithm) {
  std::ifstream f(dataset_file("tyrex/reference_scores.csv"));
  std::string line;
  std::getline(f, line);  // dataset,user,device,mag_perturbation,motion,calib_set,algorithm,rate_hz,calibration,qad,...
  std::map<std::string, RefScores> out;
  while (std::getline(f, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    if (c.size() < 13 || c[6] != algorithm || c[7] != "100" || c[8] != "own/own/own") continue;
    out[c[0]] = {std::stod(c[9]), std::stod(c[10]), std::stod(c[11]), std::stod(c[12])};
  }
  return out;
}

}  // namespace

// The benchmark's base Renaudin (QRenaudin) through the smartphone pipeline exactly as the authors ran it
// (own calibration, 100 Hz hold grid, WMM magnetic-north references, true-north scoring after 5 s): the
// plugin's `model: benchmark` gives the published per-recording scores to their rounding (the reference has 4
// decimals; 2e-4° allows for it).
TEST_CASE("renaudin benchmark model reproduces the authors' Renaudin scores on the smartphone recordings",
          "[renaudin][tyrex]") {
  const auto ref = reference_scores("Renaudin");
  REQUIRE(ref.size() == 6);
  const std::string root = dataset_file("tyrex"), wmm = dataset_file("wmm");
  const std::string text =
      "experiment: renaudin-tyrex\n"
      "inputs:\n"
      "  - {name: phones, type: tyrex, root: \"" +
      root + "\", wmm: \"" + wmm +
      "\", rate_hz: 100, calibration: own}\n"
      "filters:\n"
      "  - {plugin: renaudin, params: {model: benchmark}}\n"
      "sinks:\n"
      "  - {type: metrics, metrics: [qad_mean], out: scores.csv}\n";
  Graph g = parse_graph_text(text, "renaudin-tyrex.yaml", ".");
  resolve_graph(g, plugins());
  const fs::path dir = fs::temp_directory_path() / ("attitude-renaudin-" + std::to_string(::getpid()));
  RunOptions opt;
  opt.output_dir = dir.string();
  const RunSummary s = run_graph(g, opt);
  fs::remove_all(dir);
  for (const auto &p : s.problems) INFO(p);
  REQUIRE(s.ok());
  REQUIRE(s.jobs.size() == ref.size());
  for (const JobResult &j : s.jobs) {
    INFO(j.recording << ": qad " << j.scores.qad_mean << " yaw " << j.scores.yaw_mean << " pitch "
                     << j.scores.pitch_mean << " roll " << j.scores.roll_mean);
    REQUIRE(ref.count(j.recording) == 1);
    const RefScores &r = ref.at(j.recording);
    CHECK(std::fabs(j.scores.qad_mean - r.qad) < 2e-4);
    CHECK(std::fabs(j.scores.yaw_mean - r.yaw) < 2e-4);
    CHECK(std::fabs(j.scores.pitch_mean - r.pitch) < 2e-4);
    CHECK(std::fabs(j.scores.roll_mean - r.roll) < 2e-4);
  }
}
