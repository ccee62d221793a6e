// Readers of the smartphone benchmark's phone recording folders (see tyrex.hpp for the formats).
#include <attitude/core/error.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/core/path_nocase.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/sensors/align.hpp>
#include <attitude/smartphone/readers.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace attitude {
namespace {

namespace fs = std::filesystem;

constexpr double kStandardGravity = 9.80665;  // m/s^2 per g (iOS accelerometer unit)
constexpr double kPi = 3.14159265358979323846;

std::string trim(const std::string &s) {
  const std::size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const std::size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string lower(std::string s) {
  for (char &c : s)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return s;
}

// The file `name` in `folder` (letter case ignored), or "" if absent.
std::string optional_file(const std::string &folder, const std::string &name) {
  const auto p = find_path_nocase(folder, name);
  return p && fs::is_regular_file(*p) ? *p : std::string();
}

std::string required_file(const std::string &folder, const std::string &name, const char *platform) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw Error(folder + ": not a folder (expected a " + std::string(platform) + " recording)");
  const std::string p = optional_file(folder, name);
  if (p.empty())
    throw Error((fs::path(folder) / name).string() + ": missing (required in a " + platform +
                " recording folder; names are matched ignoring case)");
  return p;
}

// Column c (1-based) of a timed table as a stream of vectors from columns c, c+1, c+2.
Vec3Stream vec3_stream(const TimedTable &t, std::size_t c, const std::string &name, double scale = 1.0, double t0 = 0.0) {
  Vec3Stream s;
  s.name = name;
  const std::size_t n = t.rows();
  s.t.resize(n);
  s.v.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.t[i] = t.at(i, 0) - t0;
    s.v[i] = scale * Vec3(t.at(i, c), t.at(i, c + 1), t.at(i, c + 2));
  }
  return s;
}

// A unit quaternion from a file's row, or Error if its norm is not close to 1 (the files hold unit
// quaternions rounded to 4 to 8 digits: |norm - 1| < 1e-4 in the benchmark).
Quat unit_quat(double w, double x, double y, double z, const TimedTable &t, std::size_t row) {
  const Quat q(w, x, y, z);
  const double n = q.norm();
  if (!(std::fabs(n - 1.0) <= 0.01)) {
    std::ostringstream s;
    s << t.path << ":" << t.lines[row] << ": quaternion norm " << n << ", expected 1 (within 0.01)";
    throw Error(s.str());
  }
  return q.normalized();
}

void fill_properties(PhoneRecording &r, const std::string &path) {
  if (!path.empty()) r.properties = read_ini(path);
}

void read_alignment(PhoneRecording &r) {
  const std::string p = optional_file(r.folder, "timeAlignment.txt");
  if (p.empty()) return;
  r.has_time_alignment = true;
  r.time_alignment_s = read_time_alignment(p);
}

}  // namespace

const char *platform_name(PhonePlatform p) { return p == PhonePlatform::ios ? "ios" : "android"; }

PhonePlatform parse_platform(const std::string &name) {
  const std::string l = lower(trim(name));
  if (l == "android") return PhonePlatform::android;
  if (l == "ios") return PhonePlatform::ios;
  throw Error("platform '" + name + "': expected 'android' or 'ios'");
}

TimedTable read_timed_table(const std::string &path, std::size_t min_cols, std::size_t max_cols, TimeOrder order,
                            std::vector<std::string> *warnings) {
  TextTableOptions opt;
  opt.delimiter = ' ';
  opt.min_cols = min_cols;
  opt.max_cols = max_cols > min_cols ? max_cols : min_cols;
  opt.allow_nan = false;
  TextTable tt = read_text_table(path, opt);
  TimedTable t;
  t.path = path;
  t.cols = tt.cols;
  t.values = std::move(tt.values);
  t.lines = std::move(tt.lines);
  const std::size_t n = t.rows();
  if (n == 0) throw Error(path + ": no samples");
  std::size_t back = 0, first_back = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (!(t.at(i, 0) > t.at(i - 1, 0)) && order == TimeOrder::file_order) {
      if (!back++) first_back = i;
      continue;
    }
    if (!(t.at(i, 0) > t.at(i - 1, 0))) {
      std::ostringstream s;
      s.precision(12);
      s << path << ":" << t.lines[i] << ": time " << t.at(i, 0) << " s is not after the previous sample's " << t.at(i - 1, 0)
        << " s (line " << t.lines[i - 1] << "); times must increase strictly";
      throw Error(s.str());
    }
  }
  if (back && warnings) {
    std::ostringstream s;
    s.precision(12);
    s << path << ":" << t.lines[first_back] << ": time " << t.at(first_back, 0) << " s is not after the previous sample's "
      << t.at(first_back - 1, 0) << " s";
    if (back > 1) s << " (and " << back - 1 << " more such lines)";
    s << "; the samples are kept in file order";
    warnings->push_back(s.str());
  }
  return t;
}

