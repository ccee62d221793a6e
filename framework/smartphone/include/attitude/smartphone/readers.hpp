// Readers for the smartphone benchmark with motion-capture ground truth of T. Michel, H. Fourati,
// P. Geneves, N. Layaida (Inria; tyrex-team/benchmarks-attitude-smartphones, CeCILL v2.1): the Android and
// iOS recording folders, the Qualisys ground truth (attitude/io/qualisys.hpp) and the manifest of the 126
// recordings. Formats: docs/benchmark-protocol.md section 3.3.
//
// Every stream keeps its own clock: t in seconds since the start of the recording as the phone counted it
// (iOS: the file's time since boot minus description.txt's BootTime). The phone -> mocap offset tau of
// timeAlignment.txt is returned, not applied: t_mocap = t_phone + tau.
//
// Errors are attitude::Error naming the file and, for a malformed line, the line: a wrong column count,
// a field that is not a finite number, a time that does not increase strictly; a missing required file is
// named (folder and file name, which is matched case-insensitively).
#pragma once

#include <attitude/core/stream.hpp>
#include <attitude/io/qualisys.hpp>

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace attitude {

enum class PhonePlatform { android, ios };
const char *platform_name(PhonePlatform p);           // "android", "ios"
PhonePlatform parse_platform(const std::string &name);  // case-insensitive; throws Error otherwise

// One recording folder of a phone.
struct PhoneRecording {
  std::string name;    // the folder's name, e.g. "Thibaud_Nexus5_NoDist_Texting"
  std::string folder;  // the folder as read
  PhonePlatform platform = PhonePlatform::android;

  // Raw streams, phone frame (x right, y up along the screen, z out of the screen).
  Vec3Stream accelerometer;  // m/s^2, specific force (+g up at rest). Android TYPE_ACCELEROMETER; iOS
                             // converted from g with the opposite sign: a := -9.80665 a
  Vec3Stream gyroscope;      // rad/s, uncalibrated: Android TYPE_GYROSCOPE_UNCALIBRATED (columns 2-4), iOS raw
  Vec3Stream magnetometer;   // uT, uncalibrated: Android TYPE_MAGNETIC_FIELD_UNCALIBRATED (columns 2-4), iOS raw

  // What the OS computed (the benchmark's "os" inputs and its OS baseline).
  Vec3Stream gyroscope_os_bias;        // Android: gyroscope.txt columns 5-7 (OS drift estimate); empty on iOS
  Vec3Stream magnetometer_os_bias;     // Android: magnetometer.txt columns 5-7 (OS hard iron); empty on iOS
  Vec3Stream gyroscope_calibrated;     // Android gyroscope-calibrated.txt (rad/s); empty on iOS (none exists)
  Vec3Stream magnetometer_calibrated;  // magnetometer-calibrated.txt (uT)
  std::vector<double> magnetometer_calibrated_accuracy;  // iOS: its 5th column (Core Motion's calibration
                                                         // accuracy code), one per sample; empty on Android
  // The OS attitude, q_world_from_phone, world = ENU with y to the OS's north (magnetic north according to
  // the Android and Core Motion documentation); unit norm and sign-continuous (remove_sign_jumps of
  // attitude/sensors/align.hpp: negated when ||q_i - q_{i-1}|| > 1, as the benchmark's removeQuaternionsJumps). Android rotation-vector.txt "t x y z w [acc]" reordered to (w, x, y, z);
  // iOS attitude.txt "t w x y z" (Core Motion, x to magnetic north, z up) turned into ENU by a +90 deg yaw:
  // q := q_z(90 deg) (x) q.
  QuatStream os_attitude;
  std::vector<double> os_attitude_accuracy;  // Android: rotation-vector heading accuracy (rad; NaN if the
                                             // file has 5 columns); empty on iOS

  bool has_time_alignment = false;  // timeAlignment.txt present (it is in every recording, not in the
                                    // calibration folders)
  double time_alignment_s = 0;      // tau, s: t_mocap = t_phone + tau (not applied to the streams)
  double boot_time_s = 0;           // iOS: description.txt [Time] BootTime, already subtracted; 0 on Android
  // record.properties (Android) or description.txt (iOS) as "Section.Key" -> value, e.g.
  // "Device.Model" -> "Nexus 5", "Time.StartTime" -> "1464686052", "Time.BootTime" -> "55865.0779".
  std::map<std::string, std::string> properties;
  // What the reader did about what it found (times kept in file order, see PhoneReadOptions).
  std::vector<std::string> warnings;
};

// How a reader treats a time that is not after the previous line's.
//   strict      an Error naming the file and line (the default: a recording's streams are aligned on
//               their times, which must increase).
//   file_order  the samples are kept in file order and a warning names the first such line and counts them:
//               for calibration recordings, used as a set of samples (static segments, means), as the
//               reference pipeline reads them. calib_acc_Nexus5_d4 steps back 0.9 s in every stream.
enum class TimeOrder { strict, file_order };
struct PhoneReadOptions {
  TimeOrder times = TimeOrder::strict;
};

// Android folder: accelerometer.txt, gyroscope.txt, magnetometer.txt, gyroscope-calibrated.txt,
// magnetometer-calibrated.txt, rotation-vector.txt are required; record.properties and timeAlignment.txt
// are read if present; linear-acceleration.txt is not read (the benchmark does not use it).
PhoneRecording read_android_recording(const std::string &folder, const PhoneReadOptions &options = {});
// iOS folder: accelerometer.txt, gyroscope.txt, magnetometer.txt, magnetometer-calibrated.txt,
// attitude.txt and description.txt (for BootTime) are required; timeAlignment.txt is read if present.
PhoneRecording read_ios_recording(const std::string &folder, const PhoneReadOptions &options = {});
PhoneRecording read_phone_recording(const std::string &folder, PhonePlatform platform,
                                    const PhoneReadOptions &options = {});
// Platform from the folder's contents: description.txt or attitude.txt -> iOS; rotation-vector.txt or
// record.properties -> Android; else Error.
PhoneRecording read_phone_recording(const std::string &folder, const PhoneReadOptions &options = {});

// The pieces, for other readers and tests.

// A whitespace-separated numeric table with strictly increasing time in column 1 and min_cols..max_cols
// fields per line (max_cols = 0: exactly min_cols); every field must be a finite number. Rows with fewer
// than max_cols fields are padded with NaN (cols = max_cols). Blank lines and '#' lines are skipped.
struct TimedTable {
  std::string path;
  std::size_t cols = 0;
  std::vector<double> values;      // row-major
  std::vector<std::size_t> lines;  // 1-based line of each row
  std::size_t rows() const { return cols ? values.size() / cols : 0; }
  double at(std::size_t r, std::size_t c) const { return values[r * cols + c]; }
};
// Throws Error "<path>:<line>: ..." (wrong column count, not a finite number, time not after the previous
// line's) or "<path>: no samples" for a table without rows.
// With TimeOrder::file_order a time not after the previous one is kept, and `warnings` (if given) gets one
// line naming the first such line and the count.
TimedTable read_timed_table(const std::string &path, std::size_t min_cols, std::size_t max_cols = 0,
                            TimeOrder order = TimeOrder::strict, std::vector<std::string> *warnings = nullptr);

// An INI file: "[Section]" lines, "key = value" lines (split at the first '='; both sides trimmed), blank
// lines and lines starting with ';' or '#'. Keys are returned as "Section.key" ("key" before any section).
// Anything else is an Error "<path>:<line>: ...".
std::map<std::string, std::string> read_ini(const std::string &path);

// timeAlignment.txt: exactly one finite number (s). Errors name the file (and line).
double read_time_alignment(const std::string &path);


// --- The manifest of the 126 recordings (manifest.csv) ---

struct ManifestEntry {
  std::string recording;         // e.g. "Thibaud_Nexus5_NoDist_Texting"
  std::string folder;            // phone folder, relative to the dataset root, e.g. "android/Thibaud_..."
  std::string gt_file;           // ground truth, relative, e.g. "qualisys/Thibaud_....mat"
  PhonePlatform platform = PhonePlatform::android;
  std::string user, device;      // e.g. "thibaud", "Nexus5"
  bool mag_perturbation = false;
  std::string motion;            // texting, phoning, swinging, backpocket, frontpocket, ar, runninghand, runningpocket
  std::string calib_set;         // e.g. "N5d1"
  std::string calib_acc, calib_gyr, calib_mag;  // calibration folders, relative to the root
  std::vector<TimeInterval> bad_intervals;      // hand-listed bad ground truth, "start-end;..." in the file
  std::size_t line = 0;          // line in manifest.csv
};

// Reads manifest.csv (header line with the columns recording, folder, gt_file, platform, user, device,
// mag_perturbation, motion, calib_set, calib_acc, calib_gyr, calib_mag, bad_intervals in any order; extra
// columns are ignored). Errors name the file and line (missing column, wrong field count, empty required
// field, mag_perturbation not 0/1, malformed interval, duplicate recording).
std::vector<ManifestEntry> read_tyrex_manifest(const std::string &path);
// Parses "start-end;start-end" (empty: none); `where` prefixes error messages.
std::vector<TimeInterval> parse_time_intervals(const std::string &text, const std::string &where);
// The entry of `recording` (case-insensitive); throws Error naming it if absent.
const ManifestEntry &find_manifest_entry(const std::vector<ManifestEntry> &m, const std::string &recording);

// One recording with its ground truth, paths resolved case-insensitively under the dataset root.
struct TyrexTrial {
  ManifestEntry entry;
  PhoneRecording phone;
  MocapRecording truth;  // with the hand-listed bad intervals applied (apply_bad_intervals)
  std::size_t listed_bad_frames = 0;  // frames the hand-listed intervals made bad (beyond the NaN frames)
  // The attitude as read, before the hand-listed intervals (NaN only where the mocap lost the body). The
  // reference flags the listed frames bad but keeps their attitude, and scores it where its bad-frame mask
  // lets a sample through (see build_tyrex_recording).
  QuatStream attitude_as_read;
  std::string calib_acc_folder, calib_gyr_folder, calib_mag_folder;  // resolved paths
  std::string truth_file;                                            // the mocap file, resolved
};
TyrexTrial read_tyrex_trial(const std::string &root, const ManifestEntry &entry);

}  // namespace attitude
