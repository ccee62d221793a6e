// The robust MEKF (plugins/robust) against every filter of the project: the three BROAD trials (9D total /
// heading / inclination RMSE and 6D inclination RMSE, deg, every filter with the parameters it ships with),
// and the six phone recordings (configs/tyrex/benchmark.yaml: mean QAD per recording, deg) for robust, vqf
// and mekf. The table below is measured; the runs are deterministic, so each value is asserted to 0.01°.
// The goals of the issue are asserted where they are reached: robust below VQF's reference total RMSE on
// each BROAD trial (baselines_reference.json), and below MichelObsF's reference score of each phone recording
// (reference_scores.csv, 100 Hz, own calibration) on all six. On the 84-recording development set and the
// 13 BROAD trials of mat/: robust below MichelObsF's mean in every group of the manifest (perturbation,
// device, motion, user), and BROAD's mean total RMSE at most 0.9 x VQF's with both groups below VQF's. Without the
// shared datasets the test program exits 77 with a message (CTest: skipped).
#include <yaml-cpp/yaml.h>

#include <attitude/core/metrics.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/io/broad.hpp>
#include <attitude/runner/runner.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "support.hpp"

using namespace attitude;
using namespace attitude::test;

namespace {

const char *kTrials[] = {"01_undisturbed_slow_rotation_A", "21_undisturbed_fast_combined",
                         "28_disturbed_stationary_magnet_A"};

const Recording &trial(const std::string &name) {
  static std::map<std::string, Recording> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, read_broad(dataset_file("broad/mat/" + name + ".mat"))).first;
  return it->second;
}

Recording without_mag(const Recording &r) {
  Recording c = r;
  for (auto &s : c.samples) s.valid &= ~static_cast<uint32_t>(ATT_S_MAG);
  return c;
}

double vqf_reference(const std::string &t, const std::string &algo, const std::string &metric) {
  static const YAML::Node ref = YAML::LoadFile(dataset_file("broad/baselines_reference.json"));
  return ref["results"][t][algo][metric].as<double>();
}

Scores run(const std::string &id, const Recording &r) {
  FilterInstance f = make_filter(id);
  const auto est = run_filter(f, r);
  return score(est, r.truth, r.score_mask);
}

struct Broad {
  double total[3], heading[3], inclination[3], incl_6d[3];  // NAN: not applicable
};

}  // namespace

// Measured with each plugin's defaults. 6D is the recording without its magnetometer; triad needs one, so it
// has no 6D value, and os (the device's own quaternion) has no input on BROAD.
TEST_CASE("robust and every filter on BROAD, 9D and 6D", "[broad][robust]") {
  const double n = NAN;
  // clang-format off
  const std::map<std::string, Broad> expect = {
    {"gyro",    {{29.774, 12.007, 14.454}, {24.398, 4.785, 6.519}, {17.230, 11.016, 12.906}, {17.230, 11.016, 12.906}}},
    {"madgwick", {{2.876, 18.111, 7.138}, {2.786, 16.611, 5.351}, {0.714, 7.256, 4.725}, {0.725, 7.035, 4.971}}},
    {"mahony",  {{2.351, 66.080, 36.170}, {2.223, 64.146, 34.413}, {0.766, 17.777, 11.359}, {0.593, 34.369, 18.844}}},
    {"triad",   {{13.027, 86.935, 76.415}, {11.756, 74.426, 69.224}, {5.648, 51.271, 37.205}, {n, n, n}}},
    {"fourati", {{3.743, 14.697, 12.066}, {3.671, 13.798, 11.467}, {0.732, 5.091, 3.774}, {0.655, 7.564, 4.501}}},
    {"martin",  {{2.979, 20.543, 18.494}, {2.915, 16.931, 16.544}, {0.614, 11.680, 8.322}, {0.607, 12.069, 8.233}}},
    {"choukroun", {{2.767, 8.554, 7.360}, {2.653, 6.027, 6.761}, {0.788, 6.072, 2.911}, {0.789, 8.892, 4.771}}},
    {"ekf",     {{2.238, 7.593, 4.761}, {2.115, 4.548, 2.952}, {0.730, 6.081, 3.736}, {0.666, 8.367, 4.765}}},
    {"renaudin", {{3.565, 11.356, 8.785}, {3.282, 7.899, 6.509}, {1.393, 8.167, 5.905}, {0.687, 12.872, 8.715}}},
    {"vqf",     {{1.986, 4.077, 4.042}, {1.893, 3.699, 3.858}, {0.599, 1.716, 1.206}, {0.599, 1.716, 1.206}}},
    {"mekf",    {{1.169, 3.789, 1.823}, {0.976, 3.337, 1.286}, {0.643, 1.796, 1.292}, {0.643, 1.796, 1.292}}},
    {"robust",  {{1.545, 3.454, 2.163}, {1.296, 2.786, 1.426}, {0.842, 2.040, 1.626}, {0.842, 2.040, 1.626}}},
  };
  // clang-format on
  const double tol = 0.01;
  std::ostringstream table;
  table << std::fixed << std::setprecision(3);
  for (const auto &[id, e] : expect) {
    for (int i = 0; i < 3; ++i) {
      const Recording &r = trial(kTrials[i]);
      const Scores s9 = run(id, r);
      const double i6 = std::isnan(e.incl_6d[i]) ? NAN : run(id, without_mag(r)).inclination_rmse;
      table << id << " " << kTrials[i] << " 9D " << s9.total_rmse << " " << s9.heading_rmse << " "
            << s9.inclination_rmse << " 6D incl " << i6 << "\n";
      INFO(id << " on " << kTrials[i]);
      CHECK(s9.total_rmse == Approx(e.total[i]).margin(tol));
      CHECK(s9.heading_rmse == Approx(e.heading[i]).margin(tol));
      CHECK(s9.inclination_rmse == Approx(e.inclination[i]).margin(tol));
      if (!std::isnan(e.incl_6d[i])) CHECK(i6 == Approx(e.incl_6d[i]).margin(tol));
    }
  }
  INFO(table.str());
  for (int i = 0; i < 3; ++i) {
    INFO(kTrials[i]);
    CHECK(expect.at("robust").total[i] < vqf_reference(kTrials[i], "VQF_9D", "total_rmse_deg"));
  }
  SUCCEED(table.str());
}

