// The smartphone benchmark's readers on the real recordings (../shared/datasets/tyrex): the six recordings,
// all their calibration folders, their ground truth, and the manifest of the full benchmark. Expected
// sample counts and times are the files' own (line counts and first/last time stamps, read off with awk);
// conventions are checked against physics (gravity at rest) and against the independent re-implementation's
// scores in reference_scores.csv.
#include "support.hpp"

#include <attitude/core/path_nocase.hpp>
#include <attitude/smartphone/readers.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

using namespace attitude;
using namespace attitude::test;

namespace {

std::string root() { return dataset_file("tyrex"); }

const std::vector<ManifestEntry> &manifest() {
  static const std::vector<ManifestEntry> m = read_tyrex_manifest(root() + "/manifest.csv");
  return m;
}

const TyrexTrial &trial(const std::string &name) {
  static std::map<std::string, TyrexTrial> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, read_tyrex_trial(root(), find_manifest_entry(manifest(), name))).first;
  return it->second;
}

const char *kRecordings[] = {"Thibaud_Nexus5_NoDist_Texting",    "Thibaud_Nexus5_NoDist_Phoning",
                             "Thibaud_Nexus5_NoDist_Swinging",   "Thibaud_Nexus5_NoDist_BackPocket",
                             "Thibaud_Nexus5_Dist_Texting",      "Thibaud_iPhone5_NoDist_Texting"};

const char *kCalibration[] = {"android/calib_acc_Nexus5_d1", "android/calib_gyr_Nexus5_d1", "android/calib_mag_Nexus5_d1",
                              "android/calib_acc_Nexus5_d2", "android/calib_gyr_Nexus5_d2", "android/calib_mag_Nexus5_d2",
                              "ios/calib_acc_iPhone5_d3",    "ios/calib_gyr_iPhone5_d3",    "ios/calib_mag_iPhone5_d3"};

Vec3 mean(const Vec3Stream &s) {
  Vec3 m = Vec3::Zero();
  for (const Vec3 &v : s.v) m += v;
  return m / static_cast<double>(s.size());
}

// Largest ||q_i - q_{i-1}|| over consecutive finite entries less than 120 deg apart. For those |<q_i, q_{i-1}>|
// > 1/2, so one sign is within 1 and the other beyond sqrt(3): the largest is <= 1 exactly when no sign jump
// is left. (Between entries more than 120 deg apart, a glitch, both signs are more than 1 away; `glitches`
// counts them.)
double max_step(const std::vector<Quat> &q, std::size_t *glitches = nullptr) {
  double worst = 0;
  const Quat *prev = nullptr;
  for (const Quat &c : q) {
    if (!is_finite(c)) continue;
    if (prev) {
      if (qad(c, *prev) < 120.0 / kDeg)
        worst = std::max(worst, (c.coeffs() - prev->coeffs()).norm());
      else if (glitches)
        ++*glitches;
    }
    prev = &c;
  }
  return worst;
}

}  // namespace