std::map<std::string, std::string> read_ini(const std::string &path) {
  const std::string text = read_file(path);
  std::map<std::string, std::string> out;
  std::istringstream in(text);
  std::string line, section;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string l = trim(line);
    if (l.empty() || l[0] == ';' || l[0] == '#') continue;
    if (l[0] == '[') {
      if (l.back() != ']' || l.size() < 3)
        throw Error(path + ":" + std::to_string(lineno) + ": malformed section header '" + l.substr(0, 60) + "', expected [Name]");
      section = trim(l.substr(1, l.size() - 2));
      continue;
    }
    const std::size_t eq = l.find('=');
    if (eq == std::string::npos || trim(l.substr(0, eq)).empty())
      throw Error(path + ":" + std::to_string(lineno) + ": '" + l.substr(0, 60) + "' is neither [Section] nor key = value");
    const std::string key = (section.empty() ? "" : section + ".") + trim(l.substr(0, eq));
    out[key] = trim(l.substr(eq + 1));
  }
  return out;
}

double read_time_alignment(const std::string &path) {
  TextTableOptions opt;
  opt.delimiter = ' ';
  opt.min_cols = 1;
  opt.allow_nan = false;
  const TextTable t = read_text_table(path, opt);
  if (t.rows() != 1)
    throw Error(path + ": " + std::to_string(t.rows()) + " values, expected exactly one number (the phone -> mocap offset, s)");
  // The offset between two clocks started for one session: seconds (the development set's are -5.5 to 1.3 s).
  // Beyond a day it is damaged, and would move every sample away from the ground truth.
  const double tau = t.values[0];
  if (!(std::fabs(tau) <= 86400.0)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", tau);
    throw Error(path + ":" + std::to_string(t.lines[0]) + ": offset " + buf +
                " s, expected a phone -> mocap offset within a day (|offset| <= 86400 s)");
  }
  return tau;
}

PhoneRecording read_android_recording(const std::string &folder, const PhoneReadOptions &options) {
  const char *kind = "Android";
  PhoneRecording r;
  auto table = [&](const std::string &file, std::size_t min_cols, std::size_t max_cols = 0) {
    return read_timed_table(required_file(folder, file, kind), min_cols, max_cols, options.times, &r.warnings);
  };
  r.folder = folder;
  r.name = fs::path(folder).filename().string();
  if (r.name.empty()) r.name = fs::path(folder).parent_path().filename().string();
  r.platform = PhonePlatform::android;

  const TimedTable acc = table("accelerometer.txt", 4);
  const TimedTable gyr = table("gyroscope.txt", 7);
  const TimedTable mag = table("magnetometer.txt", 7);
  const TimedTable gyr_cal = table("gyroscope-calibrated.txt", 4);
  const TimedTable mag_cal = table("magnetometer-calibrated.txt", 4);
  const TimedTable rv = table("rotation-vector.txt", 5, 6);

  r.accelerometer = vec3_stream(acc, 1, "accelerometer");
  r.gyroscope = vec3_stream(gyr, 1, "gyroscope");
  r.gyroscope_os_bias = vec3_stream(gyr, 4, "gyroscope OS bias");
  r.magnetometer = vec3_stream(mag, 1, "magnetometer");
  r.magnetometer_os_bias = vec3_stream(mag, 4, "magnetometer OS bias");
  r.gyroscope_calibrated = vec3_stream(gyr_cal, 1, "gyroscope calibrated");
  r.magnetometer_calibrated = vec3_stream(mag_cal, 1, "magnetometer calibrated");

  // rotation-vector.txt: t x y z w [heading accuracy] -> (w, x, y, z).
  r.os_attitude.name = "rotation vector";
  const std::size_t n = rv.rows();
  r.os_attitude.t.resize(n);
  r.os_attitude.q.resize(n);
  r.os_attitude_accuracy.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    r.os_attitude.t[i] = rv.at(i, 0);
    r.os_attitude.q[i] = unit_quat(rv.at(i, 4), rv.at(i, 1), rv.at(i, 2), rv.at(i, 3), rv, i);
    r.os_attitude_accuracy[i] = rv.at(i, 5);  // NaN when the file has 5 columns
  }
  remove_sign_jumps(r.os_attitude.q);

  fill_properties(r, optional_file(folder, "record.properties"));
  read_alignment(r);
  return r;
}

