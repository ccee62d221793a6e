#include <attitude/core/error.hpp>
#include <attitude/core/path_nocase.hpp>
#include <attitude/sensors/align.hpp>
#include <attitude/sensors/earth_reference.hpp>
#include <attitude/smartphone/pipeline.hpp>

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace attitude {
namespace {

namespace fs = std::filesystem;

constexpr const char *kCitation =
    "T. Michel, H. Fourati, P. Geneves, N. Layaida, \"A comparative analysis of attitude estimation for pedestrian "
    "navigation with smartphones\", IPIN 2015; data: tyrex-team/benchmarks-attitude-smartphones (Inria, CeCILL v2.1)";

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool accepts(const std::vector<std::string> &allowed, const std::string &v) {
  if (allowed.empty()) return true;
  return std::any_of(allowed.begin(), allowed.end(), [&](const std::string &a) { return iequals(a, v); });
}

bool matches(const std::vector<std::string> &patterns, const std::string &name) {
  return std::any_of(patterns.begin(), patterns.end(),
                     [&](const std::string &p) { return ::fnmatch(lower(p).c_str(), lower(name).c_str(), 0) == 0; });
}

const Vec3Stream &pick(const Vec3Stream &os, const Vec3Stream &raw, bool use_os) { return use_os && !os.empty() ? os : raw; }

// The stream a sensor is aligned from, after the calibration choice.
Vec3Stream choose(CalibrationChoice c, const Vec3Stream &raw, const Vec3Stream &os, const SensorCalibration *own) {
  switch (c) {
    case CalibrationChoice::raw: return raw;
    case CalibrationChoice::os: return pick(os, raw, true);
    case CalibrationChoice::own: return apply_calibration(raw, *own);
    case CalibrationChoice::os_else_raw: return pick(os, raw, true);
    case CalibrationChoice::os_else_own: return os.empty() ? apply_calibration(raw, *own) : os;
  }
  return raw;
}

bool needs_own(CalibrationChoice c) { return c == CalibrationChoice::own || c == CalibrationChoice::os_else_own; }

// The reference's bad-frame mask (interpNoValues in getAttitudeErrors), step for step: 1 for each of the
// sorted times `x` it drops, given the mocap frame times `ft` and their bad flags. For each frame k before the
// last (1-based below, as the reference), with i the first sample at or after ft(k): if k is bad, it drops
// the samples from i back while > ft(k-1) (0 for k = 1) and from i on while < ft(k+1); then i moves past
// ft(k+1). The intent is the samples strictly between ft(k-1) and ft(k+1), but:
//  * i itself is dropped even when it is at or after ft(k+1), i.e. when no sample falls in [ft(k), ft(k+1)).
//    That never happens at 100 Hz (60 Hz frames), sometimes at 40 Hz, and at 10 and 2 Hz it is the rule: every
//    bad frame drops the next grid sample, however far (a 2 Hz recording with 50 scattered lost frames loses
//    up to 50 of its ~230 scored samples).
//  * the loop stops once i is the window's last sample or k the last frame: the frames after that drop
//    nothing, so the last sample, and any sample past the last frame, stay unless an earlier frame's sweep
//    reached them. Inside a hand-listed interval that runs to the end (Guillaume_Nexus5_NoDist_AR, 64-120 s)
//    the last sample (the last two at 100 Hz) is scored, at every rate.
std::vector<uint8_t> reference_dropped(const std::vector<double> &ft, const std::vector<uint8_t> &bad,
                                       const std::vector<double> &x) {
  const std::size_t nm = x.size(), nr = ft.size();
  std::vector<uint8_t> dropped(nm, 0);
  std::size_t im = 1, ir = 1;  // 1-based, as the reference
  while (im < nm && ir < nr) {
    const double next = ft[ir];  // ft(ir + 1)
    if (bad[ir - 1]) {
      const double last = ir >= 2 ? ft[ir - 2] : 0.0;
      for (std::size_t i = im; i >= 1 && x[i - 1] > last; --i) dropped[i - 1] = 1;
      for (std::size_t i = im; i <= nm && x[i - 1] < next; ++i) dropped[i - 1] = 1;
    }
    while (im <= nm && x[im - 1] < next) ++im;
    ++ir;
  }
  return dropped;
}

// The truth the reference scores at time t inside a segment with one lost frame (interpQuaternion's slerp
// of a good frame and a lost frame's [0 0 0 0]): the dot product is 0, so the half angle is pi / 2 and the
// slerp gives sin((1 - u) pi / 2) qa + sin(u pi / 2) qb, u in [0, 1] along the segment. Returns the good
// frame's unit quaternion and that factor (its norm); false when t is outside the frames or both are lost.
bool reference_lost_frame(const QuatStream &frames, double t, Quat &q, double &norm) {
  const auto hi = std::lower_bound(frames.t.begin(), frames.t.end(), t);
  if (hi == frames.t.begin() || hi == frames.t.end()) return false;
  const std::size_t b = static_cast<std::size_t>(hi - frames.t.begin()), a = b - 1;
  const double u = (t - frames.t[a]) / (frames.t[b] - frames.t[a]);
  const bool good_a = is_finite(frames.q[a]), good_b = is_finite(frames.q[b]);
  if (good_a == good_b) return false;
  q = good_a ? frames.q[a] : frames.q[b];
  norm = std::sin((good_a ? 1.0 - u : u) * M_PI / 2.0);
  return true;
}

}  // namespace

bool parse_calibration_choice(const std::string &s, CalibrationChoice &c) {
  const std::string l = lower(s);
  if (l == "raw") c = CalibrationChoice::raw;
  else if (l == "os") c = CalibrationChoice::os;
  else if (l == "own") c = CalibrationChoice::own;
  else if (l == "os-else-raw" || l == "osr") c = CalibrationChoice::os_else_raw;
  else if (l == "os-else-own" || l == "oso") c = CalibrationChoice::os_else_own;
  else return false;
  return true;
}

const char *calibration_choice_name(CalibrationChoice c) {
  switch (c) {
    case CalibrationChoice::raw: return "raw";
    case CalibrationChoice::os: return "os";
    case CalibrationChoice::own: return "own";
    case CalibrationChoice::os_else_raw: return "osR";
    case CalibrationChoice::os_else_own: return "osO";
  }
  return "?";
}

bool parse_os_reference(const std::string &s, OsReference &r) {
  const std::string l = lower(s);
  if (l == "code") r = OsReference::code;
  else if (l == "true-north" || l == "true_north") r = OsReference::true_north;
  else if (l == "none") r = OsReference::none;
  else return false;
  return true;
}

std::vector<ManifestEntry> tyrex_selection(const TyrexOptions &o, std::vector<std::string> &notices) {
  const std::string manifest = o.manifest.empty() ? (fs::path(o.root) / "manifest.csv").string() : o.manifest;
  const std::vector<ManifestEntry> all = read_tyrex_manifest(manifest);
  std::vector<ManifestEntry> out;
  std::size_t selected = 0;
  for (const ManifestEntry &e : all) {
    if (!matches(o.recordings, e.recording) || !accepts(o.motions, e.motion) || !accepts(o.devices, e.device) ||
        !accepts(o.platforms, platform_name(e.platform)) || !accepts(o.users, e.user))
      continue;
    if (!o.mag_perturbation.empty() &&
        std::find(o.mag_perturbation.begin(), o.mag_perturbation.end(), e.mag_perturbation ? 1 : 0) == o.mag_perturbation.end())
      continue;
    ++selected;
    if (!find_path_nocase(o.root, e.folder) || !find_path_nocase(o.root, e.gt_file)) continue;
    out.push_back(e);
  }
  if (out.size() < selected)
    notices.push_back(manifest + ": " + std::to_string(out.size()) + " of the " + std::to_string(selected) +
                      " selected recordings are present under " + o.root);
  return out;
}

std::shared_ptr<const CalibrationSet> TyrexCalibrationCache::get(const TyrexTrial &t, double mag_norm_uT, double gravity,
                                                                 std::vector<std::string> *warnings) {
  const std::string key = t.calib_acc_folder + "|" + t.calib_gyr_folder + "|" + t.calib_mag_folder;
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = sets_.find(key);
  if (it == sets_.end()) {
    Entry entry;
    auto set = std::make_shared<CalibrationSet>();
    set->name = t.entry.calib_set;
    PhoneReadOptions read;
    read.times = TimeOrder::file_order;
    auto with_folder = [&](const std::string &folder, auto &&fn) {
      try {
        PhoneRecording p = read_phone_recording(folder, read);
        for (std::string &w : p.warnings) entry.warnings.push_back("calibration set " + set->name + ": " + w);
        return fn(p);
      } catch (const std::exception &e) {
        throw Error("calibration from " + folder + ": " + e.what());
      }
    };
    set->accelerometer = with_folder(t.calib_acc_folder, [&](const PhoneRecording &p) {
      AccCalibrationOptions opt;
      opt.gravity = gravity;
      opt.detection.file_order = true;
      return calibrate_accelerometer(p.accelerometer, opt).calibration;
    });
    set->gyroscope = with_folder(t.calib_gyr_folder, [&](const PhoneRecording &p) {
      GyroStaticOptions opt;
      opt.file_order = true;
      return calibrate_gyroscope(p.gyroscope, opt).calibration;
    });
    set->magnetometer = with_folder(t.calib_mag_folder, [&](const PhoneRecording &p) {
      MagCalibrationOptions opt;
      opt.reference_norm = mag_norm_uT;
      opt.file_order = true;
      return calibrate_magnetometer(p.magnetometer, opt).calibration;
    });
    entry.set = set;
    it = sets_.emplace(key, std::move(entry)).first;
  }
  if (warnings) warnings->insert(warnings->end(), it->second.warnings.begin(), it->second.warnings.end());
  return it->second.set;
}

namespace {

// The phone's three streams on the grid (phone clock), the estimate times on the mocap clock.
struct OnGrid {
  std::vector<double> grid, t;  // s: phone clock, mocap clock (grid + the time alignment)
  std::vector<Vec3> a, w, m;    // held (the magnetometer maybe extrapolated); NaN where stale and dropped
  std::vector<Quat> os;         // the OS attitude slerped, NaN where none
  std::vector<uint8_t> held_a, held_w, held_m;  // 1: no new reading since the previous grid time (held_mask)
  std::size_t stale_a = 0, stale_w = 0, stale_m = 0;
  Span span;
};

// Grid on the phone clock, every sensor held (or the magnetometer extrapolated).
OnGrid on_grid(const TyrexOptions &o, const PhoneRecording &p, const Vec3Stream &acc, const Vec3Stream &gyr,
               const Vec3Stream &mag) {
  OnGrid g;
  g.span = common_span({&acc, &gyr, &mag});
  g.grid = uniform_grid(g.span.first, g.span.last, o.rate_hz);
  const double max_age = o.gaps == TyrexOptions::Gaps::drop ? o.max_hold_s : 0.0;
  g.a = hold(acc, g.grid, max_age);
  g.w = hold(gyr, g.grid, max_age);
  g.m = o.extrapolate_mag ? extrapolate_linear(mag, g.grid, max_age) : hold(mag, g.grid, max_age);
  g.held_a = held_mask(acc, g.grid);
  g.held_w = held_mask(gyr, g.grid);
  g.held_m = held_mask(mag, g.grid);
  g.stale_a = count_stale(acc, g.grid, o.max_hold_s);
  g.stale_w = count_stale(gyr, g.grid, o.max_hold_s);
  g.stale_m = count_stale(mag, g.grid, o.max_hold_s);
  g.os = p.os_attitude.empty() ? std::vector<Quat>(g.grid.size(), nan_quat()) : slerp_truth(p.os_attitude, g.grid);
  g.t.resize(g.grid.size());
  for (std::size_t k = 0; k < g.grid.size(); ++k) g.t[k] = g.grid[k] + p.time_alignment_s;
  return g;
}

// The samples at the estimate times (integral nanosecond steps when 1e9 / rate is an integer), and the steps
// the gate's timers use.
void fill_samples(Recording &r, const TyrexOptions &o, const OnGrid &g, double tau, const Quat &device_from_os) {
  const double step_ns = 1e9 / o.rate_hz;
  const bool integral = std::fabs(step_ns - std::round(step_ns)) < 1e-6;
  const int64_t t0_ns = std::llround(g.t[0] * 1e9);
  // The steps as the reference computes them, for the gate's timers (Recording::step_s): the differences in
  // double of its estimate times, a grid started on the mocap clock, (first + tau) + k / rate with 1 / rate
  // rounded first (t_ns would make the gate's ties at 10 and 2 Hz exact). Measured on the 84 development
  // recordings (within 0.1 deg in QAD, yaw, pitch, roll), MichelEkfF / MichelObsF: 10 Hz 81 / 83 (72 / 82 with
  // t_ns), 2 Hz 83 / 84 (77 / 82), 40 Hz 84 / 84 (83 / 84); the differences of t above give 79 / 82, 82 / 83,
  // 83 / 84, and (first + tau) + k / rate 74 / 82, 83 / 84, 82 / 84.
  r.step_s.assign(g.grid.size(), 0.0);
  {
    const double start = g.grid[0] + tau, step = 1.0 / o.rate_hz;
    for (std::size_t k = 1; k < g.grid.size(); ++k)
      r.step_s[k] = (start + static_cast<double>(k) * step) - (start + static_cast<double>(k - 1) * step);
  }
  r.samples.reserve(g.grid.size());
  for (std::size_t k = 0; k < g.grid.size(); ++k) {
    att_sample s =
        make_sample(integral ? t0_ns + static_cast<int64_t>(k) * std::llround(step_ns) : std::llround(g.t[k] * 1e9));
    // A sensor without a recent sample (see max_hold_s) is absent from this sample.
    s.valid = (g.w[k].allFinite() ? uint32_t{ATT_S_GYRO} : 0u) | (g.a[k].allFinite() ? uint32_t{ATT_S_ACCEL} : 0u) |
              (g.m[k].allFinite() ? uint32_t{ATT_S_MAG} : 0u);
    // A sensor present but without a new reading since the previous sample: held (or extrapolated).
    s.valid |= ((s.valid & ATT_S_GYRO) && g.held_w[k] ? uint32_t{ATT_S_GYRO_HELD} : 0u) |
               ((s.valid & ATT_S_ACCEL) && g.held_a[k] ? uint32_t{ATT_S_ACCEL_HELD} : 0u) |
               ((s.valid & ATT_S_MAG) && g.held_m[k] ? uint32_t{ATT_S_MAG_HELD} : 0u);
    s.gyro = to_att(g.w[k]);
    s.accel = to_att(g.a[k]);
    s.mag = to_att(g.m[k]);
    if (is_finite(g.os[k])) {
      s.valid |= ATT_S_DEVICE_ATTITUDE;
      s.device_q = to_att((device_from_os * g.os[k]).normalized());
    }
    r.samples.push_back(s);
  }
}

// Ground truth at the estimate times; the window, the reference's bad-frame mask and the 5 s convergence
// cut make the score mask, in the reference's order (getAttitudeErrors, then the caller's cut). Returns how
// many kept samples lie beside a lost mocap frame and are not scored.
std::size_t fill_truth(Recording &r, const TyrexOptions &o, const TyrexTrial &trial, const std::vector<double> &t) {
  r.truth = slerp_truth(trial.truth.attitude, t);
  r.score_mask.assign(t.size(), 0);
  std::vector<std::size_t> rows;  // the window's samples
  std::vector<double> row_t;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= o.window_start_s && t[k] <= o.window_end_s) {
      rows.push_back(k);
      row_t.push_back(t[k]);
    }
  // The mask: the reference's, quirks included (reference_dropped). Against the strict mask (the samples
  // strictly between the frames around a bad frame) it moves the per-recording scores at 10 and 2 Hz by up to
  // 4.4 deg, and Guillaume_Nexus5_NoDist_AR's, whose last sample it scores (below), by 0.04 deg at 100 Hz and
  // 0.87 deg at 2 Hz (Madgwick). With it, the 84 development recordings within 0.1 deg of the reference in all
  // four scores went from 22 to 84 (2 Hz) and from 77 to 83 (10 Hz) for Madgwick, and alike for the others.
  std::vector<uint8_t> frame_bad(trial.truth.attitude.size());
  for (std::size_t i = 0; i < frame_bad.size(); ++i) frame_bad[i] = is_finite(trial.truth.attitude.q[i]) ? 0 : 1;
  const std::vector<uint8_t> dropped = reference_dropped(trial.truth.attitude.t, frame_bad, row_t);
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (!dropped[i]) kept.push_back(rows[i]);
  // The cut: from the kept sample closest to skip_s (the reference takes it among the rows left by the mask).
  std::size_t first = kept.size();
  double best = INFINITY;
  for (std::size_t i = 0; i < kept.size(); ++i)
    if (std::fabs(t[kept[i]] - o.skip_s) < best) {
      best = std::fabs(t[kept[i]] - o.skip_s);
      first = i;
    }
  // A kept sample on a hand-listed frame is scored against that frame's attitude, which the reference keeps
  // (only its bad flag is set). One beside a lost frame the reference scores against its slerp with
  // [0 0 0 0], a non-unit quaternion: with lost_frames: as_reference, so is it here (reference_lost_frame);
  // otherwise it is not scored. Once on the development set: 10 Hz, Guillaume_iPhone5_Dist_Swinging at
  // 119.86 s, 0.10 deg of that recording's QAD.
  const bool lost_as_reference = o.lost_frames == TyrexOptions::LostFrames::as_reference;
  std::vector<Quat> as_read;
  std::size_t on_lost_frame = 0;
  for (std::size_t i = first; i < kept.size(); ++i) {
    const std::size_t k = kept[i];
    if (!is_finite(r.truth[k])) {
      if (as_read.empty()) as_read = slerp_truth(trial.attitude_as_read, t);
      r.truth[k] = as_read[k];
    }
    if (!is_finite(r.truth[k]) && lost_as_reference) {
      double norm = 1.0;
      if (reference_lost_frame(trial.attitude_as_read, t[k], r.truth[k], norm)) {
        if (r.truth_norm.empty()) r.truth_norm.assign(t.size(), 1.0);
        r.truth_norm[k] = norm;
      }
    }
    if (is_finite(r.truth[k])) r.score_mask[k] = 1;
    else if (!trial.truth.attitude.t.empty() && t[k] <= trial.truth.attitude.t.back()) ++on_lost_frame;
  }
  return on_lost_frame;
}

void describe(Recording &r, const TyrexOptions &o, const ManifestEntry &entry, std::size_t grid_samples) {
  r.info["dataset"] = "tyrex-smartphone-benchmark";
  r.info["license"] = "CeCILL-2.1";
  r.info["citation"] = kCitation;
  r.info["platform"] = platform_name(entry.platform);
  r.info["device"] = entry.device;
  r.info["user"] = entry.user;
  r.info["motion"] = entry.motion;
  r.info["mag_perturbation"] = entry.mag_perturbation ? "1" : "0";
  r.info["calib_set"] = entry.calib_set;
  r.info["calibration"] = std::string(calibration_choice_name(o.mag)) + "/" + calibration_choice_name(o.gyr) + "/" +
                          calibration_choice_name(o.acc);
  r.info["grid_samples"] = std::to_string(grid_samples);
}

// What the grid and the truth left out: stale sensors, a stream ending early, samples beside a lost frame or
// after the ground truth ends.
void warn(Recording &r, const TyrexOptions &o, const TyrexTrial &trial, const OnGrid &g, const Vec3Stream &acc,
          const Vec3Stream &gyr, const Vec3Stream &mag, std::size_t on_lost_frame) {
  const bool drop = o.gaps == TyrexOptions::Gaps::drop;
  auto warn_stale = [&](std::size_t n, const Vec3Stream &st) {
    if (!n) return;
    char age[32];
    std::snprintf(age, sizeof age, "%g", o.max_hold_s);
    r.warnings.push_back(std::to_string(n) + " grid samples " + (drop ? "without the " : "hold a stale ") + st.name +
                         " (no sample in the last " + age + " s; gaps: " + (drop ? "drop" : "hold") + ")");
  };
  warn_stale(g.stale_w, gyr);
  warn_stale(g.stale_a, acc);
  warn_stale(g.stale_m, mag);
  for (const Vec3Stream *st : {&acc, &gyr, &mag})
    if (st->t.back() < g.span.last + 1e-9 && std::min({acc.t.back(), gyr.t.back(), mag.t.back()}) == st->t.back() &&
        std::max({acc.t.back(), gyr.t.back(), mag.t.back()}) - st->t.back() > 1.0)
      r.warnings.push_back("the " + st->name + " ends " +
                           std::to_string(std::max({acc.t.back(), gyr.t.back(), mag.t.back()}) - st->t.back()) +
                           " s before the other streams: the grid stops there");
  std::size_t beyond_truth = 0;
  for (std::size_t k = 0; k < g.t.size(); ++k)
    if (g.t[k] >= o.window_start_s && g.t[k] <= o.window_end_s && !trial.truth.attitude.t.empty() &&
        g.t[k] > trial.truth.attitude.t.back() + 1.0 / std::max(1.0, trial.truth.frame_rate_hz))
      ++beyond_truth;
  if (on_lost_frame)
    r.warnings.push_back(std::to_string(on_lost_frame) + " samples the reference's bad-frame mask keeps fall next to a lost "
                         "mocap frame (the reference scores them against [0 0 0 0]): not scored");
  if (beyond_truth)
    r.warnings.push_back(std::to_string(beyond_truth) + " samples of the scored window lie after the ground truth ends (not scored)");
}

}  // namespace

