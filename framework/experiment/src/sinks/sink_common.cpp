#include "sink_common.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <attitude/experiment/results.hpp>
#include <cstring>
#include <filesystem>

namespace attitude {

namespace fs = std::filesystem;
using namespace graph_yaml;

void parse_group_by(Ctx &c, const YAML::Node &e, const std::string &f, std::string &group_by) {
  const char *key = "group_by";
  if (!e[key]) return;
  std::string v;
  if (!get_string(c, e[key], f + "." + key, v)) return;
  static const std::vector<std::string> allowed = {"recording", "input", "motion",           "device",
                                                   "platform",  "user",  "mag_perturbation", "calibration",
                                                   "dataset",   "group", "condition"};
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
    c.error(e[key], f + "." + key, "'" + v + "': expected one of: " + join(allowed, ", "));
  else
    group_by = v;
}

void parse_print(Ctx &c, const YAML::Node &e, const std::string &f, bool &print) {
  if (e["print"]) get_bool(c, e["print"], f + ".print", print);
}

namespace {

// `out` without a .csv, .md or .json extension.
std::string table_base(std::string base) {
  for (const char *ext : {".csv", ".md", ".json"})
    if (base.size() > std::strlen(ext) && base.compare(base.size() - std::strlen(ext), std::strlen(ext), ext) == 0)
      base.resize(base.size() - std::strlen(ext));
  return base;
}

}  // namespace

void emit_table(const Table &t, const std::string &out, bool print, const std::string &suffix, RunEnd &end) {
  RunSummary &s = end.summary;
  if (print && end.print) end.print(t.to_text());
  if (out.empty()) return;
  const std::string base = table_base(out) + suffix;
  const fs::path name = fs::path(base).lexically_normal();
  const std::string path = (fs::path(end.out_dir) / base).string();
  try {
    write_file_atomic(path + ".csv", t.to_csv());
    write_file_atomic(path + ".md", t.to_markdown());
    write_file_atomic(path + ".json", t.to_json());
    for (const char *ext : {".csv", ".md", ".json"}) s.files.push_back(path + ext);
    // The tables of the output folder are the report's (a table written elsewhere is not).
    if (name.is_relative() && !name.empty() && *name.begin() != "..") end.tables.push_back({name.string(), t});
  } catch (const std::exception &e) {
    s.problems.push_back(e.what());
  }
}

std::vector<std::string> table_files(const std::string &out, const std::vector<std::string> &suffixes) {
  std::vector<std::string> files;
  if (out.empty()) return files;
  for (const auto &suffix : suffixes)
    for (const char *ext : {".csv", ".md", ".json"}) files.push_back(table_base(out) + suffix + ext);
  return files;
}

void parse_recording_files(Ctx &c, const YAML::Node &e, const std::string &f, std::string &dir,
                           std::vector<std::string> &recordings, std::size_t &every) {
  if (e["dir"] && get_string(c, e["dir"], f + ".dir", dir)) check_output_path(c, e["dir"], f + ".dir", dir, false);
  if (e["recordings"]) get_string_list(c, e["recordings"], f + ".recordings", recordings);
  if (e["every"]) {
    double v = 1;
    if (get_double(c, e["every"], f + ".every", v, 1, 1e9)) every = static_cast<std::size_t>(v);
  }
}

bool selected(const std::vector<std::string> &patterns, const std::string &recording) {
  if (patterns.empty()) return true;
  for (const auto &p : patterns)
    if (::fnmatch(p.c_str(), recording.c_str(), 0) == 0) return true;
  return false;
}

}  // namespace attitude
