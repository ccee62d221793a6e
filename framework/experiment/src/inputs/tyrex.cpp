// The `tyrex` input kind: the smartphone benchmark's recordings, selected from its manifest, each built by
// the smartphone pipeline (readers, calibration, alignment onto one grid).
#include <attitude/experiment/builtin_kinds.hpp>

#include "../kind_registry.hpp"

namespace attitude {
namespace {

using namespace graph_yaml;

void parse_tyrex(Ctx &c, const YAML::Node &e, const std::string &f, TyrexOptions &t) {
  if (!e["root"])
    c.error(e, f + ".root", "missing (the folder holding android/, ios/, qualisys/, manifest.csv)");
  else
    get_string(c, e["root"], f + ".root", t.root);
  if (e["manifest"]) get_string(c, e["manifest"], f + ".manifest", t.manifest);
  if (!e["wmm"])
    c.error(e, f + ".wmm", "missing (the folder of the World Magnetic Model .COF files)");
  else
    get_string(c, e["wmm"], f + ".wmm", t.wmm_folder);
  if (e["recordings"]) {
    t.recordings.clear();
    get_string_list(c, e["recordings"], f + ".recordings", t.recordings);
  }
  if (e["motions"]) get_string_list(c, e["motions"], f + ".motions", t.motions);
  if (e["devices"]) get_string_list(c, e["devices"], f + ".devices", t.devices);
  if (e["platforms"]) get_string_list(c, e["platforms"], f + ".platforms", t.platforms);
  if (e["users"]) get_string_list(c, e["users"], f + ".users", t.users);
  if (const YAML::Node m = e["mag_perturbation"]) {
    std::vector<std::string> v;
    get_string_list(c, m, f + ".mag_perturbation", v);
    for (const auto &x : v) {
      if (x == "0" || x == "1")
        t.mag_perturbation.push_back(x == "1" ? 1 : 0);
      else
        c.error(m, f + ".mag_perturbation", "'" + x + "': expected 0 or 1");
    }
  }
  if (e["rate_hz"]) get_double(c, e["rate_hz"], f + ".rate_hz", t.rate_hz, 0.1, 10000);
  if (const YAML::Node a = e["alignment"]) {
    std::string s;
    if (get_string(c, a, f + ".alignment", s)) {
      if (s == "hold")
        t.extrapolate_mag = false;
      else if (s == "extrapolate-mag")
        t.extrapolate_mag = true;
      else
        c.error(a, f + ".alignment", "'" + s + "': expected hold or extrapolate-mag");
    }
  }
  if (const YAML::Node cal = e["calibration"]) {
    auto one = [&](const YAML::Node &n, const std::string &field, CalibrationChoice &choice) {
      std::string s;
      if (get_string(c, n, field, s) && !parse_calibration_choice(s, choice))
        c.error(n, field, "'" + s + "': expected raw, os, own, os-else-raw or os-else-own");
    };
    if (cal.IsScalar()) {
      one(cal, f + ".calibration", t.acc);
      t.gyr = t.mag = t.acc;
    } else if (cal.IsMap()) {
      check_keys(c, cal, f + ".calibration", {"accelerometer", "gyroscope", "magnetometer"});
      if (cal["accelerometer"]) one(cal["accelerometer"], f + ".calibration.accelerometer", t.acc);
      if (cal["gyroscope"]) one(cal["gyroscope"], f + ".calibration.gyroscope", t.gyr);
      if (cal["magnetometer"]) one(cal["magnetometer"], f + ".calibration.magnetometer", t.mag);
    } else {
      c.error(cal, f + ".calibration", "expected a choice or {accelerometer, gyroscope, magnetometer}");
    }
  }
  if (const YAML::Node w = e["window_s"]) {
    if (!w.IsSequence() || w.size() != 2)
      c.error(w, f + ".window_s", "expected [start, end] in seconds");
    else if (get_double(c, w[0], f + ".window_s[0]", t.window_start_s, -1e6, 1e6) &&
             get_double(c, w[1], f + ".window_s[1]", t.window_end_s, -1e6, 1e6) && t.window_end_s <= t.window_start_s)
      c.error(w, f + ".window_s", "the end must be after the start");
  }
  if (e["skip_s"]) get_double(c, e["skip_s"], f + ".skip_s", t.skip_s, -1e6, 1e6);
  if (const YAML::Node g = e["gaps"]) {
    std::string s;
    if (get_string(c, g, f + ".gaps", s)) {
      if (s == "drop")
        t.gaps = TyrexOptions::Gaps::drop;
      else if (s == "hold")
        t.gaps = TyrexOptions::Gaps::hold;
      else
        c.error(g, f + ".gaps", "'" + s + "': expected drop or hold");
    }
  }
  if (e["max_hold_s"]) get_double(c, e["max_hold_s"], f + ".max_hold_s", t.max_hold_s, 1e-6, 1e6);
  if (const YAML::Node l = e["lost_frames"]) {
    std::string s;
    if (get_string(c, l, f + ".lost_frames", s)) {
      if (s == "skip")
        t.lost_frames = TyrexOptions::LostFrames::skip;
      else if (s == "as_reference")
        t.lost_frames = TyrexOptions::LostFrames::as_reference;
      else
        c.error(l, f + ".lost_frames", "'" + s + "': expected skip or as_reference");
    }
  }
  if (const YAML::Node o = e["os_attitude"]) {
    std::string s;
    if (get_string(c, o, f + ".os_attitude", s) && !parse_os_reference(s, t.os_reference))
      c.error(o, f + ".os_attitude", "'" + s + "': expected code, true-north or none");
  }
}

class TyrexEntries : public RecordingList {
 public:
  TyrexEntries(const TyrexOptions &o, std::vector<ManifestEntry> entries) : options_(o), entries_(std::move(entries)) {}
  std::size_t size() const override { return entries_.size(); }
  std::string name(std::size_t i) const override { return entries_[i].recording; }
  Recording read(std::size_t i) const override { return build_tyrex_recording(options_, entries_[i], calibrations_); }

 private:
  const TyrexOptions &options_;
  std::vector<ManifestEntry> entries_;
  mutable TyrexCalibrationCache calibrations_;  // each calibration set computed once (thread-safe)
};

std::shared_ptr<const InputConfig> parse(Ctx &c, const YAML::Node &e, const std::string &f) {
  auto in = std::make_shared<TyrexInput>();
  parse_tyrex(c, e, f, in->options);
  return in;
}

}  // namespace

std::unique_ptr<RecordingList> TyrexInput::list(const InputSpec &in, std::vector<std::string> &notes,
                                                std::vector<std::string> &problems) const {
  std::vector<ManifestEntry> entries;
  try {
    entries = tyrex_selection(options, notes);
  } catch (const std::exception &e) {
    problems.push_back(in.pos.str() + ": input '" + in.name + "': " + e.what());
    return std::make_unique<TyrexEntries>(options, std::vector<ManifestEntry>());
  }
  if (entries.empty())
    problems.push_back(in.pos.str() + ": input '" + in.name + "': no recording selected under " + options.root);
  return std::make_unique<TyrexEntries>(options, std::move(entries));
}

InputKind tyrex_input_kind() {
  return {"tyrex",
          {"root", "manifest", "wmm", "recordings", "motions", "devices", "platforms", "users", "mag_perturbation",
           "rate_hz", "alignment", "calibration", "window_s", "skip_s", "gaps", "max_hold_s", "lost_frames", "os_attitude"},
          parse,
          {"dataset", "platform", "device", "user", "motion", "mag_perturbation", "calib_set", "calibration"}};
}

}  // namespace attitude