// The six phone recordings through the benchmark's pipeline (configs/tyrex/benchmark.yaml's input and
// protocol) with every filter that is not in the benchmark, at its defaults (the benchmark's own filters, at
// the authors' parameters, are asserted against the reference scores in test_tyrex_benchmark.cpp). gyro and
// c_complementary use no magnetometer: their heading stays where it started.
TEST_CASE("robust and the filters outside the benchmark on the six phone recordings", "[tyrex][robust]") {
  setenv("ATTITUDE_DATASETS", datasets().c_str(), 1);
  setenv("TYREX_ROOT", dataset_file("tyrex").c_str(), 1);  // the six, not the development set
  const std::string yaml = "experiment: robust-phones\nbase: " + source_dir() +
                           "/configs/tyrex/benchmark.yaml\nfilters:\n  - {plugin: robust}\n  - {plugin: vqf}\n"
                           "  - {plugin: mekf}\n  - {plugin: martin}\n  - {plugin: triad}\n  - {plugin: gyro}\n"
                           "  - {plugin: c_complementary}\n";
  const RunSummary s = run_graph_text("robust-phones", yaml);
  REQUIRE(s.problems.empty());
  REQUIRE(s.recordings.size() == 6);
  // MichelObsF (the authors' gated observer, MichelObsExtmagWtRep in reference_scores.csv, 100 Hz, own
  // calibration) per recording: robust is below it on all six. These six are the recordings the first
  // defaults were chosen on; the bias learnt in motion (chosen on the 84 of the development set,
  // plugins/robust/README.md) made all six worse and Nexus 5 Dist texting rose above MichelObsF (7.964
  // against 7.464); the online hard-iron estimate, with the noise inflations chosen with it, brings it to
  // 6.342 (the others: 2.702 / 3.797 / 2.864 / 3.632 / 1.998 before it). The best reference score per
  // recording (bar) is printed: robust is below it on five (not phoning, EKF's 2.943).
  const std::map<std::string, double> michel = {
      {"Thibaud_iPhone5_NoDist_Texting", 3.4346},   {"Thibaud_Nexus5_Dist_Texting", 7.4639},
      {"Thibaud_Nexus5_NoDist_BackPocket", 4.1440}, {"Thibaud_Nexus5_NoDist_Phoning", 3.1536},
      {"Thibaud_Nexus5_NoDist_Swinging", 3.9768},   {"Thibaud_Nexus5_NoDist_Texting", 2.7250}};
  // Best reference score per recording (reference_scores.csv, 100 Hz, own calibration).
  const std::map<std::string, double> bar = {
      {"Thibaud_iPhone5_NoDist_Texting", 3.2004},   {"Thibaud_Nexus5_Dist_Texting", 6.5128},
      {"Thibaud_Nexus5_NoDist_BackPocket", 4.1440}, {"Thibaud_Nexus5_NoDist_Phoning", 2.9430},
      {"Thibaud_Nexus5_NoDist_Swinging", 3.5555},   {"Thibaud_Nexus5_NoDist_Texting", 2.7250}};
  // clang-format off
  const std::map<std::string, std::map<std::string, double>> expect = {
    {"robust", {{"Thibaud_Nexus5_Dist_Texting", 6.342}, {"Thibaud_Nexus5_NoDist_BackPocket", 4.075}, {"Thibaud_Nexus5_NoDist_Phoning", 2.986}, {"Thibaud_Nexus5_NoDist_Swinging", 3.463}, {"Thibaud_Nexus5_NoDist_Texting", 1.999}, {"Thibaud_iPhone5_NoDist_Texting", 2.733}}},
    {"vqf", {{"Thibaud_Nexus5_Dist_Texting", 4.95419}, {"Thibaud_Nexus5_NoDist_BackPocket", 5.42191}, {"Thibaud_Nexus5_NoDist_Phoning", 3.86615}, {"Thibaud_Nexus5_NoDist_Swinging", 5.01127}, {"Thibaud_Nexus5_NoDist_Texting", 3.3702}, {"Thibaud_iPhone5_NoDist_Texting", 5.27613}}},
    {"mekf", {{"Thibaud_Nexus5_Dist_Texting", 12.3492}, {"Thibaud_Nexus5_NoDist_BackPocket", 6.04068}, {"Thibaud_Nexus5_NoDist_Phoning", 4.08831}, {"Thibaud_Nexus5_NoDist_Swinging", 4.02715}, {"Thibaud_Nexus5_NoDist_Texting", 4.12154}, {"Thibaud_iPhone5_NoDist_Texting", 3.97950}}},
    {"martin", {{"Thibaud_Nexus5_Dist_Texting", 18.279}, {"Thibaud_Nexus5_NoDist_BackPocket", 6.139}, {"Thibaud_Nexus5_NoDist_Phoning", 3.839}, {"Thibaud_Nexus5_NoDist_Swinging", 7.538}, {"Thibaud_Nexus5_NoDist_Texting", 3.531}, {"Thibaud_iPhone5_NoDist_Texting", 4.283}}},
    {"triad", {{"Thibaud_Nexus5_Dist_Texting", 27.721}, {"Thibaud_Nexus5_NoDist_BackPocket", 21.313}, {"Thibaud_Nexus5_NoDist_Phoning", 10.629}, {"Thibaud_Nexus5_NoDist_Swinging", 45.728}, {"Thibaud_Nexus5_NoDist_Texting", 9.621}, {"Thibaud_iPhone5_NoDist_Texting", 10.124}}},
    {"gyro", {{"Thibaud_Nexus5_Dist_Texting", 6.605}, {"Thibaud_Nexus5_NoDist_BackPocket", 23.243}, {"Thibaud_Nexus5_NoDist_Phoning", 19.801}, {"Thibaud_Nexus5_NoDist_Swinging", 8.921}, {"Thibaud_Nexus5_NoDist_Texting", 20.579}, {"Thibaud_iPhone5_NoDist_Texting", 15.020}}},
    {"c_complementary", {{"Thibaud_Nexus5_Dist_Texting", 77.668}, {"Thibaud_Nexus5_NoDist_BackPocket", 14.143}, {"Thibaud_Nexus5_NoDist_Phoning", 47.821}, {"Thibaud_Nexus5_NoDist_Swinging", 49.824}, {"Thibaud_Nexus5_NoDist_Texting", 53.819}, {"Thibaud_iPhone5_NoDist_Texting", 169.008}}},
  };
  // clang-format on
  std::ostringstream table;
  std::size_t compared = 0;
  for (const JobResult &j : s.jobs) {
    REQUIRE(j.ok);
    table << j.filter_label << " " << j.recording << " " << j.scores.qad_mean << " (bar " << bar.at(j.recording)
          << ")\n";
    INFO(j.filter_label << " on " << j.recording);
    CHECK(j.scores.qad_mean == Approx(expect.at(j.filter_label).at(j.recording)).margin(0.01));
    if (j.filter_label == "robust") CHECK(j.scores.qad_mean < michel.at(j.recording));
    ++compared;
  }
  INFO(table.str());
  CHECK(compared == 42);
  SUCCEED(table.str());
}