TEST_CASE("tyrex manifest: the 126 recordings of the full benchmark", "[tyrex-reader]") {
  const auto &m = manifest();
  REQUIRE(m.size() == 126);
  // README: 3 users x (iPhone 4S, iPhone 5, Nexus 5) x (8 motions without perturbation + 6 with).
  std::map<std::string, int> platform, user, device, motion_undisturbed, motion_disturbed;
  for (const ManifestEntry &e : m) {
    ++platform[platform_name(e.platform)];
    ++user[e.user];
    ++device[e.device];
    ++(e.mag_perturbation ? motion_disturbed : motion_undisturbed)[e.motion];
    CHECK(iequals(e.gt_file, "qualisys/" + e.recording + ".mat"));
  }
  CHECK(platform["android"] == 42);
  CHECK(platform["ios"] == 84);
  CHECK(user.size() == 3);
  CHECK(device == std::map<std::string, int>{{"Nexus5", 42}, {"iPhone4S", 42}, {"iPhone5", 42}});
  CHECK(motion_undisturbed.size() == 8);
  CHECK(motion_disturbed.size() == 6);
  for (const auto &[k, n] : motion_undisturbed) CHECK(n == 9);
  for (const auto &[k, n] : motion_disturbed) CHECK(n == 9);
  // The README's table: calibration sets and hand-listed intervals of the six recordings here.
  CHECK(find_manifest_entry(m, "Thibaud_Nexus5_NoDist_Texting").calib_set == "N5d1");
  CHECK(find_manifest_entry(m, "Thibaud_Nexus5_Dist_Texting").calib_set == "N5d2");
  CHECK(find_manifest_entry(m, "Thibaud_iPhone5_NoDist_Texting").calib_mag == "ios/calib_mag_iPhone5_d3");
  const auto &sw = find_manifest_entry(m, "Thibaud_Nexus5_NoDist_Swinging").bad_intervals;
  REQUIRE(sw.size() == 1);
  CHECK(sw[0].start == 36.8);
  CHECK(sw[0].end == 37.2);
  CHECK(find_manifest_entry(m, "Thibaud_Nexus5_NoDist_Texting").bad_intervals.empty());
  // The folder spelled differently from its .mat (README, docs/benchmark-protocol.md 3.3).
  const ManifestEntry &jakob = find_manifest_entry(m, "Jakob_iPhone4S_NoDist_BackPocket");
  CHECK(jakob.folder == "ios/Jakob_iPhone4S_NoDist_Backpocket");
  CHECK(jakob.gt_file == "qualisys/Jakob_iPhone4S_NoDist_BackPocket.mat");
  // Paths of the six present recordings resolve, also in another letter case.
  CHECK(resolve_path_nocase(root(), "IOS/thibaud_iphone5_nodist_texting") == root() + "/ios/Thibaud_iPhone5_NoDist_Texting");
}

// Line counts and first/last times of the files (wc -l, head -1, tail -1), tau of timeAlignment.txt.
TEST_CASE("tyrex: the six recordings read with the files' sample counts, times and offsets", "[tyrex-reader]") {
  struct Expect {
    const char *name;
    std::size_t acc, gyr, mag, gyr_cal, mag_cal, att;
    double acc_first, acc_last, tau;
  };
  const Expect ex[] = {
      {"Thibaud_Nexus5_NoDist_Texting", 23897, 23823, 5959, 23853, 5958, 24250, 0.153586954, 120.479499339, 0.98},
      {"Thibaud_Nexus5_NoDist_Phoning", 24046, 23987, 5992, 24003, 5992, 24385, 0.147953785, 121.224160805, 0.59},
      {"Thibaud_Nexus5_NoDist_Swinging", 24062, 24014, 5996, 24019, 5996, 24405, 0.151697003, 121.308442368, 0.66},
      {"Thibaud_Nexus5_NoDist_BackPocket", 24884, 24807, 6199, 24836, 6199, 25254, 0.14920194, 125.445075964, 0.39},
      {"Thibaud_Nexus5_Dist_Texting", 24476, 24484, 6123, 24488, 6124, 24943, 0.522078688, 123.763519036, -2.80},
      // iOS: times since boot minus BootTime = 55865.0779; no calibrated gyroscope.
      {"Thibaud_iPhone5_NoDist_Texting", 12523, 11772, 3074, 0, 11732, 11770, 55865.1103 - 55865.0779,
       55989.5155 - 55865.0779, -0.79},
  };
  for (const Expect &e : ex) {
    INFO(e.name);
    const PhoneRecording &p = trial(e.name).phone;
    CHECK(p.accelerometer.size() == e.acc);
    CHECK(p.gyroscope.size() == e.gyr);
    CHECK(p.magnetometer.size() == e.mag);
    CHECK(p.gyroscope_calibrated.size() == e.gyr_cal);
    CHECK(p.magnetometer_calibrated.size() == e.mag_cal);
    CHECK(p.os_attitude.size() == e.att);
    CHECK(p.accelerometer.t.front() == Approx(e.acc_first).margin(1e-9));
    CHECK(p.accelerometer.t.back() == Approx(e.acc_last).margin(1e-9));
    REQUIRE(p.has_time_alignment);
    CHECK(p.time_alignment_s == Approx(e.tau).margin(1e-12));
    // Recordings of about 120 s (README): the phone's accelerometer, on the mocap clock (t + tau), covers at
    // least 118 s of the mocap's [0, 119.98] s.
    const double a = std::max(0.0, p.accelerometer.t.front() + p.time_alignment_s);
    const double b = std::min(7199.0 / 60.0, p.accelerometer.t.back() + p.time_alignment_s);
    CHECK(b - a > 118.0);
    // Plausible rates (the benchmark resamples them to 100 Hz): Android about 200 Hz inertial and 50 Hz
    // magnetometer, iOS about 100 Hz and 25 Hz.
    const bool ios = p.platform == PhonePlatform::ios;
    auto rate = [](const Vec3Stream &s) { return static_cast<double>(s.size() - 1) / (s.t.back() - s.t.front()); };
    CHECK(rate(p.accelerometer) == Approx(ios ? 100.0 : 200.0).epsilon(0.05));
    CHECK(rate(p.gyroscope) == Approx(ios ? 100.0 : 200.0).epsilon(0.07));
    CHECK(rate(p.magnetometer) == Approx(ios ? 25.0 : 50.0).epsilon(0.05));
    if (ios) {
      CHECK(p.boot_time_s == 55865.0779);
      CHECK(p.magnetometer_calibrated_accuracy.size() == e.mag_cal);
      CHECK(p.gyroscope_os_bias.empty());
    } else {
      CHECK(p.properties.at("Device.Model") == "Nexus 5");
      CHECK(p.gyroscope_os_bias.size() == e.gyr);
      CHECK(p.magnetometer_os_bias.size() == e.mag);
      CHECK(p.os_attitude_accuracy.size() == e.att);
    }
  }
  CHECK(trial("Thibaud_Nexus5_NoDist_Texting").phone.properties.at("Time.StartTime") == "1464686052");
}

