// The report page: header (what was run), tables with their bar charts, time plots per recording; and
// writing it (attitude/report/report.hpp).
#include <algorithm>
#include <array>
#include <attitude/core/error.hpp>
#include <attitude/io/table_writer.hpp>
#include <cctype>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <limits>
#include <set>

#include "report_internal.hpp"

namespace attitude::report {
namespace {

namespace fs = std::filesystem;

// The whole style of the page. System fonts only; nothing is fetched.
constexpr const char *kCss = R"CSS(
:root{--fg:#1f2328;--muted:#59636e;--line:#d8dee4;--soft:#eef1f4;--bg:#f5f7f9;--card:#fff;--accent:#0969da;
--best:#d7f5dd;--bestfg:#0f5323;--warn:#fff4e5;--warnline:#f0b35b}
*{box-sizing:border-box}
html{-webkit-text-size-adjust:100%}
body{margin:0;background:var(--bg);color:var(--fg);
font:14px/1.5 system-ui,-apple-system,"Segoe UI",Roboto,"Helvetica Neue","DejaVu Sans",Arial,sans-serif}
main{max-width:1024px;margin:0 auto;padding:28px 16px 56px}
header.top{background:linear-gradient(135deg,#1b2a41,#2f4a6d);color:#fff;border-radius:12px;padding:22px 28px;margin-bottom:18px}
header.top .kicker{text-transform:uppercase;letter-spacing:.08em;font-size:11px;opacity:.75}
header.top h1{margin:2px 0 6px;font-size:28px;line-height:1.2;font-weight:650}
header.top p{margin:4px 0;opacity:.92}
header.top .meta{display:flex;flex-wrap:wrap;gap:6px 18px;font-size:12.5px;opacity:.85;margin-top:10px}
header.top .meta b{font-weight:600}
nav.toc{display:flex;flex-wrap:wrap;gap:6px;margin:0 0 14px}
nav.toc a{font-size:12.5px;padding:3px 10px;border-radius:99px;background:#fff;border:1px solid var(--line);color:var(--fg);text-decoration:none}
nav.toc a:hover{border-color:var(--accent);color:var(--accent)}
section.card{background:var(--card);border:1px solid var(--line);border-radius:10px;padding:16px 22px 18px;margin:16px 0;
box-shadow:0 1px 2px rgba(31,35,40,.04)}
section.card>h2{font-size:18px;margin:0 0 2px;font-weight:620}
section.card>h2+.sub{color:var(--muted);font-size:12.5px;margin:0 0 12px}
h3{font-size:15px;margin:18px 0 6px;font-weight:620}
.muted{color:var(--muted)}
.note{color:var(--muted);font-size:12.5px;margin:6px 0 0}
.scroll{overflow-x:auto;max-width:100%;margin:8px 0}
section.card.wide{width:calc(100vw - 32px);max-width:1880px;position:relative;left:50%;transform:translateX(-50%)}
table{border-collapse:collapse;font-variant-numeric:tabular-nums;font-size:13px}
th,td{padding:4px 10px;text-align:left;white-space:nowrap;border-bottom:1px solid var(--soft)}
thead th{position:sticky;top:0;background:#f6f8fa;border-bottom:1px solid var(--line);font-weight:600;font-size:12.5px}
th .unit{font-weight:400;color:var(--muted);margin-left:3px}
tbody tr:hover td{background:#f6f9fc}
td.num,th.num{text-align:right}
td.best{background:var(--best);color:var(--bestfg);font-weight:650}
td.fail{color:#b42318;font-weight:600}
tr.mean td{border-top:1.5px solid var(--line);background:#fafbfc;font-weight:600}
tr.grp td{border-top:1.5px solid var(--line)}
td.wrap{white-space:normal;min-width:14em}
table.compact th,table.compact td{padding:4px 8px}
.dot{display:inline-block;width:10px;height:10px;border-radius:3px;margin-right:7px;vertical-align:-1px}
figure{margin:18px 0 6px}
figcaption{font-weight:600;font-size:13.5px;margin-bottom:2px}
figcaption .muted{font-weight:400}
svg{display:block;max-width:100%;height:auto;font-family:inherit}
svg .tk{font-size:11px;fill:#57606a}
svg .tk.mean{font-weight:700;fill:#1f2328}
svg .ax{font-size:12px;fill:#1f2328;font-weight:600}
svg .lg{font-size:12px;fill:#1f2328}
svg .val{font-size:10px;fill:#3d444d}
svg .na{font-size:12px;fill:#b42318}
.multiples{display:grid;grid-template-columns:repeat(auto-fill,minmax(440px,1fr));gap:6px 14px}
.chips{display:flex;flex-wrap:wrap;gap:6px;margin:2px 0 8px}
.chip{font-size:12px;background:var(--soft);border-radius:99px;padding:1px 9px;color:#3d444d}
.chip b{font-weight:600}
.chip .dot{width:8px;height:8px;margin:0 4px 0 2px;vertical-align:0}
.problems{background:var(--warn);border-color:var(--warnline)}
.problems li{font-family:ui-monospace,"DejaVu Sans Mono",monospace;font-size:12px;white-space:pre-wrap}
details>summary{cursor:pointer;font-weight:600;margin:8px 0 4px}
.cite{font-size:12.5px;margin:4px 0}
footer{color:var(--muted);font-size:12px;text-align:center;margin-top:28px}
@media print{body{background:#fff}section.card{box-shadow:none;break-inside:avoid}header.top{color:#000;background:none;border:1px solid #999}}
)CSS";

std::string anchor(const std::string &s) {
  std::string o;
  for (char c : s)
    o += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(static_cast<unsigned char>(c)))
                                                     : '-';
  return o;
}


std::string dot(const std::string &color) {
  return "<span class=\"dot\" style=\"background:" + color + "\"></span>";
}

std::string written_text(const WrittenValue &w) {
  switch (w.kind) {
    case WrittenValue::kScalar:
      return w.scalar;
    case WrittenValue::kRange:
      return fixed(w.from, 10) + "…" + fixed(w.to, 10) + " step " + fixed(w.step, 10);
    case WrittenValue::kList: {
      std::string s = "[";
      for (std::size_t i = 0; i < w.items.size(); ++i) s += (i ? ", " : "") + written_text(w.items[i]);
      return s + "]";
    }
  }
  return {};
}

std::string gate_text(const GateSpec &g) {
  const GateOptions &o = g.options;
  std::string s = "mag gate: |m| outside ±" + fixed(o.threshold_uT, 3) + " µT";
  if (o.wait) s += ", wait " + fixed(o.wait_s, 3) + " s";
  if (o.replay)
    s += ", replay " + fixed(o.replay_s, 3) + " s (state " +
         (o.buffer == GateOptions::Buffer::kAfter ? "after" : "before") + " update" +
         (o.repeat_oldest ? ", oldest twice" : "") + ")";
  for (const auto &p : g.replay_params) s += ", " + p.key + "=" + written_text(p.written) + " in replay";
  return s;
}

std::string info_value(const std::string &key, const std::string &v) {
  if (key == "mag_perturbation") return v == "1" ? "yes" : v == "0" ? "no" : v;
  return v;
}

// ------------------------------------------------------------------------------------------ header

void header(std::string &o, const ReportData &d, const ReportOptions &opt) {
  const RunSummary &r = d.run;
  std::size_t ok = 0;
  for (const auto &j : r.jobs) ok += j.ok ? 1 : 0;
  std::size_t recs_ok = 0;
  for (const auto &x : r.recordings) recs_ok += x.ok ? 1 : 0;
  o += "<header class=\"top\"><div class=\"kicker\">attitude · results report</div><h1>" + esc(r.experiment) + "</h1>";
  if (d.graph && !d.graph->description.empty()) o += "<p>" + esc(d.graph->description) + "</p>";
  o += "<div class=\"meta\">";
  if (!d.run_date.empty()) o += "<span><b>run</b> " + esc(d.run_date) + "</span>";
  o += "<span><b>report</b> " + esc(opt.date.empty() ? now_utc() : opt.date) + "</span>";
  if (!r.attitude_version.empty())
    o += "<span><b>attitude</b> " + esc(r.attitude_version) +
         (r.attitude_revision.empty() ? "" : " <span style=\"opacity:.7\">(" + esc(r.attitude_revision) + ")</span>") +
         "</span>";
  o += "<span><b>graph</b> " + esc(r.graph_path) + " <span style=\"opacity:.7\" title=\"" +
       (is_legacy_graph_hash(r.graph_hash) ? "FNV-1a (an older run file) " : "SHA-256 ") + esc(r.graph_hash) + "\">#" +
       esc(r.graph_hash.substr(0, 8)) + "</span></span>";
  o += "<span><b>" + std::to_string(recs_ok) + "</b> recording(s) · <b>" + std::to_string(d.filter_labels.size()) +
       "</b> filter(s) · <b>" + std::to_string(r.jobs.size()) + "</b> job(s)" +
       (ok == r.jobs.size() ? "" : ", <b>" + std::to_string(r.jobs.size() - ok) + "</b> failed") + "</span>";
  if (r.shards > 1)
    o += "<span><b>shard</b> " + std::to_string(r.shard) + " of " + std::to_string(r.shards) + "</span>";
  o += "</div></header>";
}

void toc(std::string &o, const ReportData &d) {
  o += "<nav class=\"toc\"><a href=\"#run\">What was run</a>";
  if (!d.run.problems.empty())
    o += "<a href=\"#problems\">Problems (" + std::to_string(d.run.problems.size()) + ")</a>";
  for (const auto &t : d.tables) o += "<a href=\"#t-" + anchor(t.name) + "\">" + esc(t.name) + "</a>";
  for (const auto &s : d.series) {
    const std::string &name = d.run.recordings[s.recording].name;
    o += "<a href=\"#r-" + anchor(name) + "\">" + esc(name) + "</a>";
  }
  o += "</nav>";
}

// The data sets' licenses and citations, and the end of the "what was run" section.
void data_sets(std::string &o, const RunSummary &r) {
  input_files_list(o, r);
  // Data sets: licenses and citations.
  std::vector<std::array<std::string, 3>> sets;
  for (const auto &x : r.recordings) {
    auto get = [&](const char *k) {
      auto it = x.info.find(k);
      return it == x.info.end() ? std::string() : it->second;
    };
    std::array<std::string, 3> s = {get("dataset"), get("license"), get("citation")};
    if ((!s[1].empty() || !s[2].empty()) && std::find(sets.begin(), sets.end(), s) == sets.end()) sets.push_back(s);
  }
  if (!sets.empty()) {
    o += "<h3>Data</h3>";
    for (const auto &s : sets)
      o += "<p class=\"cite\"><b>" + esc(s[0].empty() ? "recordings" : s[0]) + "</b>" +
           (s[1].empty() ? "" : " — license " + esc(s[1])) + (s[2].empty() ? "" : ". Cite: " + esc(s[2])) + "</p>";
  }
  o += "</section>";
}

// The recordings with their properties (those every recording shares said once, above the table) and
// statistics.
void recordings_table(std::string &o, const RunSummary &r) {
  // Recordings with their properties.
  static const std::vector<std::string> preferred = {"dataset", "platform",         "device",     "user",
                                                     "motion",  "mag_perturbation", "calibration"};
  std::vector<std::string> keys;
  for (const auto &k : preferred)
    for (const auto &x : r.recordings)
      if (x.info.count(k)) {
        keys.push_back(k);
        break;
      }
  std::set<std::string> others;
  for (const auto &x : r.recordings)
    for (const auto &[k, v] : x.info)
      if (k != "license" && k != "citation" && std::find(keys.begin(), keys.end(), k) == keys.end()) others.insert(k);
  keys.insert(keys.end(), others.begin(), others.end());
  // Properties every recording shares are said once, above the table.
  std::vector<std::string> common, varying;
  std::size_t readable = 0;
  for (const auto &x : r.recordings) readable += x.ok ? 1 : 0;
  for (const auto &k : keys) {
    if (k == "grid_samples") continue;  // the samples column says it
    std::set<std::string> values;
    std::size_t with = 0;
    for (const auto &x : r.recordings)
      if (x.ok)
        if (auto it = x.info.find(k); it != x.info.end()) values.insert(it->second), ++with;
    (readable > 1 && with == readable && values.size() == 1 ? common : varying).push_back(k);
  }
  keys = varying;
  std::set<std::string> inputs;
  for (const auto &x : r.recordings) inputs.insert(x.input);
  const bool input_column = inputs.size() > 1;
  o += std::string("<details") + (r.recordings.size() <= 16 ? " open" : "") + "><summary>Recordings (" +
       std::to_string(r.recordings.size()) + ")</summary>";
  if (!common.empty()) {
    o += "<div class=\"chips\"><span class=\"muted\" style=\"font-size:12px\">all:</span>";
    if (!input_column && !inputs.empty()) o += "<span class=\"chip\"><b>input</b> " + esc(*inputs.begin()) + "</span>";
    for (const auto &k : common)
      for (const auto &x : r.recordings)
        if (x.ok) {
          o += "<span class=\"chip\"><b>" + esc(k == "mag_perturbation" ? "mag. perturbation" : k) + "</b> " +
               esc(info_value(k, x.info.at(k))) + "</span>";
          break;
        }
    o += "</div>";
  }
  o += std::string("<div class=\"scroll\"><table class=\"compact\"><thead><tr><th>recording</th>") +
       (input_column ? "<th>input</th>" : "");
  for (const auto &k : keys) o += "<th>" + esc(k == "mag_perturbation" ? "mag. perturbation" : k) + "</th>";
  o += "<th class=\"num\">duration<span class=\"unit\">s</span></th><th class=\"num\">samples</th>"
       "<th class=\"num\">|a| std<span class=\"unit\">m/s²</span></th><th class=\"num\">|m| mean<span "
       "class=\"unit\">µT</span></th>"
       "<th class=\"num\">|m| std<span class=\"unit\">µT</span></th></tr></thead><tbody>";
  for (const auto &x : r.recordings) {
    o += "<tr><td>" + esc(x.name) + "</td>" + (input_column ? "<td>" + esc(x.input) + "</td>" : std::string());
    if (!x.ok) {
      o += "<td class=\"fail wrap\" colspan=\"" + std::to_string(keys.size() + 5) + "\">not read: " + esc(x.error) +
           "</td></tr>";
      continue;
    }
    for (const auto &k : keys) {
      auto it = x.info.find(k);
      o += "<td>" + (it == x.info.end() ? std::string("–") : esc(info_value(k, it->second))) + "</td>";
    }
    const bool stats = x.stats.n > 0;
    auto num = [&](double v, int dec) {
      return "<td class=\"num\">" + (stats && std::isfinite(v) ? fmt(v, dec) : std::string("–")) + "</td>";
    };
    o += num(x.stats.duration_s, 1) + "<td class=\"num\">" + (stats ? std::to_string(x.stats.n) : std::string("–")) +
         "</td>" + num(x.stats.acc_norm_std, 3) + num(x.stats.mag_norm_mean, 2) + num(x.stats.mag_norm_std, 2) +
         "</tr>";
  }
  o += "</tbody></table></div></details>";
}

// The filters of a run file that records no provenance (an older one): the graph's parameters as written
// when the graph is at hand, else the swept labels of the jobs.
void filters_as_written(std::string &o, const ReportData &d, Palette &palette) {
  const RunSummary &r = d.run;
  o += "<details open><summary>Filters</summary><div class=\"scroll\"><table><thead><tr><th>filter</th><th>plugin</th>"
       "<th>parameters</th><th class=\"num\">jobs ok</th><th class=\"num\">time/sample<span "
       "class=\"unit\">µs</span></th></tr></thead><tbody>";
  auto jobs_of = [&](auto pred, std::size_t &ok, double &us) {
    std::size_t n = 0, timed = 0;
    double sum = 0;
    ok = 0;
    for (const auto &j : r.jobs)
      if (pred(j)) {
        ++n;
        ok += j.ok ? 1 : 0;
        if (j.ok && j.samples) sum += j.seconds / static_cast<double>(j.samples) * 1e6, ++timed;
      }
    us = timed ? sum / static_cast<double>(timed) : std::nan("");
    return n;
  };
  if (d.graph) {
    for (std::size_t fi = 0; fi < d.graph->filters.size(); ++fi) {
      const FilterSpec &f = d.graph->filters[fi];
      std::string params;
      for (const auto &p : f.params) params += (params.empty() ? "" : ", ") + p.key + "=" + written_text(p.written);
      if (f.frame) params += (params.empty() ? "" : ", ") + std::string("frame=ned");
      if (f.gated) params += (params.empty() ? "" : "; ") + gate_text(f.gate);
      std::size_t ok = 0;
      double us = 0;
      const std::size_t n = jobs_of([&](const JobResult &j) { return j.filter_index == fi; }, ok, us);
      const bool one_label = std::find(d.filter_labels.begin(), d.filter_labels.end(), f.name) != d.filter_labels.end();
      o += "<tr><td>" + (one_label ? dot(palette.color(f.name)) : std::string()) + esc(f.name) + "</td><td>" +
           esc(f.plugin) + "</td><td class=\"wrap\">" +
           (params.empty() ? "<span class=\"muted\">defaults</span>" : esc(params)) + "</td><td class=\"num\">" +
           std::to_string(ok) + "/" + std::to_string(n) + "</td><td class=\"num\">" +
           (std::isfinite(us) ? fmt(us, 3) : "–") + "</td></tr>";
    }
  } else {
    for (const auto &label : d.filter_labels) {
      std::string params;
      for (const auto &j : r.jobs)
        if (j.filter_label == label) {
          for (const auto &[k, v] : j.param_labels) params += (params.empty() ? "" : ", ") + k + "=" + v;
          break;
        }
      std::size_t ok = 0;
      double us = 0;
      const std::size_t n = jobs_of([&](const JobResult &j) { return j.filter_label == label; }, ok, us);
      o += "<tr><td>" + dot(palette.color(label)) + esc(label) + "</td><td class=\"muted\">–</td><td class=\"wrap\">" +
           (params.empty() ? "<span class=\"muted\">not recorded</span>" : esc(params)) + "</td><td class=\"num\">" +
           std::to_string(ok) + "/" + std::to_string(n) + "</td><td class=\"num\">" +
           (std::isfinite(us) ? fmt(us, 3) : "–") + "</td></tr>";
    }
  }
  o += "</tbody></table></div>";
  if (!d.graph_note.empty()) o += "<p class=\"note\">Only swept parameters are listed: " + esc(d.graph_note) + ".</p>";
  o += "</details>";
}

void what_was_run(std::string &o, const ReportData &d, Palette &palette) {
  const RunSummary &r = d.run;
  o += "<section class=\"card\" id=\"run\"><h2>What was run</h2><div class=\"sub\">" +
       std::to_string(r.recordings.size()) + " recording(s) × " + std::to_string(d.filter_labels.size()) +
       " filter configuration(s)</div>";
  recordings_table(o, r);
  // Filters with their parameters.
  if (!r.filters.empty())
    filters_from_provenance(o, d, palette);
  else
    filters_as_written(o, d, palette);
  data_sets(o, r);
}

void problems(std::string &o, const RunSummary &r) {
  if (r.problems.empty()) return;
  o += "<section class=\"card problems\" id=\"problems\"><h2>Problems</h2><div class=\"sub\">reported by the "
       "run</div><ul>";
  for (const auto &p : r.problems) o += "<li>" + esc(p) + "</li>";
  o += "</ul></section>";
}

// ------------------------------------------------------------------------------------------ tables

constexpr std::size_t kWideColumns = 9;

void table_section(std::string &o, const TableFile &t, Palette &palette,
                   const std::vector<std::string> &filter_labels) {
  const TableModel m = model_of(t);
  // A table wider than the page's column takes the window's width (and scrolls beyond it).
  const bool wide = t.columns.size() > kWideColumns;
  o += std::string("<section class=\"card") + (wide ? " wide" : "") + "\" id=\"t-" + anchor(t.name) + "\"><h2>" +
       esc(t.title.empty() ? t.name : t.title) + "</h2><div class=\"sub\">" + esc(t.name) + ".json · " +
       std::to_string(t.rows.size()) + " row(s)</div>";
  // The headline: the best filter of each metric column, over the means when there are several recordings.
  if (m.scores &&
      (m.layout == TableModel::kSingle || (m.layout == TableModel::kGrouped && m.groups.back() == "mean"))) {
    std::string chips;
    for (std::size_t c : m.metric_columns) {
      if (t.columns[c] == "relative") continue;
      for (std::size_t r = 0; r < t.rows.size(); ++r)
        if (m.best[r][c] && (m.layout == TableModel::kSingle || m.row_group[r] == "mean")) {
          const std::string u = unit_of(t.columns[c]);
          chips += "<span class=\"chip\"><b>" + esc(t.columns[c]) + "</b> " + dot(palette.color(t.rows[r][0])) +
                   esc(t.rows[r][0]) + " " + esc(t.rows[r][c]) + (u.empty() ? "" : " " + esc(u)) + "</span>";
        }
    }
    if (!chips.empty())
      o += "<div class=\"chips\"><span class=\"muted\" style=\"font-size:12px\">" +
           std::string(m.layout == TableModel::kGrouped ? "lowest mean:" : "lowest:") + "</span>" + chips + "</div>";
  }
  o += "<div class=\"scroll\"><table class=\"results\"><thead><tr>";
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const std::string u = unit_of(t.columns[c]), desc = description_of(t.columns[c]);
    o += std::string("<th") + (m.numeric[c] ? " class=\"num\"" : "") +
         (desc.empty() ? "" : " title=\"" + esc(desc) + "\"") + ">" + esc(t.columns[c]) +
         (u.empty() ? "" : "<span class=\"unit\">" + esc(u) + "</span>") + "</th>";
  }
  o += "</tr></thead><tbody>";
  const bool is_filter_label = m.scores;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const auto &row = t.rows[r];
    const bool mean = m.label_columns > 1 && m.row_group[r] == "mean";
    const bool first_of_series =
        r > 0 && m.label_columns > 1 && row[0] != t.rows[r - 1][0] && m.layout == TableModel::kGrouped;
    o += std::string("<tr") + (mean ? " class=\"mean\"" : first_of_series ? " class=\"grp\"" : "") + ">";
    for (std::size_t c = 0; c < row.size(); ++c) {
      std::string cls;
      if (m.numeric[c]) cls = "num";
      if (m.best[r][c]) cls += " best";
      if (row[c] == "FAILED") cls += cls.empty() ? "fail" : " fail";
      std::string content = esc(row[c]);
      if (c == 0 && is_filter_label &&
          std::find(filter_labels.begin(), filter_labels.end(), row[0]) != filter_labels.end())
        content = dot(palette.color(row[0])) + content;
      o += "<td" + (cls.empty() ? std::string() : " class=\"" + cls + "\"") + ">" + content + "</td>";
    }
    o += "</tr>";
  }
  o += "</tbody></table></div>";
  if (m.scores && !m.metric_columns.empty()) {
    std::string where = m.layout == TableModel::kGrouped ? "among the filters on the same " + t.columns[1]
                        : m.layout == TableModel::kFlat  ? "among the rows of the same " + t.columns[0]
                                                         : "in each column";
    o += "<p class=\"note\">Highlighted: the lowest value " + esc(where) +
         ". A value with * is a mean over fewer recordings than the others (a job failed).</p>";
  }
  // A cross-validated comparison (a metrics sink's <out>-cv table): per filter, its in-sample and its
  // out-of-fold score side by side; the gap is the difference.
  const bool cv = t.name.size() > 3 && t.name.compare(t.name.size() - 3, 3, "-cv") == 0 && t.columns.size() >= 4;
  if (cv) {
    TableFile pairs;
    pairs.name = t.name + "-pairs";
    pairs.columns = {"filter", "choice", t.columns[2]};
    for (const auto &row : t.rows) {
      pairs.rows.push_back({row[0], "in-sample", row[3]});
      pairs.rows.push_back({row[0], "out of fold", row[2]});
    }
    o += "<figure><figcaption>in-sample against out-of-fold <span class=\"muted\">— each filter's best set scored on "
         "the recordings it was chosen on, and each fold scored with the set chosen on the others</span></figcaption>" +
         bar_chart(pairs, model_of(pairs), 2, palette, "bar-" + anchor(t.name) + "-pairs") + "</figure>";
  }
  // A bar chart per metric column.
  for (std::size_t c : m.metric_columns) {
    if (cv) break;
    if (t.columns[c] == "relative") continue;  // the same bars as us/sample, rescaled
    const std::string desc = description_of(t.columns[c]);
    o += "<figure><figcaption>" + esc(t.columns[c]) +
         (desc.empty() ? "" : " <span class=\"muted\">— " + esc(desc) + "</span>") + "</figcaption>" +
         bar_chart(t, m, c, palette, "bar-" + anchor(t.name) + "-" + anchor(t.columns[c])) + "</figure>";
  }
  o += "</section>";
}

// ------------------------------------------------------------------------------------------ time plots

// More lines than this in one time plot become small multiples: one plot per filter, two per row, on one
// shared y range.
constexpr std::size_t kOverlayMax = 4;

std::string small_multiples(const LinePlot &all) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto &l : all.lines)
    for (double v : *l.y)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  std::string o = "<div class=\"multiples\">";
  for (std::size_t i = 0; i < all.lines.size(); ++i) {
    LinePlot p = all;
    p.lines = {all.lines[i]};
    p.id = all.id + "-" + std::to_string(i);
    p.label = all.label + " — " + all.lines[i].label;
    p.width = 470;
    p.plot_height = 130;
    p.y_lo = lo, p.y_hi = hi;
    o += line_plot(p);
  }
  return o + "</div>";
}

void recording_section(std::string &o, const ReportData &d, const RecordingSeries &rs, Palette &palette,
                       bool broad_metrics) {
  const RecordingSummary &rec = d.run.recordings[rs.recording];
  o += "<section class=\"card\" id=\"r-" + anchor(rec.name) + "\"><h2>" + esc(rec.name) +
       "</h2><div class=\"sub\">errors over time, " + std::to_string(rs.filters.size()) +
       " filter(s)</div><div class=\"chips\">";
  for (const auto &[k, v] : rec.info)
    if (k != "license" && k != "citation" && k != "calib_set" && k != "grid_samples")
      o += "<span class=\"chip\"><b>" + esc(k == "mag_perturbation" ? "mag. perturbation" : k) + "</b> " +
           esc(info_value(k, v)) + "</span>";
  o += "</div>";
  const Series *mask_src = rs.data ? rs.data.get() : rs.filters.empty() ? nullptr : &rs.filters[0].second;
  struct Metric {
    const char *column, *title, *y_label, *note;
    bool zero;
  };
  std::vector<Metric> metrics = {
      {"qad", "Quaternion angle difference (QAD) over time", "QAD (deg)", "the seed paper's Fig. 10", true},
      {"yaw", "Yaw error over time", "yaw error (deg)", "estimate − truth, wrapped; Fig. 12", true},
      {"pitch", "Pitch error over time", "pitch error (deg)", "estimate − truth; Fig. 13", true},
      {"roll", "Roll error over time", "roll error (deg)", "estimate − truth, wrapped; Fig. 14", true},
  };
  if (broad_metrics) {
    metrics.push_back(
        {"heading", "Heading error over time (BROAD)", "heading error (deg)", "2·atan|z/w| of q_est ⊗ q_gt*", true});
    metrics.push_back({"inclination", "Inclination error over time (BROAD)", "inclination error (deg)",
                       "2·acos√(w²+z²) of q_est ⊗ q_gt*", true});
  }
  for (const auto &mt : metrics) {
    LinePlot p;
    p.id = "ts-" + anchor(rec.name) + "-" + mt.column;
    p.label = std::string(mt.title) + ", " + rec.name;
    p.y_label = mt.y_label;
    p.include_zero = mt.zero;
    if (mask_src) {
      p.mask_t = &mask_src->t;
      p.mask = &mask_src->scored;
    }
    for (const auto &[label, s] : rs.filters)
      if (const auto *col = s.column(mt.column)) p.lines.push_back({label, palette.color(label), &s.t, col});
    if (p.lines.empty()) continue;
    o += "<figure><figcaption>" + esc(mt.title) + " <span class=\"muted\">— " + esc(mt.note) + "</span></figcaption>" +
         (p.lines.size() > kOverlayMax ? small_multiples(p) : line_plot(p)) + "</figure>";
  }
  if (rs.data)
    if (const auto *mag = rs.data->column("mag_norm")) {
      LinePlot p;
      p.id = "ts-" + anchor(rec.name) + "-mag";
      p.label = "Magnetic field norm over time, " + rec.name;
      p.y_label = "|m| (µT)";
      p.include_zero = false;
      p.mask_t = &rs.data->t;
      p.mask = &rs.data->scored;
      p.lines.push_back({"|m|", "#1b4f72", &rs.data->t, mag});
      if (rec.stats.n && std::isfinite(rec.stats.mag_norm_mean))
        p.references.push_back(
            {"mean over the scored samples (" + fmt(rec.stats.mag_norm_mean, 1) + " µT)", rec.stats.mag_norm_mean});
      o += "<figure><figcaption>Magnetic field norm over time <span class=\"muted\">— the magnetometer's |m|; Fig. "
           "11</span></figcaption>" +
           line_plot(p) + "</figure>";
    }
  o += "</section>";
}

}  // namespace

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

std::string page(const ReportData &d, const ReportOptions &opt) {
  Palette palette(d.filter_labels);
  std::string o;
  o.reserve(1 << 20);
  o += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" "
       "content=\"width=device-width, initial-scale=1\">";
  o += "<title>" + esc(d.run.experiment) + " — attitude report</title><style>" + std::string(kCss) +
       "</style></head><body><main>";
  header(o, d, opt);
  toc(o, d);
  what_was_run(o, d, palette);
  problems(o, d.run);
  if (d.tables.empty())
    o += "<section class=\"card\"><h2>Tables</h2><p class=\"muted\">This folder has no table files (a metrics sink "
         "with an `out` "
         "writes them; a shard's folder has none until `attitude merge`).</p></section>";
  bool broad_metrics = false;
  for (const auto &t : d.tables) {
    for (const auto &c : t.columns)
      broad_metrics = broad_metrics || c == "total" || c == "heading" || c == "inclination";
    table_section(o, t, palette, d.filter_labels);
  }
  distributions_section(o, d, palette);
  for (const auto &s : d.series) recording_section(o, d, s, palette, broad_metrics);
  o += "<footer>Written by attitude from " + esc(d.run_file) +
       ". One self-contained file: no script, nothing loaded from elsewhere.</footer></main></body></html>\n";
  return o;
}

}  // namespace attitude::report

namespace attitude {

std::string report_html(const std::string &dir, const ReportOptions &options) {
  const report::ReportData d = report::load_report_data(dir, options);
  return report::page(d, options);
}

void write_report(const std::string &dir, const std::string &out_file, const ReportOptions &options) {
  write_file_atomic(out_file, report_html(dir, options));
}

std::string report_html(const RunEnd &end) {
  ReportOptions o;
  o.series_roots = end.series_roots;
  return report::page(report::report_data_of(end, o), o);
}

}  // namespace attitude