Recording build_tyrex_recording(const TyrexOptions &o, const ManifestEntry &entry, TyrexCalibrationCache &cache) {
  if (!(o.rate_hz > 0) || !std::isfinite(o.rate_hz)) throw Error(entry.recording + ": rate must be positive");
  const TyrexTrial trial = read_tyrex_trial(o.root, entry);
  const PhoneRecording &p = trial.phone;
  if (!p.has_time_alignment) throw Error(p.folder + ": timeAlignment.txt is missing (the phone -> mocap offset)");
  const EarthReference ref = tyrex_reference(o.wmm_folder);

  std::shared_ptr<const CalibrationSet> own;
  std::vector<std::string> calibration_warnings;
  if (needs_own(o.acc) || needs_own(o.gyr) || needs_own(o.mag))
    own = cache.get(trial, ref.mag_ref_uT.norm(), ref.gravity, &calibration_warnings);
  // The OS gyro exists on Android only (on iOS "os" is the raw stream); the OS never calibrates the
  // accelerometer for the benchmark ("os" accelerometer = raw).
  const Vec3Stream none;
  const Vec3Stream acc = choose(o.acc, p.accelerometer, none, own ? &own->accelerometer : nullptr);
  const Vec3Stream gyr = choose(o.gyr, p.gyroscope, p.gyroscope_calibrated, own ? &own->gyroscope : nullptr);
  const Vec3Stream mag = choose(o.mag, p.magnetometer, p.magnetometer_calibrated, own ? &own->magnetometer : nullptr);
  const OnGrid g = on_grid(o, p, acc, gyr, mag);

  Recording r;
  r.name = entry.recording;
  r.source = p.folder;
  r.inputs = {p.folder, trial.truth_file, ref.model_file};
  if (own)
    for (const std::string *f : {&trial.calib_acc_folder, &trial.calib_gyr_folder, &trial.calib_mag_folder})
      if (!f->empty() && std::find(r.inputs.begin(), r.inputs.end(), *f) == r.inputs.end()) r.inputs.push_back(*f);
  r.rate_hz = o.rate_hz;
  r.has_reference = true;
  r.mag_ref = ref.mag_ref_uT;
  r.gravity = ref.gravity;
  r.output_rotation = true_from_magnetic(ref.declination_rad);
  Quat device_from_os = Quat::Identity();  // device_q = device_from_os (x) q_os
  switch (o.os_reference) {
    case OsReference::code: device_from_os = rot_z(2.0 * ref.declination_rad); break;
    case OsReference::true_north: break;
    case OsReference::none: device_from_os = rot_z(ref.declination_rad); break;
  }
  fill_samples(r, o, g, p.time_alignment_s, device_from_os);
  const std::size_t on_lost_frame = fill_truth(r, o, trial, g.t);
  describe(r, o, entry, g.grid.size());
  r.warnings.insert(r.warnings.end(), calibration_warnings.begin(), calibration_warnings.end());
  warn(r, o, trial, g, acc, gyr, mag, on_lost_frame);
  check_recording(r);
  return r;
}

}  // namespace attitude