TEST_CASE("tyrex: every calibration folder reads, none has a time alignment", "[tyrex-reader]") {
  // Accelerometer line counts (wc -l).
  const std::size_t acc_rows[] = {10596, 4474, 5637, 8965, 2538, 16812, 7802, 858, 2478};
  for (std::size_t i = 0; i < std::size(kCalibration); ++i) {
    INFO(kCalibration[i]);
    const PhoneRecording r = read_phone_recording(resolve_path_nocase(root(), kCalibration[i]));
    CHECK(r.platform == (std::string(kCalibration[i]).rfind("ios/", 0) == 0 ? PhonePlatform::ios : PhonePlatform::android));
    CHECK(r.accelerometer.size() == acc_rows[i]);
    CHECK_FALSE(r.has_time_alignment);
    CHECK(!r.gyroscope.empty());
    CHECK(!r.magnetometer.empty());
    CHECK(!r.os_attitude.empty());
  }
}

// The calib_gyr recordings are static throughout, so the mean raw gyroscope is the bias the benchmark's
// calibration finds (README: Nexus5_d1 [0.011635, 0.000107, 0.074814], Nexus5_d2 [0.015423, -0.005332,
// 0.07014], iPhone5_d3 [0.103838, -0.021444, 0.019351] rad/s, given to 6 decimals). This pins the column
// choice (Android: columns 2-4 of gyroscope.txt, not the OS bias or the calibrated stream).
TEST_CASE("tyrex: static gyroscope recordings give the README's gyro biases", "[tyrex-reader]") {
  const struct {
    const char *folder;
    Vec3 bias;
  } cases[] = {{"android/calib_gyr_Nexus5_d1", {0.011635, 0.000107, 0.074814}},
               {"android/calib_gyr_Nexus5_d2", {0.015423, -0.005332, 0.07014}},
               {"ios/calib_gyr_iPhone5_d3", {0.103838, -0.021444, 0.019351}}};
  for (const auto &c : cases) {
    INFO(c.folder);
    const Vec3 m = mean(read_phone_recording(resolve_path_nocase(root(), c.folder)).gyroscope);
    for (int k = 0; k < 3; ++k) CHECK(std::fabs(m[k] - c.bias[k]) <= 5e-7 * (1 + 1e-9));
  }
}

