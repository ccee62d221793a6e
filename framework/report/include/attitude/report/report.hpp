// A results folder as one self-contained HTML page.
//
// The graph sink {type: report, out: report.html} writes it from the run as it ends, in memory (its summary,
// graph and tables; the series sink's CSV files for the time plots); `attitude report DIR` reads what a run
// wrote under its output folder (run.json, the table sinks' .json files, the series files). Either writes a
// single HTML file that needs nothing else to be read: inline CSS, inline <svg> plots, no script, no font, image or
// style sheet from anywhere. The page holds:
//   - a header: experiment, description, dates, the recordings with their properties, the filters with
//     their parameters, the data sets' licenses and citations, and the run's problems if any;
//   - every table of the folder, numbers right-aligned, the best (lowest) value of each metric column
//     highlighted (among the filters on the same recording when the table has one row per recording);
//   - bar charts of the tables: one per metric column, one bar per filter, grouped by the table's second
//     column when it has several values (the "mean (N)" rows form the last group);
//   - per recording, when series files exist: QAD, yaw, pitch and roll error over time, one line per
//     filter (the seed paper's Figs. 10 and 12-14), and the magnetic-field norm over time (Fig. 11).
// Each line is reduced to the minimum and maximum of every horizontal pixel of its plot (so what is drawn
// equals what the full series would draw at that size), which keeps a 6 recordings x 9 filters
// benchmark at a few MB. A filter keeps one color on the whole page.
#pragma once

#include <string>
#include <vector>

namespace attitude {

struct Graph;
struct RunSummary;
struct RunEnd;

struct ReportOptions {
  // The run's graph, when the caller has it (a run's report sink). Otherwise the graph file named in
  // run.json is read, and used only if it still hashes as it did for the run (the header then lists every
  // parameter; without it, only the swept ones, which run.json holds).
  const Graph *graph = nullptr;
  // Folder of the series files, relative to the results folder ("" = the graph's series sink's `dir`, else
  // "series"). Recordings or filters without series files simply have no time plots.
  std::string series_dir;
  // Further results folders searched for series files (the shards of a merged run).
  std::vector<std::string> series_roots;
  // Date shown as the report's date ("" = now, UTC). Tests set it for reproducible output.
  std::string date;
};

// The HTML page of the results folder `dir`. Throws Error naming the file when run.json is missing or
// malformed, a table's .json file is not valid JSON or not a table, or a series file is malformed.
std::string report_html(const std::string &dir, const ReportOptions &options = {});

// report_html(dir, options) written atomically to `out_file`.
void write_report(const std::string &dir, const std::string &out_file, const ReportOptions &options = {});

// The report page of a run as it ends (RunEnd::html_report, attitude/experiment/kinds.hpp).
std::string report_html(const RunEnd &end);

}  // namespace attitude
