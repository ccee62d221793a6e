// Real-data regression on the three BROAD trials (shared datasets).
#include "support.hpp"

#include <attitude/core/metrics.hpp>
#include <attitude/io/broad.hpp>

#include <catch2/catch.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

using namespace attitude;
using namespace attitude::test;

namespace {

const char *kTrials[] = {"01_undisturbed_slow_rotation_A", "21_undisturbed_fast_combined", "28_disturbed_stationary_magnet_A"};

const Recording &trial(const std::string &name) {
  static std::map<std::string, Recording> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, read_broad(dataset_file("broad/mat/" + name + ".mat"))).first;
  return it->second;
}

// baselines_reference.json: results.<trial>.<algorithm>.<metric>
double reference(const std::string &t, const std::string &algo, const std::string &metric) {
  static const YAML::Node ref = YAML::LoadFile(dataset_file("broad/baselines_reference.json"));
  return ref["results"][t][algo][metric].as<double>();
}

Scores run_on(const std::string &id, const std::map<std::string, double> &params, const Recording &r,
              const std::map<std::string, std::vector<double>> &extra = {}) {
  FilterInstance f = make_filter(id, params);
  for (const auto &[k, v] : extra) f.set_param(k, v);
  const auto est = run_filter(f, r);
  return score(est, r.truth, r.score_mask);
}

}  // namespace

TEST_CASE("BROAD .mat reader: sizes, rate, movement mask and NaN ground truth as documented", "[broad][reader]") {
  const Recording &r = trial("01_undisturbed_slow_rotation_A");
  CHECK(r.size() == 56940);
  CHECK(r.rate_hz == Approx(2000.0 / 7.0).epsilon(1e-12));
  CHECK(r.samples[1].t_ns == 3500000);
  std::size_t moving = 0, nan_rows = 0, nan_moving = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    moving += r.score_mask[i];
    const bool nan = !is_finite(r.truth[i]);
    nan_rows += nan;
    nan_moving += nan && r.score_mask[i];
  }
  // The folder's README / meta.json: 36,007 movement samples, 162 NaN rows of which 152 in movement.
  CHECK(moving == 36007);
  CHECK(nan_rows == 162);
  CHECK(nan_moving == 152);
  CHECK(r.score_mask[9655] == 0);
  CHECK(r.score_mask[9656] == 1);
  CHECK(r.score_mask[45662] == 1);
  CHECK(r.score_mask[45663] == 0);
}

TEST_CASE("BROAD CSV copy reads to the same recording as the .mat file", "[broad][reader]") {
  const Recording &m = trial("01_undisturbed_slow_rotation_A");
  const Recording c = read_broad(dataset_file("broad/01_undisturbed_slow_rotation_A.csv"));
  REQUIRE(c.size() == m.size());
  CHECK(c.score_mask == m.score_mask);
  double worst = 0;  // the CSV keeps 10 significant digits
  for (std::size_t i = 0; i < c.size(); i += 97) {
    worst = std::max(worst, std::fabs(c.samples[i].gyro.x - m.samples[i].gyro.x));
    worst = std::max(worst, std::fabs(c.samples[i].mag.z - m.samples[i].mag.z) / 50.0);
    CHECK(c.samples[i].t_ns == m.samples[i].t_ns);
  }
  CHECK(worst < 1e-8);
}

// BROAD's published Madgwick numbers come from the widely copied C code (NWU axes, half-size magnetic
// reference). With those two options our Madgwick is that algorithm, so it reproduces the reference
// to rounding on every trial; the default (textbook, full size) stays within 1° on trial 01.
TEST_CASE("madgwick reproduces BROAD's reference values", "[broad][madgwick]") {
  for (const char *t : kTrials) {
    INFO(t);
    const Scores s = run_on("madgwick", {{"beta", 0.12}, {"zeta", 0.0}}, trial(t),
                            {{"mag_reference_scale", {1.0}}, {"gradient_frame", {1.0}}});
    CHECK(s.total_rmse == Approx(reference(t, "Madgwick_9D_b0.12", "total_rmse_deg")).margin(0.0006));
    CHECK(s.heading_rmse == Approx(reference(t, "Madgwick_9D_b0.12", "heading_rmse_deg")).margin(0.0006));
    CHECK(s.inclination_rmse == Approx(reference(t, "Madgwick_9D_b0.12", "inclination_rmse_deg")).margin(0.0006));
  }
  const char *t01 = kTrials[0];
  const Scores s = run_on("madgwick", {{"beta", 0.12}, {"zeta", 0.0}}, trial(t01));
  INFO("textbook Madgwick on trial 01: " << s.total_rmse << " deg");
  CHECK(std::fabs(s.total_rmse - reference(t01, "Madgwick_9D_b0.12", "total_rmse_deg")) < 1.0);
}