// The development set (tools/dev-datasets.sh): robust at its defaults against MichelObsF's reference scores
// (MichelObsExtmagWtRep, 100 Hz, own calibration) in every group of the manifest, and its mean below the
// issue's 4.5. Measured: mean 4.393 (MichelObsF 5.904; 4.709 before the online hard-iron estimate, 5.072
// before the bias was learnt in motion, 5.062 before mag_reject_noise 0.03, 5.059 before update_every 0.02 s).
TEST_CASE("robust below MichelObsF in every group of the development set", "[tyrex][robust][dev]") {
  const std::string dev = tyrex_dev();
  if (dev.empty()) {
    WARN("the development set is not unpacked (tools/dev-datasets.sh): skipped");
    return;
  }
  setenv("ATTITUDE_DATASETS", datasets().c_str(), 1);
  setenv("TYREX_ROOT", dev.c_str(), 1);
  const RunSummary s =
      run_graph_text("robust-dev", "experiment: robust-dev\nbase: " + source_dir() +
                                       "/configs/tyrex/benchmark.yaml\nfilters:\n  - {plugin: robust}\n");
  REQUIRE(s.problems.empty());
  REQUIRE(s.recordings.size() == 84);
  // Groups of each recording from the manifest: user, device, mag_perturbation, motion.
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
  std::map<std::string, double> michel;
  {
    std::ifstream in(dataset_file("tyrex-dev/reference_scores.csv"));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      const auto f = csv_fields(line);
      if (f.size() == 14 && f[6] == "MichelObsExtmagWtRep" && f[7] == "100" && f[8] == "own/own/own")
        michel[f[0]] = std::stod(f[9]);
    }
  }
  std::map<std::string, std::pair<double, double>> sum;  // group -> (robust, MichelObsF)
  std::map<std::string, int> count;
  for (const JobResult &j : s.jobs) {
    REQUIRE(j.ok);
    REQUIRE(groups.count(j.recording));
    REQUIRE(michel.count(j.recording));
    for (const auto &gname : groups.at(j.recording)) {
      sum[gname].first += j.scores.qad_mean;
      sum[gname].second += michel.at(j.recording);
      ++count[gname];
    }
  }
  std::ostringstream table;
  table << std::fixed << std::setprecision(3);
  for (const auto &[gname, v] : sum) {
    const double r = v.first / count[gname], m = v.second / count[gname];
    table << gname << " (" << count[gname] << "): robust " << r << ", MichelObsF " << m << "\n";
  }
  INFO(table.str());
  CHECK(count["all"] == 84);
  CHECK(sum["all"].first / 84 == Approx(4.393).margin(0.01));
  CHECK(sum["all"].first / 84 < 4.5);
  for (const auto &[gname, v] : sum) {
    INFO(gname);
    CHECK(v.first < v.second);
  }
  SUCCEED(table.str());
}

