// The smartphone benchmark reproduced: configs/tyrex/benchmark*.yaml against the reference pipeline's scores,
// cell by cell. On the development set (84 recordings of two users, tools/dev-datasets.sh unpacks it, with
// tyrex-dev/reference_scores.csv) when it is there, else on the six unpacked recordings (tyrex/
// reference_scores.csv). The reference is an independent re-implementation of the authors' pipeline that
// matches their published overall numbers to about 0.05°.
#include "support.hpp"

#include <attitude/experiment/graph.hpp>
#include <attitude/io/table_writer.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/runner/runner.hpp>
#include <attitude/smartphone/pipeline.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <sstream>

using namespace attitude;

namespace {

struct RefRow {
  double qad, yaw, pitch, roll;
  std::size_t grid;
};

// The recordings the benchmark runs on and the reference scores of exactly those.
struct Benchmark {
  std::string root, reference_csv;
  std::size_t recordings = 0;
};

const Benchmark &benchmark() {
  static const Benchmark b = [] {
    Benchmark x;
    if (const std::string dev = test::tyrex_dev(); !dev.empty()) {
      x = {dev, test::dataset_file("tyrex-dev/reference_scores.csv"), 84};
    } else {
      x = {test::dataset_file("tyrex"), test::dataset_file("tyrex/reference_scores.csv"), 6};
      WARN("the development set is not unpacked (tools/dev-datasets.sh): the benchmark tests run on the six "
           "recordings of " << x.root);
    }
    return x;
  }();
  return b;
}

// reference_scores.csv: key (recording, algorithm, rate, calibration) -> scores. The algorithm names are
// quoted where they contain commas.
const std::map<std::string, RefRow> &reference() {
  static const std::map<std::string, RefRow> out = [] {
    std::map<std::string, RefRow> m;
    std::istringstream in(read_file(benchmark().reference_csv));
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      const std::vector<std::string> f = test::csv_fields(line);
      if (f.size() != 14) continue;
      m[f[0] + "|" + f[6] + "|" + f[7] + "|" + f[8]] = {std::stod(f[9]), std::stod(f[10]), std::stod(f[11]),
                                                         std::stod(f[12]), std::stoul(f[13])};
    }
    return m;
  }();
  return out;
}

// The benchmark's names for the graph's filter labels.
const std::map<std::string, std::string> &algorithm_names() {
  static const std::map<std::string, std::string> n = {
      {"Madgwick", "Madgwick"},       {"Mahony", "Mahony"},
      {"Fourati", "Fourati"},         {"Ekf", "Ekf"},
      {"Choukroun", "Choukroun"},     {"Renaudin", "Renaudin"},
      {"MichelEkfF", "MichelEkfExtmagWtRep"}, {"MichelObsF", "MichelObsExtmagWtRep"},
      {"OS", "OS(code convention qM2T*q)"}};
  return n;
}

// Runs a graph: `base` (a config of configs/tyrex) with `extra` YAML lines appended (vars, filters).
RunSummary run_variant(const std::string &base, const std::string &name, const std::string &extra) {
  setenv("ATTITUDE_DATASETS", test::datasets().c_str(), 1);
  setenv("TYREX_ROOT", benchmark().root.c_str(), 1);
  return test::run_graph_text(name, "base: " + test::source_dir() + "/configs/tyrex/" + base + "\nexperiment: " +
                                        name + "\n" + extra);
}

struct Comparison {
  std::size_t cells = 0, within = 0;
  double worst = 0;
  std::string worst_where;
  std::ostringstream outside;  // the cells beyond the tolerance
};

