// mekf and robust (plugins/mekf, plugins/robust, both built on plugins/shared/attitude/error_state_core.hpp)
// pinned bitwise: a 64-bit FNV-1a hash of every output (attitude, gyro bias, covariance, status and valid bits
// of every sample) on deterministic input, recorded with the code as it was before the shared core and the
// cost work (git 1988417); robust's synthetic 9-axis and BROAD hashes re-recorded when mag_delay_every's default
// became 0.02 s (issue 13 part 6: the latency estimator evaluates a window at most every 20 ms; the 6-axis and
// fixed-latency cases, where the estimator does not run, are those of 1988417); robust's cases run with
// update_every 0 (unchanged hashes) and again at the defaults (update_every 0.02 s, recorded when it became the
// default: the measurement updates at most every 20 ms on the samples folded in). A refactoring or a speed-up that
// changes one bit of one output fails here; a change meant to change results must say so and re-record the hashes (the
// failure message prints the new ones).
//
// Inputs: a synthetic minute (rotation about changing axes, rests, noise, a gyro bias, an external
// acceleration and a magnet near the device, so that the zero-rate update, the accelerometer's inflation and
// the magnetometer's gates all take part), in ENU, in NED and in 6-axis mode, with parameter variants that
// switch on other code paths (optimal gain, innovation gate, additive inflation; confirmation bins, dip gate,
// fixed latency, rate inflation); and the BROAD trial shipped in datasets/broad/ (56,940 samples of a real
// IMU at 286 Hz, where robust's latency estimator runs). The same hashes come from gcc -O3 and clang -O1.
#include <attitude/core/synthetic.hpp>
#include <attitude/io/broad.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>

#include "support.hpp"

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Fnv {
  uint64_t h = 14695981039346656037ull;
  void add(const void *p, std::size_t n) {
    const auto *b = static_cast<const unsigned char *>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  }
  void add(double v) { add(&v, sizeof v); }
};

uint64_t hash_outputs(const std::vector<att_output> &outs) {
  Fnv f;
  for (const att_output &o : outs) {
    for (double v : {o.q.w, o.q.x, o.q.y, o.q.z, o.gyro_bias.x, o.gyro_bias.y, o.gyro_bias.z}) f.add(v);
    for (double v : o.cov) f.add(v);
    f.add(&o.status, sizeof o.status);
    f.add(&o.valid, sizeof o.valid);
  }
  return f.h;
}

// One synthetic minute at 100 Hz: slow and fast rotations about changing axes with rests between them
// (zero-rate updates), noise, a gyro bias, an external acceleration during the fast part and a magnet near
// the device between 6 and 12 s.
const Recording &synthetic() {
  static const Recording r = [] {
    SyntheticSpec s;
    s.rate_hz = 100.0;
    s.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
    s.segments = {{3.0, Vec3::Zero()},          {4.0, Vec3(0.3, -0.2, 0.8)}, {2.0, Vec3::Zero()},
                  {5.0, Vec3(-1.5, 0.4, 2.5)},  {3.0, Vec3(0.0, 0.0, 0.0)},  {6.0, Vec3(0.8, 1.2, -0.6)},
                  {4.0, Vec3::Zero()},          {8.0, Vec3(0.1, -0.1, 3.0)}, {5.0, Vec3::Zero()},
                  {10.0, Vec3(-0.4, 0.9, 1.1)}, {10.0, Vec3::Zero()}};
    s.gyro_noise = 0.004;
    s.accel_noise = 0.05;
    s.mag_noise = 0.4;
    s.gyro_bias = Vec3(0.01, -0.02, 0.015);
    s.external_accel = [](double t) {
      return (t > 14.0 && t < 20.0) ? Vec3(2.0 * std::sin(2 * kPi * 1.5 * t), 1.5 * std::cos(2 * kPi * 0.9 * t), 0.5)
                                    : Vec3::Zero();
    };
    s.mag_disturbance = magnet_near_static_device;
    s.seed = 13;
    return synthesize(s);
  }();
  return r;
}

const Recording &broad_trial() {
  static const Recording r = read_broad(source_dir() + "/datasets/broad/01_undisturbed_slow_rotation_A.mat");
  return r;
}

