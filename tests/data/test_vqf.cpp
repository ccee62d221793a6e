// VQF on the BROAD trials against the values of the original VQF C++ (dlaidig/vqf v2.1.1, default
// VQFParams): the three trials of baselines_reference.json (also yaw/pitch/roll and BasicVQF), and every
// trial of mat/ against baselines_dev.json.
#include <yaml-cpp/yaml.h>

#include <attitude/core/metrics.hpp>
#include <attitude/io/broad.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <vector>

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

const YAML::Node &reference() {
  static const YAML::Node ref = YAML::LoadFile(dataset_file("broad/baselines_reference.json"));
  return ref;
}
double ref(const std::string &t, const std::string &algo, const std::string &metric) {
  return reference()["results"][t][algo][metric].as<double>();
}
double ref_euler(const std::string &t, const std::string &algo, int i) {
  return reference()["results"][t][algo]["euler_zyx_abs_err_mae_deg_yaw_pitch_roll"][i].as<double>();
}

// The recording without its magnetometer (the 6D filter).
Recording without_mag(const Recording &r) {
  Recording c = r;
  for (auto &s : c.samples) s.valid &= ~static_cast<uint32_t>(ATT_S_MAG);
  return c;
}

const YAML::Node &dev() {
  static const YAML::Node d = YAML::LoadFile(dataset_file("broad/baselines_dev.json"));
  return d;
}

// The trials of trials.json that have a .mat file in mat/, in trials.json's order.
std::vector<std::string> present_trials() {
  const YAML::Node list = YAML::LoadFile(dataset_file("broad/mat/trials.json"))["trials"];
  std::vector<std::string> names;
  for (const auto &kv : list) {
    const std::string name = kv.first.as<std::string>();
    if (std::filesystem::exists(dataset_file("broad/mat/" + name + ".mat"))) names.push_back(name);
  }
  return names;
}

Scores run_vqf(const Recording &r, const std::map<std::string, double> &params = {}) {
  FilterInstance f = make_filter("vqf", params);
  const auto est = run_filter(f, r);
  return score(est, r.truth, r.score_mask);
}

}  // namespace

// The reference values are printed to 3 decimals (rounding +-0.0005 deg). Our filter differs from the
// original code only in rounding (double, a different but equivalent filter realisation) and in the very
// first sample, whose time step is unknown here (no gyro integration, no bias update for it; the original
// uses the nominal Ts): a rotation of at most |w| Ts ~ 0.01 deg at rest, forgotten by the rest bias estimate.
// So each value must agree to within 0.002 deg (four rounding steps of the reference).
TEST_CASE("vqf reproduces the original VQF's BROAD values, 9D", "[broad][vqf][filter]") {
  const double tol = 0.002;
  for (const char *t : kTrials) {
    INFO(t);
    const Scores s = run_vqf(trial(t));
    INFO("total " << s.total_rmse << " heading " << s.heading_rmse << " inclination " << s.inclination_rmse
                  << " yaw/pitch/roll " << s.yaw_mean << " " << s.pitch_mean << " " << s.roll_mean);
    CHECK(s.total_rmse == Approx(ref(t, "VQF_9D", "total_rmse_deg")).margin(tol));
    CHECK(s.heading_rmse == Approx(ref(t, "VQF_9D", "heading_rmse_deg")).margin(tol));
    CHECK(s.inclination_rmse == Approx(ref(t, "VQF_9D", "inclination_rmse_deg")).margin(tol));
    CHECK(s.yaw_mean == Approx(ref_euler(t, "VQF_9D", 0)).margin(tol));
    CHECK(s.pitch_mean == Approx(ref_euler(t, "VQF_9D", 1)).margin(tol));
    CHECK(s.roll_mean == Approx(ref_euler(t, "VQF_9D", 2)).margin(tol));
  }
}

// Without the magnetometer the same filter is the 6D VQF: its inclination is the 9D one (the magnetometer
// never tilts the estimate), and even its drifting heading follows the original's, since the heading is
// the deterministic gyro integration with the same bias estimate.
TEST_CASE("vqf reproduces the original VQF's BROAD values, 6D", "[broad][vqf][filter]") {
  const double tol = 0.002;
  for (const char *t : kTrials) {
    INFO(t);
    const Scores s = run_vqf(without_mag(trial(t)));
    INFO("total " << s.total_rmse << " heading " << s.heading_rmse << " inclination " << s.inclination_rmse);
    CHECK(s.inclination_rmse == Approx(ref(t, "VQF_6D", "inclination_rmse_deg")).margin(tol));
    CHECK(s.total_rmse == Approx(ref(t, "VQF_6D", "total_rmse_deg")).margin(tol));
    CHECK(s.heading_rmse == Approx(ref(t, "VQF_6D", "heading_rmse_deg")).margin(tol));
  }
}