// Every job of `s` against its reference row (algorithm, rate, calibration): QAD, yaw, pitch and roll.
void compare(const RunSummary &s, const std::string &rate, const std::string &calibration, double tolerance,
             Comparison &c) {
  for (const JobResult &j : s.jobs) {
    INFO(j.filter_label << " on " << j.recording << ": " << j.error);
    REQUIRE(j.ok);
    const std::string algo = algorithm_names().at(j.filter_label);
    const std::string cal = j.filter_label == "OS" ? "osR/osR/osR" : calibration;
    const auto it = reference().find(j.recording + "|" + algo + "|" + rate + "|" + cal);
    REQUIRE(it != reference().end());
    const RefRow &r = it->second;
    const double ours[4] = {j.scores.qad_mean, j.scores.yaw_mean, j.scores.pitch_mean, j.scores.roll_mean};
    const double theirs[4] = {r.qad, r.yaw, r.pitch, r.roll};
    const char *what[4] = {"qad", "yaw", "pitch", "roll"};
    for (int k = 0; k < 4; ++k) {
      const double d = std::fabs(ours[k] - theirs[k]);
      ++c.cells;
      if (d <= tolerance) ++c.within;
      else c.outside << j.filter_label << " " << j.recording << " " << what[k] << ": " << ours[k] << " against " << theirs[k] << "\n";
      if (!(d <= c.worst)) {
        c.worst = d;
        c.worst_where = j.filter_label + " " + j.recording + " " + what[k];
      }
    }
  }
}

std::string filters_of(const std::vector<std::string> &labels) {
  // The filter entries of configs/tyrex/benchmark.yaml with these labels (kept equal to it), as a YAML list.
  static const std::map<std::string, std::string> spec = {
      {"Madgwick", "{plugin: madgwick, name: Madgwick, params: {beta: 0.08, zeta: 0}}"},
      {"Mahony", "{plugin: mahony, name: Mahony, params: {kp: 1, ki: 0, k_acc: 1, k_mag: 1}}"},
      {"Fourati", "{plugin: fourati, name: Fourati, params: {beta_mode: constant, beta: 0.3, k_acc: 2, k_mag: 1}}"},
      {"Ekf", "{plugin: ekf, name: Ekf, params: {propagation: first_order_raw}}"},
      {"Choukroun", "{plugin: choukroun, name: Choukroun}"},
      {"MichelEkfF", "{plugin: ekf, name: MichelEkfF, params: {propagation: first_order_raw}, gate: {threshold_uT: 15, "
                     "wait_s: 2, replay_s: 3, buffer: after, repeat_oldest: true, replay_overwrites_current: true}}"},
      {"MichelObsF", "{plugin: fourati, name: MichelObsF, params: {beta_mode: constant, beta: 0.3, k_acc: 2, k_mag: 1}, "
                     "gate: {threshold_uT: 15, wait_s: 2, replay_s: 3, buffer: before, replay_params: {beta: 2}}}"}};
  std::string out = "filters:\n";
  for (const std::string &l : labels) out += "  - " + spec.at(l) + "\n";
  return out;
}

void require_every_recording(const RunSummary &s) {
  INFO([&] {
    std::string p;
    for (const auto &x : s.problems) p += x + "\n";
    return p;
  }());
  REQUIRE(s.problems.empty());
  REQUIRE(s.recordings.size() == benchmark().recordings);
}

}  // namespace

// At 100 Hz with own calibration: every filter of the authors' benchmark, their two gated filters and the
// OS attitude within 0.1° of the reference in QAD, yaw, pitch and roll, on every recording. (The OS row of
// the reference is computed on the osR streams; the OS quaternion does not depend on the calibration.)
TEST_CASE("the smartphone benchmark matches the reference on every recording at 100 Hz", "[tyrex][benchmark]") {
  const RunSummary s = run_variant("benchmark.yaml", "tyrex-100", "");
  require_every_recording(s);
  Comparison c;
  compare(s, "100", "own/own/own", 0.1, c);
  INFO(c.outside.str());
  CHECK(c.cells == 4 * 9 * benchmark().recordings);
  CHECK(c.within == c.cells);
  INFO("worst " << c.worst << " (" << c.worst_where << ")");
  CHECK(c.worst <= 0.1);
}