struct Case {
  std::string name, plugin;
  std::map<std::string, double> params;
  uint32_t frame;
  bool broad;
  uint64_t expect;
};

std::string hex(uint64_t h) {
  std::ostringstream s;
  s << "0x" << std::hex << std::setw(16) << std::setfill('0') << h << "ull";
  return s.str();
}

// The hashes are GCC's (the Release build, where tools/bootstrap.sh test runs these cases); the sanitizer
// build (Clang -O1 with AddressSanitizer and UndefinedBehaviorSanitizer) rounds Eigen's kernels differently
// and gives other hashes (measured: every case), so there they are not asserted.
void check_cases(const std::vector<Case> &cases) {
#if defined(__clang__)
  WARN("not asserted in a Clang build: the pinned hashes are GCC's (" << cases.size() << " cases)");
  return;
#endif
  std::ostringstream measured;
  for (const Case &c : cases) {
    FilterInstance f = make_filter(c.plugin, c.params, c.frame);
    std::vector<att_output> outs;
    run_filter(f, c.broad ? broad_trial() : synthetic(), nullptr, &outs);
    const uint64_t h = hash_outputs(outs);
    measured << c.name << ": " << hex(h) << "\n";
    INFO(c.name << ": measured " << hex(h) << ", pinned " << hex(c.expect));
    CHECK(h == c.expect);
  }
  INFO("measured:\n" << measured.str());
  SUCCEED(measured.str());
}

}  // namespace

TEST_CASE("mekf's outputs are bitwise those recorded before the shared error-state core", "[mekf][pinned]") {
  // Recorded with acc_noise 0.5 m/s², the default of the time (now 1, chosen by cross-validation).
  // clang-format off
  check_cases({
    {"mekf synthetic ENU", "mekf", {{"acc_noise", 0.5}}, ATT_FRAME_ENU, false, 0x79b9e90ef2e09a3aull},
    {"mekf synthetic NED", "mekf", {{"acc_noise", 0.5}}, ATT_FRAME_NED, false, 0xc94f253e8c8ee322ull},
    {"mekf synthetic 6axis", "mekf", {{"mode", 1.0}, {"acc_noise", 0.5}}, ATT_FRAME_ENU, false, 0xcffddcf24209f6e4ull},
    {"mekf synthetic optimal gain, gate, additive", "mekf",
     {{"mag_heading_only", 0.0}, {"mag_gate", 3.0}, {"acc_inflation_model", 1.0}, {"acc_lowpass", 0.0},
      {"mag_norm_tol", 0.2}, {"mag_dip_tol", 0.2}, {"acc_noise", 0.5}}, ATT_FRAME_ENU, false, 0x619b0e5863fb4620ull},
    {"mekf BROAD 01", "mekf", {{"acc_noise", 0.5}}, ATT_FRAME_ENU, true, 0xb98923fd1180d4d0ull},
  });
  // clang-format on
}

