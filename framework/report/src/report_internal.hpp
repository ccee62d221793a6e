// Internals of the HTML report (attitude/report/report.hpp), shared by its sources:
//   report_svg.cpp     SVG text: escaping, numbers, ticks, a polyline encoder, colors, legends
//   report_input.cpp   reading a results folder: run.json, table .json files, series CSV files
//   report_model.cpp   what a table holds: label and metric columns, groups, series, units, best cells
//   report_charts.cpp  bar charts of a table column, line plots over time
//   report_html.cpp    the page: header, tables, charts, time plots; writing it
#pragma once

#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/kinds.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/report/report.hpp>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace attitude::report {

// ---------------------------------------------------------------- SVG writing (report_svg.cpp)

// Text and attribute escaping for HTML and SVG (&, <, >, ", ').
std::string esc(const std::string &s);
// `v` with at most `decimals` digits after the point, trailing zeros removed, never "-0".
std::string fixed(double v, int decimals);

// Round tick values covering [lo, hi]: about `target` steps of 1, 2, 2.5 or 5 x 10^k.
struct Ticks {
  double lo = 0, hi = 1, step = 1;
  int decimals = 0;  // enough to tell the ticks apart
  std::vector<double> values;
};
Ticks nice_ticks(double lo, double hi, int target);

// Estimated width of `s` in px at `font_px` (a conservative average glyph width of sans-serif fonts).
double text_width(const std::string &s, double font_px);

// `s` broken after '_', '-', ' ', ',', '/' or '=' into lines no wider than `max_px` where possible.
std::vector<std::string> wrap_label(const std::string &s, double max_px, double font_px);

// One <svg> element, written as text.
class Svg {
 public:
  // `cls` becomes the class attribute, `label` the accessible name (aria-label and <title>).
  Svg(double width, double height, const std::string &cls, const std::string &id, const std::string &label);
  void raw(const std::string &s) { body_ += s; }
  // A rectangle; `title` (if any) becomes its tooltip. Coordinates with 4 decimals.
  void rect(double x, double y, double w, double h, const std::string &attrs, const std::string &title = "");
  void line(double x1, double y1, double x2, double y2, const std::string &attrs);
  // `s` is escaped; `attrs` is raw attribute text.
  void text(double x, double y, const std::string &s, const std::string &attrs);
  // Several lines of text centered on x, the first one's baseline at y.
  void text_lines(double x, double y, const std::vector<std::string> &lines, double line_px, const std::string &attrs);
  void path(const std::string &d, const std::string &attrs);
  double width() const { return w_; }
  double height() const { return h_; }
  std::string str() const;

 private:
  double w_, h_;
  std::string head_, body_;
};

// An SVG path's data for a polyline, in tenths of a pixel: an absolute move, then relative line steps
// between the rounded points (so rounding never accumulates). gap() lifts the pen.
class Polyline {
 public:
  void point(double x, double y);
  void gap() { pen_down_ = false; }
  std::size_t points() const { return points_; }
  const std::string &data() const { return d_; }

 private:
  std::string d_;
  long x_ = 0, y_ = 0;
  bool pen_down_ = false, in_line_ = false;
  std::size_t points_ = 0;
};

// A color for every filter label, the same on the whole page: a 10-color qualitative palette in the order
// the labels first appear, then evenly spread hues.
class Palette {
 public:
  explicit Palette(const std::vector<std::string> &labels);
  std::string color(const std::string &label);

 private:
  std::map<std::string, std::string> colors_;
  std::size_t next_ = 0;
};

// A legend row layout: item boxes flowing left to right, wrapping at `width`. Returns the height used.
struct LegendItem {
  std::string label, color;
  bool line = false;  // a line swatch (else a square)
  bool dashed = false;
  bool shade = false;  // a light gray box (the not-scored shading)
};
double legend_height(const std::vector<LegendItem> &items, double width);
void draw_legend(Svg &svg, const std::vector<LegendItem> &items, double x, double y, double width);

// ---------------------------------------------------------------- the results folder (report_input.cpp)

// A table sink's .json file: {"title", "columns", "rows"}, every cell as text.
struct TableFile {
  std::string path;  // as found
  std::string name;  // relative to the results folder, without ".json"
  std::string title;
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};

// A series CSV: t, scored and named value columns.
struct Series {
  std::string path;
  std::vector<std::string> names;  // value columns after t and scored
  std::vector<double> t;
  std::vector<uint8_t> scored;
  std::vector<std::vector<double>> values;  // values[column][sample]
  const std::vector<double> *column(const std::string &name) const;
};

struct RecordingSeries {
  std::size_t recording = 0;                            // into RunSummary::recordings
  std::unique_ptr<Series> data;                         // recording.csv (acc_norm, mag_norm), if present
  std::vector<std::pair<std::string, Series>> filters;  // filter label, its error series
};