// Every BROAD trial of mat/ (trials.json's groups): robust's mean 9D total RMSE at most 0.9 x VQF's
// (baselines_dev.json, VQF_9D), and below VQF's mean in the undisturbed and in the disturbed group.
TEST_CASE("robust on the BROAD trials of mat/ against VQF", "[broad][robust][dev]") {
  const YAML::Node trials = YAML::LoadFile(dataset_file("broad/mat/trials.json"))["trials"];
  const YAML::Node ref = YAML::LoadFile(dataset_file("broad/baselines_dev.json"))["trials"];
  std::map<std::string, std::pair<double, double>> sum;  // group -> (robust, VQF)
  std::map<std::string, int> count;
  std::ostringstream table;
  table << std::fixed << std::setprecision(3);
  for (const auto &kv : trials) {
    const std::string name = kv.first.as<std::string>();
    const std::string file = dataset_file("broad/mat/" + name + ".mat");
    if (!std::filesystem::exists(file)) continue;
    const Recording r = read_broad(file);
    const double total = run("robust", r).total_rmse;
    const double vqf = ref[name]["VQF_9D"]["total_rmse_deg"].as<double>();
    table << name << " robust " << total << " vqf " << vqf << "\n";
    for (const auto &gn : kv.second["groups"]) {
      const std::string gname = gn.as<std::string>();
      if (gname != "all_trials" && gname != "undisturbed" && gname != "disturbed") continue;
      sum[gname].first += total;
      sum[gname].second += vqf;
      ++count[gname];
    }
  }
  INFO(table.str());
  REQUIRE(count["all_trials"] == 13);
  REQUIRE(count["undisturbed"] + count["disturbed"] == 13);
  const double mean = sum["all_trials"].first / 13, vqf_mean = sum["all_trials"].second / 13;
  INFO("mean robust " << mean << ", VQF " << vqf_mean);
  CHECK(mean == Approx(2.144).margin(0.01));
  CHECK(mean <= 0.9 * vqf_mean);
  for (const char *gname : {"undisturbed", "disturbed"}) {
    INFO(gname);
    CHECK(sum[gname].first / count[gname] < sum[gname].second / count[gname]);
  }
  SUCCEED(table.str());
}