// 40 Hz (the sensors held onto a coarser grid; dt = 1/rate): the filters the reference scored at that rate,
// every cell. (MichelEkfF's yaw on Guillaume_iPhone4S_Dist_BackPocket was 0.113° off while the gate's timers
// used exact steps; with the reference's steps, Recording::step_s, it agrees.)
TEST_CASE("the smartphone benchmark matches the reference on every recording at 40 Hz", "[tyrex][benchmark]") {
  const std::string filters = filters_of({"Madgwick", "Mahony", "Fourati", "Ekf", "MichelEkfF", "MichelObsF"});
  const RunSummary s = run_variant("benchmark.yaml", "tyrex-40", "vars: {RATE: \"40\"}\n" + filters);
  require_every_recording(s);
  Comparison c;
  compare(s, "40", "own/own/own", 0.1, c);
  INFO(c.outside.str());
  CHECK(c.cells == 4 * 6 * benchmark().recordings);
  CHECK(c.within == c.cells);
  INFO("worst " << c.worst << " (" << c.worst_where << ")");
  CHECK(c.worst <= 0.1);
}

// 10 and 2 Hz. The per-recording differences these rates had (Madgwick's up to 0.35° at 10 Hz and 4.4° at
// 2 Hz, every filter) were the bad-frame mask: the reference's (interpNoValues) drops, for every bad mocap
// frame, the next grid sample however far, and keeps the window's last sample; the tyrex input now builds
// that mask (build_tyrex_recording). The gated filters' wait (2 s) and FIFO (3 s) compare sums of dt with the
// bounds, ties at 10 and 2 Hz which the reference breaks by its dt's rounding (the differences of its grid on
// the mocap clock, (first + tau) + k / f) and its per-entry age sums; the gate now takes those steps
// (Recording::step_s, run_gated): MichelEkfF 72 -> 81 (10 Hz) and 77 -> 83 (2 Hz), MichelObsF 82 -> 83 and
// 82 -> 84. What is left, measured:
//  * (Closed) 10 Hz, Guillaume_iPhone5_Dist_Swinging: the reference scores one sample (119.86 s) against its
//    slerp with a lost frame's [0 0 0 0], the good neighbour scaled by sin((1 - u) pi / 2), and takes the QAD
//    of that shorter quaternion (Euler angles normalised). Left out, it cost 0.100-0.105 deg of that
//    recording's QAD, every filter; scored so (lost_frames: as_reference, Recording::truth_norm), every
//    filter's four scores equal the reference's to its four printed decimals: 83 -> 84 at 10 Hz.
//  * (Closed) MichelEkfF at 10 Hz on Guillaume_iPhone4S_Dist_Swinging (yaw 0.58°) and _Phoning (0.16°), at
//    2 Hz on Guillaume_Nexus5_Dist_BackPocket (QAD 0.90°, yaw 0.78°): the EKF variant's replay. Each buffered
//    sample is now replayed with the step it first got, from the restored state's time (the repeated oldest
//    one got two periods when it was buffered before an earlier replay), and with the data its step used (the
//    entry of a replay's current sample holds the last replayed sample's data, as the reference's FIFO);
//    MichelEkfF 81 -> 83 (10 Hz), 83 -> 84 (2 Hz), 100 and 40 Hz still 84.
// Asserted: every filter's mean over the recordings, and the per-recording agreement (all four scores within
// 0.1°) on every recording, as at 100 Hz (before the mask 77, 70, 73, 79, 69, 78 at 10 Hz and 22, 27, 25, 27,
// 29, 26 at 2 Hz).
TEST_CASE("the smartphone benchmark at 10 and 2 Hz: the reference's means, and every recording within 0.1 deg",
          "[tyrex][benchmark]") {
  if (benchmark().recordings != 84) {
    WARN("the mean bounds are the development set's: skipped on the six recordings");
    return;
  }
  const std::vector<std::string> labels = {"Madgwick", "Mahony", "Fourati", "Ekf", "MichelEkfF", "MichelObsF"};
  // |mean - reference mean| over the 84, deg: measured at most 0.002 for the ungated filters and 0.02
  // (10 Hz) and 0.032 (2 Hz) for MichelEkfF, 0.001 and 0.000 since its replay takes the steps and data each
  // sample first got.
  const std::map<std::string, double> mean_bound = {{"10", 0.03}, {"2", 0.05}};
  for (const std::string rate : {"10", "2"}) {
    SECTION(rate + " Hz") {
      const RunSummary s = run_variant("benchmark.yaml", "tyrex-" + rate, "vars: {RATE: \"" + rate + "\"}\n" + filters_of(labels));
      require_every_recording(s);
      for (const std::string &label : labels) {
        INFO(label << " at " << rate << " Hz");
        double ours = 0, theirs = 0;
        std::size_t n = 0, within = 0;
        for (const JobResult &j : s.jobs) {
          if (j.filter_label != label) continue;
          REQUIRE(j.ok);
          const RefRow &r = reference().at(j.recording + "|" + algorithm_names().at(label) + "|" + rate + "|own/own/own");
          ours += j.scores.qad_mean;
          theirs += r.qad;
          ++n;
          within += std::fabs(j.scores.qad_mean - r.qad) <= 0.1 && std::fabs(j.scores.yaw_mean - r.yaw) <= 0.1 &&
                    std::fabs(j.scores.pitch_mean - r.pitch) <= 0.1 && std::fabs(j.scores.roll_mean - r.roll) <= 0.1;
        }
        REQUIRE(n == 84);
        const double count = static_cast<double>(n);
        INFO("mean " << ours / count << " against " << theirs / count << "; " << within << " of 84 within 0.1");
        CHECK(std::fabs(ours - theirs) / count <= mean_bound.at(rate));
        CHECK(within == n);
      }
    }
  }
}