struct ReportData {
  std::string dir;
  std::string run_file;
  RunSummary run;
  std::string run_date;          // run.json's modification time, UTC
  const Graph *graph = nullptr;  // the run's graph if known and unchanged
  std::shared_ptr<Graph> owned_graph;
  std::string graph_note;  // why the graph is not used, if it is not
  std::vector<TableFile> tables;
  std::vector<RecordingSeries> series;
  std::vector<std::string> filter_labels;  // in job order
};

// A results folder as written: run.json, the table .json files, the series files (`attitude report DIR`).
ReportData load_report_data(const std::string &dir, const ReportOptions &options);
// A run as it ends, from memory: its summary, graph and tables; the series sink's files (its time plots).
ReportData report_data_of(const RunEnd &end, const ReportOptions &options);
// The time now, UTC, to the minute.
std::string now_utc();

// Reads a series CSV whose header starts with t,scored; throws Error "<file>:<line>: ..." when malformed.
Series read_series(const std::string &path);
// Reads a table .json file; returns false (nothing read) when it is valid JSON but not a table; throws
// Error "<file>: ..." when it is not valid JSON or a malformed table.
bool read_table(const std::string &path, TableFile &t);

// ---------------------------------------------------------------- what a table holds (report_model.cpp)

struct CellValue {
  bool has = false;  // a number
  double value = 0;
  bool partial = false;  // "1.23*": a mean over fewer jobs than the row has
};
CellValue parse_cell(const std::string &s);

struct TableModel {
  enum Layout {
    kSingle,   // one group: a bar per row, labelled by its first column
    kGrouped,  // several groups (the second column), several series (the first) in them
    kFlat,     // one row per group: a bar per row, labelled by the second column, colored by the first
    kPlain,    // one label column (e.g. recording statistics): a bar per row, one color
  };
  Layout layout = kPlain;
  std::size_t label_columns = 1;
  std::vector<bool> numeric;                // per column
  std::vector<std::size_t> metric_columns;  // charted, and highlighted if `scores`
  bool scores = false;                      // the first column is "filter": lower is better
  std::vector<std::string> groups;          // in order of appearance, "mean" last
  std::vector<std::string> series;          // first-column values in order of appearance
  std::vector<std::string> row_group;       // per row: its group key
  // per row: highlighted columns (the lowest value of a metric column within the rows compared together:
  // the same group in kGrouped, the same series in kFlat, all rows otherwise)
  std::vector<std::vector<bool>> best;
};
TableModel model_of(const TableFile &t);

// Unit of a column header ("deg", "m/s²", "µT", "s", "µs", "") and its description ("" if unknown).
std::string unit_of(const std::string &header);
std::string description_of(const std::string &header);

// ---------------------------------------------------------------- charts (report_charts.cpp)

// Bar chart of column `column` of the table.
std::string bar_chart(const TableFile &t, const TableModel &m, std::size_t column, Palette &palette,
                      const std::string &id);

struct PlotLine {
  std::string label, color;
  const std::vector<double> *t = nullptr, *y = nullptr;
  bool dashed = false;
};
struct LinePlot {
  std::string id, label;  // element id, accessible name
  std::string y_label;    // with its unit
  std::vector<PlotLine> lines;
  const std::vector<double> *mask_t = nullptr;  // not-scored samples shaded, from these
  const std::vector<uint8_t> *mask = nullptr;
  bool include_zero = true;
  std::vector<std::pair<std::string, double>> references;  // dashed horizontal lines: label, value
  double width = 0;                                        // px; 0 = the page's content width
  double plot_height = 0;                                  // px of the plot area; 0 = 220
  // The y range at least covers [y_lo, y_hi] when both are finite (small multiples share one range).
  double y_lo = std::numeric_limits<double>::quiet_NaN(), y_hi = std::numeric_limits<double>::quiet_NaN();
};
std::string line_plot(const LinePlot &p);

// ---------------------------------------------------------------- the page (report_html.cpp)

std::string page(const ReportData &d, const ReportOptions &options);

// ---------------------------------------------------------------- provenance (provenance.cpp)

// The "Filters" table from run.json's provenance (d.run.filters, which must not be empty).
void filters_from_provenance(std::string &o, const ReportData &d, Palette &palette);
// The files each recording was read from, with their sizes (collapsed; nothing when none are recorded).
void input_files_list(std::string &o, const RunSummary &r);

// ---------------------------------------------------------------- distributions (distributions.cpp)

// The "Distributions" section: a score's mean and spread, CDF and box plots per recording group per filter,
// and the score against each filter's swept parameter (nothing when there is one recording and no sweep).
void distributions_section(std::string &o, const ReportData &d, Palette &palette);

}  // namespace attitude::report
