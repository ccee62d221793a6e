// The report's "Filters" table from run.json's provenance (FilterProvenance): plugin id, version, file and
// its SHA-256, and every parameter as applied (defaults included); with several parameter sets, the values
// they share once and the swept ones per set. And the "Input files" list: each recording's files and sizes.
#include <algorithm>
#include <cmath>

#include "report_internal.hpp"

namespace attitude::report {
namespace {

std::string kv_text(const std::vector<std::pair<std::string, std::string>> &kv) {
  std::string s;
  for (const auto &[k, v] : kv) s += (s.empty() ? "" : ", ") + k + "=" + v;
  return s;
}

// The parameters of `f` as text: "k=v, ..." for one set; for several, the values they share, then each key
// that differs with its values ("beta=[0.02, 0.2] (2 sets)"); every set in full is listed below it.
std::string params_text(const FilterProvenance &f) {
  if (f.param_sets.empty()) return {};
  if (f.param_sets.size() == 1) return kv_text(f.param_sets[0]);
  std::vector<std::pair<std::string, std::string>> shared;
  std::vector<std::string> varying;
  for (std::size_t k = 0; k < f.param_sets[0].size(); ++k) {
    bool same = true;
    for (const auto &set : f.param_sets) same = same && k < set.size() && set[k] == f.param_sets[0][k];
    if (same)
      shared.push_back(f.param_sets[0][k]);
    else
      varying.push_back(f.param_sets[0][k].first);
  }
  // Each swept key with its values in the order of the sets, as a graph writes a sweep: beta=[0.02, 0.2].
  std::string s = kv_text(shared);
  for (const auto &key : varying) {
    std::vector<std::string> values;
    for (const auto &set : f.param_sets)
      for (const auto &[k, v] : set)
        if (k == key && std::find(values.begin(), values.end(), v) == values.end()) values.push_back(v);
    std::string list;
    for (const auto &v : values) list += (list.empty() ? "" : ", ") + v;
    s += (s.empty() ? "" : ", ") + key + "=[" + list + "]";
  }
  s += " (" + std::to_string(f.param_sets.size()) + " sets)";
  return s;
}

}  // namespace

void filters_from_provenance(std::string &o, const ReportData &d, Palette &palette) {
  const RunSummary &r = d.run;
  o += "<details open><summary>Filters</summary><div class=\"scroll\"><table><thead><tr><th>filter</th><th>plugin</th>"
       "<th>version</th><th>parameters (as run, defaults included)</th><th class=\"num\">jobs ok</th><th class=\"num\">"
       "time/sample<span class=\"unit\">µs</span></th></tr></thead><tbody>";
  for (std::size_t fi = 0; fi < r.filters.size(); ++fi) {
    const FilterProvenance &f = r.filters[fi];
    std::size_t n = 0, ok = 0, timed = 0;
    double sum = 0;
    for (const auto &j : r.jobs)
      if (j.filter_index == fi) {
        ++n;
        ok += j.ok ? 1 : 0;
        if (j.ok && j.samples) sum += j.seconds / static_cast<double>(j.samples) * 1e6, ++timed;
      }
    std::string params = params_text(f);
    if (f.frame == "ned") params += (params.empty() ? "" : ", ") + std::string("frame=ned");
    if (f.gated) params += (params.empty() ? "" : "; ") + std::string("gated");
    const bool one_label = std::find(d.filter_labels.begin(), d.filter_labels.end(), f.name) != d.filter_labels.end();
    o +=
        "<tr><td>" +
        (one_label ? "<span class=\"dot\" style=\"background:" + palette.color(f.name) + "\"></span>" : std::string()) +
        esc(f.name) + "</td><td title=\"" + esc(f.file) + "\">" + esc(f.plugin) +
        "<div class=\"muted\" style=\"font-size:11px\">" + esc(f.file) + "</div>" +
        (f.sha256.empty()
             ? std::string()
             : "<div class=\"muted\" style=\"font-size:11px\" title=\"SHA-256 of the plugin file\">sha256 " +
                   esc(f.sha256) + "</div>") +
        "</td><td>" + esc(f.version) + "</td><td class=\"wrap\">" +
        (params.empty() ? "<span class=\"muted\">no parameters</span>" : esc(params)) + "</td><td class=\"num\">" +
        std::to_string(ok) + "/" + std::to_string(n) + "</td><td class=\"num\">" +
        (timed ? fixed(sum / static_cast<double>(timed), 3) : "–") + "</td></tr>";
    // Each set in full when there are several (the table above names only what they share).
    if (f.param_sets.size() > 1)
      for (std::size_t s = 0; s < f.param_sets.size(); ++s)
        o += "<tr class=\"sub\"><td></td><td colspan=\"3\" class=\"wrap muted\">set " + std::to_string(s) + ": " +
             esc(kv_text(f.param_sets[s])) + "</td><td></td><td></td></tr>";
  }
  o += "</tbody></table></div></details>";
}

void input_files_list(std::string &o, const RunSummary &r) {
  std::size_t count = 0;
  uint64_t bytes = 0;
  for (const auto &x : r.recordings)
    for (const auto &f : x.files) ++count, bytes += f.bytes;
  if (!count) return;
  o += "<details><summary>Input files (" + std::to_string(count) + ", " + fixed(static_cast<double>(bytes) / 1e6, 1) +
       " MB)</summary><div class=\"scroll\"><table class=\"compact\"><thead><tr><th>recording</th><th>file</th>"
       "<th class=\"num\">bytes</th></tr></thead><tbody>";
  for (const auto &x : r.recordings)
    for (std::size_t k = 0; k < x.files.size(); ++k)
      o += "<tr><td>" + (k ? std::string() : esc(x.name)) + "</td><td class=\"wrap\">" + esc(x.files[k].path) +
           "</td><td class=\"num\">" + std::to_string(x.files[k].bytes) + "</td></tr>";
  o += "</tbody></table></div></details>";
}

}  // namespace attitude::report