// With bias estimation and disturbance rejection off, VQF is the basic filter (the original's BasicVQF is
// exactly that): the reference's BasicVQF values.
TEST_CASE("vqf with its extensions off reproduces the original BasicVQF's BROAD values", "[broad][vqf][filter]") {
  const double tol = 0.002;
  const std::map<std::string, double> basic = {
      {"motion_bias_estimation", 0.0}, {"rest_bias_estimation", 0.0}, {"mag_disturbance_rejection", 0.0}};
  for (const char *t : kTrials) {
    INFO(t);
    const Scores s9 = run_vqf(trial(t), basic);
    INFO("9D total " << s9.total_rmse << " heading " << s9.heading_rmse << " inclination " << s9.inclination_rmse);
    CHECK(s9.total_rmse == Approx(ref(t, "BasicVQF_9D", "total_rmse_deg")).margin(tol));
    CHECK(s9.heading_rmse == Approx(ref(t, "BasicVQF_9D", "heading_rmse_deg")).margin(tol));
    CHECK(s9.inclination_rmse == Approx(ref(t, "BasicVQF_9D", "inclination_rmse_deg")).margin(tol));
    const Scores s6 = run_vqf(without_mag(trial(t)), basic);
    INFO("6D inclination " << s6.inclination_rmse);
    CHECK(s6.inclination_rmse == Approx(ref(t, "BasicVQF_6D", "inclination_rmse_deg")).margin(tol));
  }
}

// Every trial in mat/ (as listed in trials.json) against baselines_dev.json, 9D and 6D, total/heading/inclination.
// The test follows the data: whatever trials are present are run, each must have its reference values, and
// every trial of baselines_dev.json must have been found. The plugin runs at its defaults (the original's
// default VQFParams), as above. Tolerance 0.01 deg (the issue's); measured: at most 0.001 deg from the printed
// (3-decimal) reference on the 13 trials of mat/, the largest on 01's drifting 6D heading.
TEST_CASE("vqf reproduces the original VQF's values on every BROAD trial of baselines_dev.json",
          "[broad][vqf][filter][dev]") {
  const double tol = 0.01;
  const std::vector<std::string> trials = present_trials();
  REQUIRE(!trials.empty());
  const std::set<std::string> found(trials.begin(), trials.end());
  for (const auto &kv : dev()["trials"]) {
    const std::string name = kv.first.as<std::string>();
    INFO("baselines_dev.json trial " << name);
    CHECK(found.count(name) == 1);
  }

  struct Variant {
    const char *key;  // baselines_dev.json algorithm
    bool mag;
  };
  const Variant variants[] = {{"VQF_9D", true}, {"VQF_6D", false}};
  const struct {
    const char *key;
    double Scores::*field;
  } metrics[] = {{"total_rmse_deg", &Scores::total_rmse},
                 {"heading_rmse_deg", &Scores::heading_rmse},
                 {"inclination_rmse_deg", &Scores::inclination_rmse}};

  // One line per trial and variant, narrow enough for Catch's 80 columns: ours/reference per metric, and
  // the original's offline VQF for comparison (not implemented here).
  std::ostringstream table;
  char buf[256];
  table << "trial  ours/ref (deg): total, heading, inclination | offline VQF ref\n";
  double worst = 0.0, sum_ours = 0.0, sum_ref = 0.0;
  std::string worst_at;
  std::size_t scored = 0;
  for (const std::string &t : trials) {
    const YAML::Node ref_t = dev()["trials"][t];
    INFO(t);
    CHECK(ref_t.IsDefined());  // every trial present must have its reference values
    if (!ref_t.IsDefined()) continue;
    const Recording &r = trial(t);
    for (const Variant &v : variants) {
      INFO(v.key);
      const YAML::Node ref_v = ref_t[v.key];
      CHECK(ref_v.IsDefined());
      if (!ref_v.IsDefined()) continue;
      const Scores s = run_vqf(v.mag ? r : without_mag(r));
      std::snprintf(buf, sizeof buf, "%-3s%s", t.substr(0, 2).c_str(), v.key + 4);  // "01 9D"
      table << buf;
      for (const auto &m : metrics) {
        const double ours = s.*m.field, want = ref_v[m.key].as<double>();
        INFO(m.key << ": ours " << ours << " reference " << want);
        CHECK(ours == Approx(want).margin(tol));
        if (std::fabs(ours - want) >= worst) {
          worst = std::fabs(ours - want);
          worst_at = t.substr(0, 2) + " " + (v.key + 4) + " " + m.key;
        }
        std::snprintf(buf, sizeof buf, " %6.3f/%6.3f%c", ours, want, std::fabs(ours - want) > tol ? '*' : ' ');
        table << buf;
      }
      if (v.mag) {
        sum_ours += s.total_rmse;
        sum_ref += ref_v["total_rmse_deg"].as<double>();
        ++scored;
      }
      const YAML::Node off = ref_t[std::string("offline") + v.key];
      if (off.IsDefined()) {
        std::snprintf(buf, sizeof buf, "| %.2f/%.2f/%.2f", off["total_rmse_deg"].as<double>(),
                      off["heading_rmse_deg"].as<double>(), off["inclination_rmse_deg"].as<double>());
        table << buf;
      }
      table << "\n";
    }
  }
  if (scored > 0) {
    std::snprintf(buf, sizeof buf, "%zu trials; 9D mean total %.3f (ref %.3f); largest difference %.4f (", scored,
                  sum_ours / static_cast<double>(scored), sum_ref / static_cast<double>(scored), worst);
    table << buf << worst_at << "); * = beyond " << tol;
  }
  SUCCEED(table.str());
}