// Raw sensors (no calibration) at 100 Hz: the filters the reference scored so, every cell. (Their errors are
// 77-99° on average: the raw magnetometer's hard iron dominates.)
TEST_CASE("the smartphone benchmark matches the reference on every recording with raw sensors", "[tyrex][benchmark]") {
  const RunSummary s = run_variant("benchmark.yaml", "tyrex-raw",
                                   "vars: {CALIBRATION: raw}\n" + filters_of({"Madgwick", "Mahony", "Ekf", "Choukroun"}));
  require_every_recording(s);
  Comparison c;
  compare(s, "100", "raw/raw/raw", 0.1, c);
  INFO(c.outside.str());
  CHECK(c.cells == 4 * 4 * benchmark().recordings);
  INFO("worst " << c.worst << " (" << c.worst_where << ")");
  CHECK(c.worst <= 0.1);
}

// The OS attitude's two other references: the true-north correction and none, rows of the reference.
TEST_CASE("the OS attitude in each reference convention matches the reference", "[tyrex][benchmark]") {
  for (const auto &[convention, algo] : std::vector<std::pair<std::string, std::string>>{
           {"true-north", "OS(qT2M*q, diagnostic)"}, {"none", "OS(no declination, diagnostic)"}}) {
    const RunSummary s = run_variant("benchmark.yaml", "os-" + convention,
                                     "vars: {OS_REFERENCE: " + convention + ", CALIBRATION: os-else-raw}\n"
                                     "filters: [{plugin: os, name: OS}]\n");
    require_every_recording(s);
    std::size_t within = 0;
    for (const JobResult &j : s.jobs) {
      INFO(convention << " on " << j.recording);
      const auto it = reference().find(j.recording + "|" + algo + "|100|osR/osR/osR");
      REQUIRE(it != reference().end());
      const bool ok = std::fabs(j.scores.qad_mean - it->second.qad) <= 0.1 &&
                      std::fabs(j.scores.yaw_mean - it->second.yaw) <= 0.1 &&
                      std::fabs(j.scores.pitch_mean - it->second.pitch) <= 0.1 &&
                      std::fabs(j.scores.roll_mean - it->second.roll) <= 0.1;
      CHECK(ok);
      within += ok;
    }
    CHECK(within == benchmark().recordings);
  }
}