PhoneRecording read_ios_recording(const std::string &folder, const PhoneReadOptions &options) {
  const char *kind = "iOS";
  PhoneRecording r;
  auto table = [&](const std::string &file, std::size_t min_cols) {
    return read_timed_table(required_file(folder, file, kind), min_cols, 0, options.times, &r.warnings);
  };
  r.folder = folder;
  r.name = fs::path(folder).filename().string();
  if (r.name.empty()) r.name = fs::path(folder).parent_path().filename().string();
  r.platform = PhonePlatform::ios;

  const std::string desc = required_file(folder, "description.txt", kind);
  fill_properties(r, desc);
  const auto bt = r.properties.find("Time.BootTime");
  if (bt == r.properties.end()) throw Error(desc + ": no BootTime in section [Time]");
  if (!parse_number(bt->second, r.boot_time_s))
    throw Error(desc + ": [Time] BootTime '" + bt->second + "' is not a number");
  const double t0 = r.boot_time_s;

  const TimedTable acc = table("accelerometer.txt", 4);
  const TimedTable gyr = table("gyroscope.txt", 4);
  const TimedTable mag = table("magnetometer.txt", 4);
  const TimedTable mag_cal = table("magnetometer-calibrated.txt", 5);
  const TimedTable att = table("attitude.txt", 5);

  // Core Motion reports acceleration in g with gravity pointing down (-1 g on z lying face up); the
  // specific force convention (+g up at rest) is a := -9.80665 a.
  r.accelerometer = vec3_stream(acc, 1, "accelerometer", -kStandardGravity, t0);
  r.gyroscope = vec3_stream(gyr, 1, "gyroscope", 1.0, t0);
  r.magnetometer = vec3_stream(mag, 1, "magnetometer", 1.0, t0);
  r.magnetometer_calibrated = vec3_stream(mag_cal, 1, "magnetometer calibrated", 1.0, t0);
  r.magnetometer_calibrated_accuracy.resize(mag_cal.rows());
  for (std::size_t i = 0; i < mag_cal.rows(); ++i) r.magnetometer_calibrated_accuracy[i] = mag_cal.at(i, 4);

  // attitude.txt: t w x y z in Core Motion's x-north z-up frame; q := q_z(+90 deg) (x) q gives ENU
  // (the +90 deg yaw takes the frame's x, north, onto y).
  r.os_attitude.name = "Core Motion attitude";
  const Quat yaw90(std::cos(kPi / 4.0), 0.0, 0.0, std::sin(kPi / 4.0));
  const std::size_t n = att.rows();
  r.os_attitude.t.resize(n);
  r.os_attitude.q.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    r.os_attitude.t[i] = att.at(i, 0) - t0;
    r.os_attitude.q[i] = (yaw90 * unit_quat(att.at(i, 1), att.at(i, 2), att.at(i, 3), att.at(i, 4), att, i)).normalized();
  }
  remove_sign_jumps(r.os_attitude.q);

  read_alignment(r);
  return r;
}

PhoneRecording read_phone_recording(const std::string &folder, PhonePlatform platform, const PhoneReadOptions &options) {
  return platform == PhonePlatform::ios ? read_ios_recording(folder, options) : read_android_recording(folder, options);
}

PhoneRecording read_phone_recording(const std::string &folder, const PhoneReadOptions &options) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw Error(folder + ": not a folder (expected a phone recording)");
  if (!optional_file(folder, "description.txt").empty() || !optional_file(folder, "attitude.txt").empty())
    return read_ios_recording(folder, options);
  if (!optional_file(folder, "rotation-vector.txt").empty() || !optional_file(folder, "record.properties").empty())
    return read_android_recording(folder, options);
  throw Error(folder + ": neither an iOS recording (description.txt, attitude.txt) nor an Android one "
                       "(rotation-vector.txt, record.properties)");
}

}  // namespace attitude