TEST_CASE("robust's outputs are bitwise those recorded before the shared error-state core", "[robust][pinned]") {
  // update_every 0 (the measurement updates at every sample, the default before 0.02 s) and mag_reject_noise 0
  // (no heading random walk while the field is rejected, the default before 0.03): the hashes of the code
  // before either, unchanged; then update_every 0.02 s with mag_reject_noise 0, recorded when update_every
  // became a default; then mag_reject_noise 0.03, recorded when it became a default; then the defaults recorded
  // when the bias became learnt in motion (bias_max_rate 3, tilt_bias_max_rate 1, init_attitude_sigma 0.3,
  // mag_clip 0.4); then the defaults, recorded when the online hard-iron estimate became one (hard_iron_prior
  // 5, with acc_inflation 0.1 and mag_inflation 15). Every case before carries the earlier values (before_bias:
  // bias_max_rate 0.2, init_attitude_sigma 0.1, mag_clip 0.7, the tilt limit, 1 rad/s, then never binds;
  // before_hard_iron: hard_iron_prior 0, acc_inflation 0.5, mag_inflation 25), so that its hash stays the one
  // recorded then.
  const auto before_hard_iron = [](std::map<std::string, double> p) {
    p.insert({{"hard_iron_prior", 0.0}, {"acc_inflation", 0.5}, {"mag_inflation", 25.0}});
    return p;
  };
  const auto before_bias = [&](std::map<std::string, double> p) {
    p.insert({{"bias_max_rate", 0.2}, {"init_attitude_sigma", 0.1}, {"mag_clip", 0.7}});
    return before_hard_iron(p);
  };
  // clang-format off
  check_cases({
    {"robust synthetic ENU", "robust", before_bias({{"update_every", 0.0}, {"mag_reject_noise", 0.0}}), ATT_FRAME_ENU, false, 0x68a1e68bcc958d4full},
    {"robust synthetic NED", "robust", before_bias({{"update_every", 0.0}, {"mag_reject_noise", 0.0}}), ATT_FRAME_NED, false, 0x6b8f537a146f5d1cull},
    {"robust synthetic 6axis", "robust", before_bias({{"mode", 1.0}, {"update_every", 0.0}, {"mag_reject_noise", 0.0}}), ATT_FRAME_ENU, false, 0xc217874197b10e9aull},
    {"robust synthetic confirm, dip gate, fixed latency", "robust",
     before_bias({{"mag_confirm", 1.0}, {"mag_dip_tol", 0.1}, {"mag_delay_auto", 0.0}, {"acc_rate_inflation", 0.01},
      {"mag_rate_inflation", 0.01}, {"update_every", 0.0}, {"mag_reject_noise", 0.0}}), ATT_FRAME_ENU, false, 0xf356829157a23618ull},
    {"robust BROAD 01", "robust", before_bias({{"update_every", 0.0}, {"mag_reject_noise", 0.0}}), ATT_FRAME_ENU, true, 0x4ddccbac73dbfcfeull},
    {"robust synthetic ENU, update_every 0.02", "robust", before_bias({{"mag_reject_noise", 0.0}}), ATT_FRAME_ENU, false, 0x06be8eebdd33b0f7ull},
    {"robust synthetic NED, update_every 0.02", "robust", before_bias({{"mag_reject_noise", 0.0}}), ATT_FRAME_NED, false, 0x5198968f4d1bd93full},
    {"robust synthetic 6axis, update_every 0.02", "robust", before_bias({{"mode", 1.0}, {"mag_reject_noise", 0.0}}), ATT_FRAME_ENU, false, 0x7423faa0fe08e259ull},
    {"robust synthetic confirm, dip gate, fixed latency, update_every 0.02", "robust",
     before_bias({{"mag_confirm", 1.0}, {"mag_dip_tol", 0.1}, {"mag_delay_auto", 0.0}, {"acc_rate_inflation", 0.01},
      {"mag_rate_inflation", 0.01}, {"mag_reject_noise", 0.0}}), ATT_FRAME_ENU, false, 0x8af6ed77cfce2c05ull},
    {"robust BROAD 01, update_every 0.02", "robust", before_bias({{"mag_reject_noise", 0.0}}), ATT_FRAME_ENU, true, 0x725661d50ef93b4bull},
    {"robust synthetic ENU, mag_reject_noise 0.03", "robust", before_bias({}), ATT_FRAME_ENU, false, 0x5bb687340b9d6673ull},
    {"robust synthetic NED, mag_reject_noise 0.03", "robust", before_bias({}), ATT_FRAME_NED, false, 0xcb3aa833b9569f0cull},
    {"robust synthetic ENU, bias learnt in motion", "robust", before_hard_iron({}), ATT_FRAME_ENU, false, 0xe41383fa3476454full},
    {"robust synthetic NED, bias learnt in motion", "robust", before_hard_iron({}), ATT_FRAME_NED, false, 0xaa06b9b1e9033abdull},
    {"robust BROAD 01, bias learnt in motion", "robust", before_hard_iron({}), ATT_FRAME_ENU, true, 0x5edbfd7dec8a7307ull},
    {"robust synthetic ENU, defaults", "robust", {}, ATT_FRAME_ENU, false, 0xac3fe7dedaee31e8ull},
    {"robust synthetic NED, defaults", "robust", {}, ATT_FRAME_NED, false, 0x36e5db998b3afe5bull},
    {"robust BROAD 01, defaults", "robust", {}, ATT_FRAME_ENU, true, 0x6f187d21366b0d14ull},
  });
  // clang-format on
}