// The grid: from the latest first timestamp to the earliest last one at 100 Hz, as many samples as the
// reference counted on each recording.
TEST_CASE("the 100 Hz grid has the reference's number of samples on every recording", "[tyrex][benchmark]") {
  TyrexOptions o;
  o.root = benchmark().root;
  o.wmm_folder = test::dataset_file("wmm");
  o.acc = o.gyr = o.mag = CalibrationChoice::raw;
  o.gaps = TyrexOptions::Gaps::hold;
  std::vector<std::string> notices;
  TyrexCalibrationCache cache;
  const auto entries = tyrex_selection(o, notices);
  REQUIRE(entries.size() == benchmark().recordings);
  for (const auto &e : entries) {
    INFO(e.recording);
    const Recording r = build_tyrex_recording(o, e, cache);
    const auto it = reference().find(e.recording + "|Madgwick|100|own/own/own");
    REQUIRE(it != reference().end());
    CHECK(r.size() == it->second.grid);
    CHECK(r.info.at("grid_samples") == std::to_string(it->second.grid));
  }
}

// The held-reading flags (ATT_S_*_HELD) of the grid with gaps: hold: a flagged sensor repeats the previous
// sample's reading bitwise, and on every recording the stretches held for 0.2 s or more (robust's held_after)
// are exactly those whose reading repeats bitwise for 0.2 s or more, the test robust applied before the flags.
TEST_CASE("held readings are flagged exactly where the grid repeats a sensor's reading", "[tyrex][benchmark]") {
  TyrexOptions o;
  o.root = benchmark().root;
  o.wmm_folder = test::dataset_file("wmm");
  o.gaps = TyrexOptions::Gaps::hold;
  std::vector<std::string> notices;
  TyrexCalibrationCache cache;
  const auto entries = tyrex_selection(o, notices);
  REQUIRE(entries.size() == benchmark().recordings);
  struct Sensor {
    uint32_t bit, held;
    att_vec3 att_sample::*v;
  };
  const Sensor sensors[] = {{ATT_S_GYRO, ATT_S_GYRO_HELD, &att_sample::gyro},
                            {ATT_S_ACCEL, ATT_S_ACCEL_HELD, &att_sample::accel},
                            {ATT_S_MAG, ATT_S_MAG_HELD, &att_sample::mag}};
  std::size_t flagged_total = 0, long_runs = 0;
  for (const auto &e : entries) {
    INFO(e.recording);
    const Recording r = build_tyrex_recording(o, e, cache);
    for (const Sensor &s : sensors) {
      double flagged_for = 0, repeated_for = 0;
      std::size_t wrong_flag = 0, disagree = 0;
      for (std::size_t k = 1; k < r.samples.size(); ++k) {
        const att_sample &a = r.samples[k], &b = r.samples[k - 1];
        if (!(a.valid & s.bit)) continue;
        const double dt = 1e-9 * static_cast<double>(a.t_ns - b.t_ns);
        const bool same = (b.valid & s.bit) && std::memcmp(&(a.*s.v), &(b.*s.v), sizeof(att_vec3)) == 0;
        const bool flagged = (a.valid & s.held) != 0;
        wrong_flag += flagged && !same;
        flagged_total += flagged;
        flagged_for = flagged ? flagged_for + dt : 0.0;
        repeated_for = same ? repeated_for + dt : 0.0;
        const bool long_flagged = flagged_for >= 0.2 - 1e-9, long_repeated = repeated_for >= 0.2 - 1e-9;
        disagree += long_flagged != long_repeated;
        long_runs += long_flagged;
      }
      CHECK(wrong_flag == 0);
      CHECK(disagree == 0);
    }
  }
  CHECK(flagged_total > 0);
  if (benchmark().recordings == 84) CHECK(long_runs > 0);  // the dev set's gaps: something to agree on
}
