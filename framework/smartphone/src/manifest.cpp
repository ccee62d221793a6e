// The smartphone benchmark's manifest and the trial loader (see tyrex.hpp).
#include <attitude/core/error.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/core/path_nocase.hpp>
#include <attitude/core/text_fields.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/smartphone/readers.hpp>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

namespace attitude {
namespace {

std::string trim(const std::string &s) {
  return std::string(trim_text(s, " \t\r\n"));
}

std::vector<std::string> split(const std::string &s, char d) {
  return as_strings(split_fields(s, d, " \t\r\n"));
}

}  // namespace

std::vector<TimeInterval> parse_time_intervals(const std::string &text, const std::string &where) {
  std::vector<TimeInterval> out;
  if (trim(text).empty()) return out;
  for (const std::string &part : split(text, ';')) {
    // "start-end"; both non-negative, so the separator is the first '-' after the first character.
    const std::size_t dash = part.find('-', 1);
    TimeInterval iv;
    if (part.empty() || dash == std::string::npos || !parse_number(trim(part.substr(0, dash)), iv.start) ||
        !parse_number(trim(part.substr(dash + 1)), iv.end))
      throw Error(where + ": interval '" + part + "' is not 'start-end' (seconds)");
    if (iv.end < iv.start) throw Error(where + ": interval '" + part + "' ends before it starts");
    out.push_back(iv);
  }
  return out;
}

std::vector<ManifestEntry> read_tyrex_manifest(const std::string &path) {
  const std::string text = read_file(path);
  std::istringstream in(text);
  std::string line;
  std::size_t lineno = 0;
  static const char *kCols[] = {"recording", "folder",   "gt_file",   "platform",  "user",      "device",       "mag_perturbation",
                                "motion",    "calib_set", "calib_acc", "calib_gyr", "calib_mag", "bad_intervals"};
  std::map<std::string, std::size_t> col;
  std::size_t ncols = 0;
  std::vector<ManifestEntry> out;
  std::map<std::string, std::size_t> seen;
  while (std::getline(in, line)) {
    ++lineno;
    if (trim(line).empty()) continue;
    const std::vector<std::string> f = split(line, ',');
    const std::string where = path + ":" + std::to_string(lineno);
    if (col.empty()) {
      for (std::size_t i = 0; i < f.size(); ++i) col[f[i]] = i;
      for (const char *c : kCols)
        if (!col.count(c)) throw Error(where + ": header has no column '" + c + "'");
      ncols = f.size();
      continue;
    }
    if (f.size() != ncols)
      throw Error(where + ": " + std::to_string(f.size()) + " fields, expected " + std::to_string(ncols) + " (as the header)");
    auto get = [&](const char *c, bool required) -> std::string {
      const std::string &v = f[col.at(c)];
      if (required && v.empty()) throw Error(where + ": column '" + std::string(c) + "' is empty");
      return v;
    };
    ManifestEntry e;
    e.line = lineno;
    e.recording = get("recording", true);
    e.folder = get("folder", true);
    e.gt_file = get("gt_file", true);
    try {
      e.platform = parse_platform(get("platform", true));
    } catch (const Error &err) {
      throw Error(where + ": column 'platform': " + err.what());
    }
    e.user = get("user", false);
    e.device = get("device", false);
    const std::string mp = get("mag_perturbation", true);
    if (mp != "0" && mp != "1") throw Error(where + ": column 'mag_perturbation' is '" + mp + "', expected 0 or 1");
    e.mag_perturbation = mp == "1";
    e.motion = get("motion", false);
    e.calib_set = get("calib_set", false);
    e.calib_acc = get("calib_acc", false);
    e.calib_gyr = get("calib_gyr", false);
    e.calib_mag = get("calib_mag", false);
    e.bad_intervals = parse_time_intervals(get("bad_intervals", false), where + ": column 'bad_intervals'");
    if (const auto it = seen.find(e.recording); it != seen.end())
      throw Error(where + ": recording '" + e.recording + "' already listed on line " + std::to_string(it->second));
    seen[e.recording] = lineno;
    out.push_back(std::move(e));
  }
  if (col.empty()) throw Error(path + ": empty file, expected the manifest's header line");
  return out;
}

const ManifestEntry &find_manifest_entry(const std::vector<ManifestEntry> &m, const std::string &recording) {
  for (const ManifestEntry &e : m)
    if (iequals(e.recording, recording)) return e;
  throw Error("manifest: no recording '" + recording + "'");
}

TyrexTrial read_tyrex_trial(const std::string &root, const ManifestEntry &entry) {
  TyrexTrial t;
  t.entry = entry;
  t.phone = read_phone_recording(resolve_path_nocase(root, entry.folder), entry.platform);
  t.truth_file = resolve_path_nocase(root, entry.gt_file);
  t.truth = read_qualisys(t.truth_file);
  t.attitude_as_read = t.truth.attitude;
  t.listed_bad_frames = apply_bad_intervals(t.truth, entry.bad_intervals);
  if (!entry.calib_acc.empty()) t.calib_acc_folder = resolve_path_nocase(root, entry.calib_acc);
  if (!entry.calib_gyr.empty()) t.calib_gyr_folder = resolve_path_nocase(root, entry.calib_gyr);
  if (!entry.calib_mag.empty()) t.calib_mag_folder = resolve_path_nocase(root, entry.calib_mag);
  return t;
}

}  // namespace attitude