// At rest a phone lying face up measures the specific force +g along its z axis (docs/benchmark-protocol.md: +g on the up
// axis at rest). iOS writes -1 g there; the reader's a := -9.80665 a must give about +9.8 m/s^2. The raw
// sensors are uncalibrated (README: e.g. Nexus5_d1 accelerometer bias -0.161 m/s^2 on z), so |a| is within
// 0.2 m/s^2 of 9.80665, not exactly it.
TEST_CASE("tyrex: accelerometers at rest read +g on the up axis (iOS converted from g)", "[tyrex-reader]") {
  for (const char *folder : {"ios/calib_gyr_iPhone5_d3", "android/calib_gyr_Nexus5_d1", "android/calib_gyr_Nexus5_d2"}) {
    INFO(folder);
    const PhoneRecording r = read_phone_recording(resolve_path_nocase(root(), folder));
    const Vec3 a = mean(r.accelerometer);
    CHECK(a.norm() == Approx(9.80665).margin(0.2));
    CHECK(a.z() > 0.99 * a.norm());  // face up: along +z
    // And static: all but a few samples within 0.5 m/s^2 of the mean (the last 0.1 s, where the phone is
    // touched to stop the recording, reaches 1.7 m/s^2).
    std::size_t moving = 0;
    for (const Vec3 &v : r.accelerometer.v) moving += (v - a).norm() > 0.5;
    CHECK(moving < r.accelerometer.size() / 100);
  }
}

// Frame counts, rate and NaN frames of the six ground-truth files. NaN counts are what the files hold
// (docs/benchmark-protocol.md 3.3: between 0 and 993 per recording, of 7200); the body is the same handler for
// every phone.
TEST_CASE("tyrex: Qualisys ground truth: 7200 frames at 60 Hz, NaN frames, hand-listed intervals", "[tyrex-reader]") {
  const std::map<std::string, std::size_t> nan_frames = {
      {"Thibaud_Nexus5_NoDist_Texting", 0},   {"Thibaud_Nexus5_NoDist_Phoning", 71}, {"Thibaud_Nexus5_NoDist_Swinging", 29},
      {"Thibaud_Nexus5_NoDist_BackPocket", 11}, {"Thibaud_Nexus5_Dist_Texting", 54}, {"Thibaud_iPhone5_NoDist_Texting", 25}};
  for (const char *name : kRecordings) {
    INFO(name);
    const MocapRecording &m = trial(name).truth;
    CHECK(m.name == name);
    CHECK(m.frame_rate_hz == 60.0);
    CHECK(m.frames == 7200);
    REQUIRE(m.attitude.size() == 7200);
    CHECK(m.attitude.t.back() == Approx(7199.0 / 60.0).margin(1e-12));
    CHECK(m.body == "Nexus5-Handler");
    CHECK(m.nan_frames == nan_frames.at(name));
    CHECK(m.nan_frames <= 993);
    CHECK(m.invalid_frames == 0);
    CHECK(m.bad_frames() == m.nan_frames + trial(name).listed_bad_frames);
    for (const Quat &q : m.attitude.q)
      if (is_finite(q)) REQUIRE(is_unit(q, 1e-12));
  }
  // Swinging: 36.8-37.2 s marks frames 2208 (t = 36.8) to 2232 (t = 37.2), 25 frames, some already NaN.
  const TyrexTrial &sw = trial("Thibaud_Nexus5_NoDist_Swinging");
  const MocapRecording raw = read_qualisys(resolve_path_nocase(root(), "qualisys/Thibaud_Nexus5_NoDist_Swinging.mat"));
  std::size_t already = 0;
  for (std::size_t i = 2208; i <= 2232; ++i) {
    already += !is_finite(raw.attitude.q[i]);
    CHECK(!is_finite(sw.truth.attitude.q[i]));
  }
  CHECK(is_finite(sw.truth.attitude.q[2207]) == is_finite(raw.attitude.q[2207]));  // outside: as in the file
  CHECK(is_finite(sw.truth.attitude.q[2233]) == is_finite(raw.attitude.q[2233]));
  CHECK(is_finite(sw.truth.attitude.q[2206]));
  CHECK(sw.listed_bad_frames == 25 - already);
}

