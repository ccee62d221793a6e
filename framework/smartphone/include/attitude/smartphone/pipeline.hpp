// The smartphone benchmark pipeline (Michel et al.; docs/benchmark-protocol.md): from a recording
// folder, its ground truth and its calibration recordings to a Recording that filters run on and metrics
// score, following the authors' protocol.
//
//   1. Read the phone streams and the Qualisys ground truth (hand-listed bad intervals applied).
//   2. Calibrate each sensor as chosen: raw, the OS's calibrated stream ("os"), our own fit on the
//      calibration recordings ("own"), or the benchmark's fallbacks "os-else-raw" (osR), "os-else-own" (osO).
//      Own: magnetometer ellipsoid rescaled to |m_ref|, accelerometer Frosio with the local g, gyro static bias.
//   3. Align onto a uniform grid on the phone clock from the latest first timestamp to the earliest last one
//      (MATLAB colon semantics), each sensor held ("previous" value); or, as the seed paper did, the
//      magnetometer extrapolated linearly and causally from its last two samples.
//   4. Times on the mocap clock: t_mocap = t_phone + tau (timeAlignment.txt).
//   5. Reference vectors of the place and date (WMM + normal gravity): the filters run in the magnetic-north
//      ENU frame (m_ref = [0, H, -Z], g), and every estimate is brought to true north before scoring:
//      q_true = q_z(-D) (x) q_mag (Recording::output_rotation).
//   6. Ground truth slerped onto the estimate times; the window [0, 120] s on the mocap clock; estimates
//      next to a bad frame dropped as the reference's interpNoValues drops them; the rows before the kept one
//      closest to 5 s dropped (the score mask).
//   7. The OS attitude (Android rotation vector, iOS Core Motion) slerped onto the grid as the sample's
//      device_q, expressed so that after step 5 it is referenced as `os_attitude` says.
#pragma once

#include <attitude/core/recording.hpp>
#include <attitude/sensors/calibration.hpp>
#include <attitude/smartphone/readers.hpp>

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace attitude {

enum class CalibrationChoice { raw, os, own, os_else_raw, os_else_own };
bool parse_calibration_choice(const std::string &s, CalibrationChoice &c);
const char *calibration_choice_name(CalibrationChoice c);

// How the OS quaternion is referenced once the pipeline's true-north rotation has been applied:
//   code        q_z(+D) (x) q_os, as the authors' code does ("Android quaternions are in Magnetic frame");
//   true_north  q_z(-D) (x) q_os, the same correction as the filters' (the OS attitude taken as magnetic);
//   none        q_os as reported.
enum class OsReference { code, true_north, none };
bool parse_os_reference(const std::string &s, OsReference &r);

struct TyrexOptions {
  std::string root;                        // dataset root (android/, ios/, qualisys/, manifest.csv)
  std::string manifest;                    // default <root>/manifest.csv
  std::string wmm_folder;                  // folder of the WMM .COF files
  std::vector<std::string> recordings{"*"};  // name patterns (fnmatch, case-insensitive)
  // Selection by manifest fields; an empty list accepts everything.
  std::vector<std::string> motions, devices, platforms, users;
  std::vector<int> mag_perturbation;       // 0 and/or 1
  double rate_hz = 100.0;
  bool extrapolate_mag = false;            // the seed paper's linear causal extrapolation of the magnetometer
  CalibrationChoice acc = CalibrationChoice::own, gyr = CalibrationChoice::own, mag = CalibrationChoice::own;
  double window_start_s = 0.0, window_end_s = 120.0;  // mocap clock
  double skip_s = 5.0;                     // rows before the one closest to this time are not scored
  // A gap in a stream (or a sensor that stopped): on a grid sample whose last sample of a sensor is older
  // than max_hold_s, that sensor is absent (gaps = drop, the default: the filters skip it) or its last value
  // is held however old it is (gaps = hold: the reference pipeline's interp1 'previous'). Either way the
  // recording gets a warning with the count.
  enum class Gaps { drop, hold } gaps = Gaps::drop;
  double max_hold_s = 0.5;
  // A kept grid sample next to a lost mocap frame (no rotation recorded): not scored (skip, the default), or
  // scored as the reference pipeline does (as_reference): it slerps towards the lost frame's [0 0 0 0], which
  // gives the good neighbour scaled by sin((1 - u) pi / 2) (or sin(u pi / 2)), and its QAD is taken against
  // that shorter quaternion (Recording::truth_norm); its Euler errors against the neighbour.
  enum class LostFrames { skip, as_reference } lost_frames = LostFrames::skip;
  OsReference os_reference = OsReference::code;
};

// The manifest entries the options select whose phone folder and ground-truth file exist under the root.
// `notices` receives a line per selected recording that is absent (and a summary).
std::vector<ManifestEntry> tyrex_selection(const TyrexOptions &o, std::vector<std::string> &notices);

// Calibrations computed from the calibration recordings, shared (thread-safe) between the recordings
// that use the same set.
class TyrexCalibrationCache {
 public:
  // The own calibration of a set (acc, gyro, mag folders); throws Error naming the folder that failed.
  // The calibration recordings are read in file order (TimeOrder::file_order: a time that steps back is
  // kept where it is, as the reference pipeline reads them); `warnings` (if given) gets what the readers
  // reported, each time the set is asked for.
  std::shared_ptr<const CalibrationSet> get(const TyrexTrial &trial, double mag_norm_uT, double gravity,
                                            std::vector<std::string> *warnings = nullptr);

 private:
  struct Entry {
    std::shared_ptr<const CalibrationSet> set;
    std::vector<std::string> warnings;
  };
  std::mutex mutex_;
  std::map<std::string, Entry> sets_;
};

// Builds the Recording of one manifest entry (steps 1-7). Recording::info gets dataset, license, citation,
// calibration and the manifest fields (device, motion, mag_perturbation, ...).
Recording build_tyrex_recording(const TyrexOptions &o, const ManifestEntry &entry, TyrexCalibrationCache &cache);

}  // namespace attitude