// Mahony at BROAD's TAGP (kp 0.74, ki 0.0012, field reference re-measured each sample as in the C code).
// The cross-product filter does not depend on the axes it is written in; it matches the reference on the
// fast and the magnet trial to 0.1°, on trial 01 to 0.35° (the reference is 3.42°, this filter 3.08°: an
// independent float and double re-statement of the C code's equations gives 3.08° too, so the difference
// lies in how the reference was run, not in the equations).
TEST_CASE("mahony matches BROAD's reference values", "[broad][mahony]") {
  const double tol[] = {0.4, 0.1, 0.1};
  for (int i = 0; i < 3; ++i) {
    const char *t = kTrials[i];
    INFO(t);
    const Scores s = run_on("mahony", {{"kp", 0.74}, {"ki", 0.0012}}, trial(t), {{"mag_reference", {1.0}}});
    CHECK(s.total_rmse == Approx(reference(t, "Mahony_9D_Kp0.74_Ki0.0012", "total_rmse_deg")).margin(tol[i]));
    CHECK(s.inclination_rmse == Approx(reference(t, "Mahony_9D_Kp0.74_Ki0.0012", "inclination_rmse_deg")).margin(tol[i]));
  }
}

// TRIAD keeps gravity exact, so its inclination error at each sample is exactly the angle between the
// measured specific force and the true up direction in the body frame: the external acceleration's tilt.
TEST_CASE("triad's inclination error is the accelerometer's own tilt error", "[broad][triad]") {
  for (const char *t : kTrials) {
    INFO(t);
    const Recording &r = trial(t);
    const Scores s = run_on("triad", {}, r);
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (!r.score_mask[i] || !is_finite(r.truth[i])) continue;
      const Vec3 up_body = r.truth[i].conjugate() * Vec3::UnitZ();
      const double a = std::acos(std::clamp(to_vec(r.samples[i].accel).normalized().dot(up_body), -1.0, 1.0)) * kDeg;
      sum += a * a;
      ++n;
    }
    CHECK(s.n == n);
    CHECK(s.inclination_rmse == Approx(std::sqrt(sum / static_cast<double>(n))).epsilon(1e-9));
  }
}

// Every filter on every trial with its default parameters: finite output at every sample, and a filter
// that has not lost track: with a magnetometer, total RMSE below 90° (unrelated attitudes differ by 126.5°
// on average; without one the heading is arbitrary), and for
// the 6-D filters an inclination below the accelerometer's own tilt error (TRIAD's), which a gyro-aided
// filter averages down. Pure gyro integration drifts at the raw gyro bias: its error is bounded by the
// bias measured over the first 20 s of rest times the time elapsed (plus 2°).
TEST_CASE("every filter runs every BROAD trial with finite output and bounded error", "[broad]") {
  for (const char *t : kTrials) {
    const Recording &r = trial(t);
    const Scores triad = run_on("triad", {}, r);
    Vec3 bias = Vec3::Zero();
    const auto n_rest = static_cast<std::size_t>(20 * r.rate_hz);
    for (std::size_t i = 0; i < n_rest; ++i) bias += to_vec(r.samples[i].gyro) / static_cast<double>(n_rest);
    for (const auto &f : plugins().filters()) {
      const std::string id = f.desc->id;
      INFO(id << " on " << t);
      if (f.desc->capabilities & ATT_CAP_USES_DEVICE_ATTITUDE) continue;  // BROAD has no device attitude to replay
      FilterInstance inst(f);
      std::vector<att_output> outs;
      const auto est = run_filter(inst, r, nullptr, &outs);
      std::size_t with_attitude = 0;
      for (const auto &o : outs) with_attitude += (o.valid & ATT_O_ATTITUDE) ? 1 : 0;
      CHECK(with_attitude == outs.size());
      const Scores s = score(est, r.truth, r.score_mask);
      REQUIRE(std::isfinite(s.total_rmse));
      if (f.desc->capabilities & ATT_CAP_USES_MAG) CHECK(s.total_rmse < 90.0);
      if (id == "gyro") {
        const double t_end = static_cast<double>(r.samples.back().t_ns) * 1e-9;
        CHECK(s.total_rmse < bias.norm() * t_end * kDeg + 2.0);
      } else if (!(f.desc->capabilities & ATT_CAP_USES_MAG)) {
        CHECK(s.inclination_rmse < triad.inclination_rmse);
      }
    }
  }
}

// The main job's filters (configs/broad.yaml, BROAD's TAGP parameters): the textbook Madgwick may differ
// from the copied code's numbers but is no worse than them by more than 1°, on every trial.
TEST_CASE("the main job's madgwick stays within 1 degree of the published value or better", "[broad]") {
  for (const char *t : kTrials) {
    INFO(t);
    const Scores s = run_on("madgwick", {{"beta", 0.12}, {"zeta", 0.0}}, trial(t));
    CHECK(s.total_rmse < reference(t, "Madgwick_9D_b0.12", "total_rmse_deg") + 1.0);
  }
}