// Over a whole recording the mean of the world-frame specific force R(q_gt(t + tau)) a(t) is g up plus the
// mean acceleration, Delta v / T: a pedestrian starts and ends near rest, so over ~120 s that is < 0.03 m/s^2.
// What remains horizontally is the uncalibrated accelerometer's bias (< 0.17 m/s^2, README, partly averaged
// out by the rotating phone) and the mocap-handler misalignment (0.5 deg tilts g by 0.09 m/s^2): < 0.1 m/s^2.
// Vertically: 9.80665 within 0.25 (bias and a 1 % scale error). README: "at rest it takes the accelerometer
// reading to about [0, 0, +9.7]". With the offset applied the wrong way (t - tau) the horizontal mean is
// 0.3 to 3 m/s^2 on these recordings; with a transposed rotation it is far off too.
TEST_CASE("tyrex: ground truth takes the accelerometer to +g up (with timeAlignment applied)", "[tyrex-reader]") {
  for (const char *name : kRecordings) {
    INFO(name);
    const TyrexTrial &t = trial(name);
    const Vec3Stream &a = t.phone.accelerometer;
    const QuatStream &gt = t.truth.attitude;
    Vec3 sum = Vec3::Zero();
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double tm = a.t[i] + t.phone.time_alignment_s;  // mocap clock
      const long k = std::lround(tm * t.truth.frame_rate_hz);
      if (k < 0 || k >= static_cast<long>(gt.size()) || !is_finite(gt.q[static_cast<std::size_t>(k)])) continue;
      sum += gt.q[static_cast<std::size_t>(k)] * a.v[i];
      ++n;
    }
    REQUIRE(n > 10000);
    const Vec3 m = sum / static_cast<double>(n);
    INFO("mean world specific force " << m.transpose());
    CHECK(std::hypot(m.x(), m.y()) < 0.1);
    CHECK(m.z() == Approx(9.80665).margin(0.25));
  }
}

// The OS attitude against the ground truth, without declination correction, scored as the benchmark does
// (t in [5, 120] s on the mocap clock, OS attitude slerped at t - tau, estimates next to a bad frame dropped,
// QAD and |delta| of the ZYX angles averaged) must give reference_scores.csv's "OS(no declination,
// diagnostic)" rows: pitch and roll of 0.5 to 2 deg and yaw of 3 to 29 deg. This test scores at the 60 Hz mocap
// frames instead of the reference's 100 Hz phone grid; the two averages of the same error signal differ by a
// few hundredths of a degree, so the bound is 0.05 deg. A convention error moves them by tens of degrees (the
// offset applied as t + tau: QAD 32 to 95 deg; a transposed mocap rotation: 88 to 108 deg).
TEST_CASE("tyrex: the OS attitude against the ground truth gives the reference scores", "[tyrex-reader]") {
  std::ifstream in(dataset_file("tyrex/reference_scores.csv"));
  std::map<std::string, std::array<double, 4>> ref;
  const std::string key = ",\"OS(no declination, diagnostic)\",";
  for (std::string line; std::getline(in, line);) {
    const std::size_t p = line.find(key);
    if (p == std::string::npos) continue;
    std::vector<std::string> f;
    std::stringstream ss(line.substr(p + key.size()));
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    REQUIRE(f.size() >= 6);  // rate, calibration, qad, yaw, pitch, roll
    ref[line.substr(0, line.find(','))] = {std::stod(f[2]), std::stod(f[3]), std::stod(f[4]), std::stod(f[5])};
  }
  REQUIRE(ref.size() == 6);
  for (const char *name : kRecordings) {
    INFO(name);
    const TyrexTrial &t = trial(name);
    const QuatStream &os = t.phone.os_attitude, &gt = t.truth.attitude;
    double s[4] = {0, 0, 0, 0};
    std::size_t n = 0;
    for (std::size_t k = 1; k + 1 < gt.size(); ++k) {
      if (gt.t[k] < 5.0 || !is_finite(gt.q[k - 1]) || !is_finite(gt.q[k]) || !is_finite(gt.q[k + 1])) continue;
      const double tp = gt.t[k] - t.phone.time_alignment_s;  // phone clock
      const auto it = std::upper_bound(os.t.begin(), os.t.end(), tp);
      if (it == os.t.begin() || it == os.t.end()) continue;
      const std::size_t j = static_cast<std::size_t>(it - os.t.begin());
      const Quat q = slerp(os.q[j - 1], os.q[j], (tp - os.t[j - 1]) / (os.t[j] - os.t[j - 1]));
      const Euler e = euler_zyx(q), g = euler_zyx(gt.q[k]);
      s[0] += qad(q, gt.q[k]);
      s[1] += std::fabs(wrap_pi(e.yaw - g.yaw));
      s[2] += std::fabs(wrap_pi(e.pitch - g.pitch));
      s[3] += std::fabs(wrap_pi(e.roll - g.roll));
      ++n;
    }
    REQUIRE(n > 6500);
    const auto &r = ref.at(name);
    for (int c = 0; c < 4; ++c) {
      INFO("score " << c << " (qad, yaw, pitch, roll): " << s[c] / static_cast<double>(n) * kDeg << " deg, reference " << r[c]);
      CHECK(s[c] / static_cast<double>(n) * kDeg == Approx(r[c]).margin(0.05));
    }
  }
}

// Android writes the rotation vector with w >= 0, so a rotation through w = 0 appears as a sign jump; the
// reader removes them (||q_i - q_{i-1}|| > 1 flips q_i) while keeping each sample's attitude. The same holds
// for iOS and the mocap. Genuine jumps stay: Core Motion re-references its heading now and then (109 deg at
// t = 96.09 s in the iPhone recording, 155 deg near the start of calib_gyr_iPhone5_d3), and only the Swinging
// recording's hand-listed stretch has mocap glitches beyond 120 deg.
TEST_CASE("tyrex: OS and ground-truth quaternions are sign-continuous", "[tyrex-reader]") {
  std::size_t glitches = 0;
  for (const char *name : kRecordings) {
    INFO(name);
    CHECK(max_step(trial(name).phone.os_attitude.q, &glitches) <= 1.0);
    CHECK(max_step(trial(name).truth.attitude.q, &glitches) <= 1.0);
  }
  for (const char *folder : kCalibration) {
    INFO(folder);
    CHECK(max_step(read_phone_recording(resolve_path_nocase(root(), folder)).os_attitude.q, &glitches) <= 1.0);
  }
  CHECK(glitches == 1);  // calib_gyr_iPhone5_d3 (the 109 deg one is below 120 deg)
  const PhoneRecording &p = trial("Thibaud_Nexus5_NoDist_Texting").phone;
  const TimedTable raw = read_timed_table(resolve_path_nocase(root(), "android/Thibaud_Nexus5_NoDist_Texting/rotation-vector.txt"), 6);
  REQUIRE(raw.rows() == p.os_attitude.size());
  std::size_t raw_negative = 0, negative = 0, jumps = 0;
  for (std::size_t i = 0; i < raw.rows(); ++i) {
    const Quat r(raw.at(i, 4), raw.at(i, 1), raw.at(i, 2), raw.at(i, 3));  // (w, x, y, z) from "x y z w"
    raw_negative += r.w() < 0;
    negative += p.os_attitude.q[i].w() < 0;
    if (i > 0) {
      const Quat r0(raw.at(i - 1, 4), raw.at(i - 1, 1), raw.at(i - 1, 2), raw.at(i - 1, 3));
      jumps += (r.coeffs() - r0.coeffs()).norm() > 1.0;
    }
    REQUIRE(std::fabs(std::fabs(r.normalized().dot(p.os_attitude.q[i])) - 1.0) < 1e-12);  // same attitude
  }
  CHECK(raw_negative == 0);
  CHECK(jumps > 0);
  CHECK(negative > 0);
}
