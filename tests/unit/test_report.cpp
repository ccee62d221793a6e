// The HTML report (attitude/report/report.hpp) of a results folder made here: a small graph run on synthetic
// recordings written in BROAD's CSV format, with table, recording-stats, series and report sinks.
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/core/synthetic.hpp>
#include <attitude/experiment/builtin_kinds.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/report/report.hpp>
#include <attitude/runner/runner.hpp>
#include <catch2/catch.hpp>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "support.hpp"

using namespace attitude;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

const char *kFilters =
    "  - gyro\n"
    "  - {plugin: madgwick, params: {beta: [0.02, 0.2]}}\n"
    "  - mahony\n";

// Two recordings with a gyro bias and noise (so every filter has a non-zero error), one graph, one run.
struct Folder {
  std::string dir = test::temp_dir("report");
  std::string out = dir + "/out";
  std::string graph = dir + "/g.yaml";
  Folder() {
    SyntheticSpec a;
    a.segments = {{8, Vec3(0.3, 0.1, 0.2)}, {12, Vec3(-0.1, 0.2, -0.4)}};
    a.gyro_bias = Vec3(0.01, -0.02, 0.005);
    a.gyro_noise = 0.01;
    a.accel_noise = 0.05;
    a.mag_noise = 0.5;
    test::write_broad_csv(synthesize(a), dir + "/a_walk.csv", 100);
    SyntheticSpec b = a;
    b.segments = {{30, Vec3(-0.2, 0.1, 0.1)}, {30, Vec3(0.05, -0.3, 0.2)}};
    b.seed = 7;
    test::write_broad_csv(synthesize(b), dir + "/b_turn.csv", 100);
    std::ofstream(graph) << "experiment: rep\ndescription: Report test <&> \"quotes\"\n"
                         << "inputs:\n  - {type: broad, paths: [\"${GRAPH_DIR}/*.csv\"]}\n"
                         << "filters:\n"
                         << kFilters
                         << "sinks:\n  - {type: metrics, metrics: [qad_mean, yaw_mean, total_rmse], out: table.csv}\n"
                         << "  - {type: recording-stats, out: stats.csv}\n"
                         << "  - {type: series}\n"
                         << "  - {type: report, out: report.html}\n";
    PluginRegistry reg;
    reg.scan({ATTITUDE_TEST_BUILD_PLUGIN_DIR});
    Graph g = parse_graph(graph);
    resolve_graph(g, reg);
    RunOptions opt;
    opt.output_dir = out;
    const RunSummary s = run_graph(g, opt);
    REQUIRE(s.ok());
    REQUIRE(std::find(s.files.begin(), s.files.end(), out + "/report.html") != s.files.end());
  }
};

const Folder &folder() {
  static const Folder f;
  return f;
}

// A copy of the folder's results to modify.
std::string copy_of_results(const std::string &name) {
  const std::string d = test::temp_dir(name) + "/out";
  fs::copy(folder().out, d, fs::copy_options::recursive);
  return d;
}

std::size_t count(const std::string &s, const std::string &what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

// Every <svg ...>...</svg>: the opening tag and the element's text.
struct SvgElement {
  std::string tag, text;
};
std::vector<SvgElement> svgs(const std::string &html) {
  std::vector<SvgElement> v;
  for (std::size_t p = html.find("<svg "); p != std::string::npos; p = html.find("<svg ", p + 1)) {
    const std::size_t end = html.find("</svg>", p);
    REQUIRE(end != std::string::npos);
    v.push_back({html.substr(p, html.find('>', p) - p + 1), html.substr(p, end + 6 - p)});
  }
  return v;
}

std::string attr(const std::string &tag, const std::string &name) {
  const std::string key = " " + name + "=\"";
  const std::size_t p = tag.find(key);
  if (p == std::string::npos) return {};
  const std::size_t b = p + key.size();
  return tag.substr(b, tag.find('"', b) - b);
}

// The opening tags of the elements starting with `prefix` (e.g. "<rect ") that contain `marker`.
std::vector<std::string> tags(const std::string &text, const std::string &prefix, const std::string &marker) {
  std::vector<std::string> v;
  for (std::size_t p = text.find(prefix); p != std::string::npos; p = text.find(prefix, p + 1)) {
    const std::string t = text.substr(p, text.find('>', p) - p + 1);
    if (t.find(marker) != std::string::npos) v.push_back(t);
  }
  return v;
}

// The <title> text right after an element's opening tag.
std::string title_after(const std::string &text, const std::string &tag) {
  const std::size_t p = text.find(tag);
  const std::size_t b = text.find("<title>", p), e = text.find("</title>", b);
  return text.substr(b + 7, e - b - 7);
}

const SvgElement &svg_by_id(const std::vector<SvgElement> &all, const std::string &id) {
  for (const auto &s : all)
    if (attr(s.tag, "id") == id) return s;
  FAIL("no svg with id " << id);
  throw std::logic_error("unreachable");
}

// Absolute points of an SVG path made of M (absolute) and l (relative) commands.
std::vector<std::pair<double, double>> path_points(const std::string &d) {
  std::vector<std::pair<double, double>> pts;
  char cmd = 0;
  double x = 0, y = 0;
  const char *p = d.c_str();
  while (*p) {
    if (*p == 'M' || *p == 'l') {
      cmd = *p++;
      continue;
    }
    if (*p == ' ') {
      ++p;
      continue;
    }
    char *end = nullptr;
    const double a = std::strtod(p, &end);
    REQUIRE(end != p);
    p = end;
    while (*p == ' ') ++p;
    const double b = std::strtod(p, &end);
    REQUIRE(end != p);
    p = end;
    if (cmd == 'M')
      x = a, y = b;
    else
      x += a, y += b;
    pts.emplace_back(x, y);
  }
  return pts;
}

struct JsonTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};
JsonTable read_table_json(const std::string &path) {
  const YAML::Node n = YAML::LoadFile(path);
  JsonTable t;
  for (const auto &c : n["columns"]) t.columns.push_back(c.as<std::string>());
  for (const auto &r : n["rows"]) {
    std::vector<std::string> row;
    for (const auto &c : r) row.push_back(c.as<std::string>());
    t.rows.push_back(row);
  }
  return t;
}

// One column of a series CSV (header t,scored,...).
std::vector<double> series_column(const std::string &path, const std::string &name) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) header.push_back(c);
  const std::size_t col = static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  REQUIRE(col < header.size());
  std::vector<double> v;
  while (std::getline(f, line)) {
    std::stringstream ls(line);
    std::string c;
    for (std::size_t i = 0; i <= col; ++i) std::getline(ls, c, ',');
    v.push_back(std::strtod(c.c_str(), nullptr));
  }
  return v;
}


std::string strip_tags(const std::string &s) {
  std::string o;
  bool in = false;
  for (char c : s) {
    if (c == '<')
      in = true;
    else if (c == '>')
      in = false;
    else if (!in)
      o += c;
  }
  return o;
}

}  // namespace

TEST_CASE("the report is one well-formed page with every table, and nothing loaded from elsewhere", "[report]") {
  const std::string html = read_file(folder().out + "/report.html");
  CHECK(html.rfind("<!DOCTYPE html>", 0) == 0);
  CHECK(html.size() > 7);
  CHECK(html.substr(html.size() - 8) == "</html>\n");
  // <svg> elements are balanced and never nested.
  CHECK(count(html, "<svg ") == count(html, "</svg>"));
  for (std::size_t p = html.find("<svg "); p != std::string::npos; p = html.find("<svg ", p + 1))
    CHECK(html.find("</svg>", p) < html.find("<svg ", p + 1));
  // One HTML table per table file: table.json, table-sweep.json (madgwick's two betas), stats.json.
  CHECK(fs::exists(folder().out + "/table-sweep.json"));
  CHECK(count(html, "<table class=\"results\">") == 3);
  // Self-contained: no script, no external resource; "http" only in the data citations' text.
  for (const char *s : {"<script", "<link", "<img", "<iframe", "@import", "src=", "url(", "<object", "<embed"})
    CHECK(html.find(s) == std::string::npos);
  std::string outside = html;
  for (std::size_t p; (p = outside.find("<p class=\"cite\">")) != std::string::npos;)
    outside.erase(p, outside.find("</p>", p) + 4 - p);
  CHECK(outside.find("http") == std::string::npos);
  CHECK_THAT(html,
             Contains("Cite: D. Laidig") && Contains("https://doi.org/10.3390/data6070072") && Contains("CC-BY-4.0"));
  // The header: experiment, escaped description, the filters with every parameter, the recordings.
  CHECK_THAT(html, Contains("<h1>rep</h1>") && Contains("Report test &lt;&amp;&gt; &quot;quotes&quot;"));
  CHECK_THAT(html, Contains("beta=[0.02, 0.2] (2 sets)") && Contains(">a_walk<") && Contains(">b_turn<"));
  // ... as run: the plugin's version and file, every parameter of each set, defaults included.
  const FilterEntry &mw = test::filter("madgwick");
  CHECK_THAT(html, Contains("set 0: beta=0.02, zeta=") && Contains("set 1: beta=0.2, zeta=") &&
                       Contains(std::string(">") + mw.desc->version + "<") && Contains("<b>attitude</b> "));
  // The CLI writes the same page (but for the date).
  std::string out;
  const std::string cli_file = test::temp_dir("report-cli-out") + "/r.html";
  REQUIRE(test::run_cli("report " + folder().out + " -o " + cli_file, &out) == 0);
  CHECK_THAT(out, Contains("wrote " + cli_file));
  const std::string cli = read_file(cli_file);
  auto without_date = [](std::string s) {
    const std::size_t p = s.find("<b>report</b>");
    return s.erase(p, s.find("</span>", p) - p);
  };
  CHECK(without_date(cli) == without_date(html));
}

TEST_CASE("every plot of the report draws something", "[report]") {
  const std::string html = read_file(folder().out + "/report.html");
  const auto all = svgs(html);
  std::size_t bars = 0, lines = 0, mean_sd = 0, cdf = 0, sweep = 0;
  for (const auto &s : all) {
    const std::string cls = attr(s.tag, "class");
    INFO(attr(s.tag, "id"));
    if (cls.find("bar-chart") != std::string::npos) {
      ++bars;
      bool drawn = false;
      for (const auto &r : tags(s.text, "<rect ", "class=\"bar\""))
        drawn = drawn || std::strtod(attr(r, "height").c_str(), nullptr) > 0;
      CHECK(drawn);
    } else if (cls == "chart mean-sd") {
      ++mean_sd;
      CHECK(tags(s.text, "<rect ", "class=\"bar\"").size() == 4);  // the 4 filter configurations
      CHECK(tags(s.text, "<line ", "class=\"sd\"").size() == 4);   // each over 2 recordings
    } else if (cls == "chart cdf") {
      ++cdf;
      const auto steps = tags(s.text, "<path ", "class=\"cdf\"");
      CHECK(steps.size() == 4);
      for (const auto &p : steps) CHECK(attr(p, "data-n") == "2");
    } else if (cls == "chart sweep") {
      ++sweep;
      CHECK(tags(s.text, "<circle ", "class=\"pt\"").size() == 2);  // madgwick's two betas
    } else {
      REQUIRE(cls.find("line-plot") != std::string::npos);
      ++lines;
      bool drawn = false;
      for (const auto &p : tags(s.text, "<path ", "class=\"series\""))
        drawn = drawn || path_points(attr(p, "d")).size() >= 2;
      CHECK(drawn);
    }
  }
  // Bar charts: 3 metric columns in table and table-sweep, 4 statistics in stats.
  CHECK(bars == 10);
  // Per recording: QAD, yaw, pitch, roll, BROAD heading and inclination (the table has "total"), |m|.
  CHECK(lines == 14);
  // Distributions over the 2 recordings: the mean with its spread, the CDF, madgwick's score against beta.
  CHECK(mean_sd == 1);
  CHECK(cdf == 1);
  CHECK(sweep == 1);
  for (const char *rec : {"a-walk", "b-turn"})
    for (const char *m : {"qad", "yaw", "pitch", "roll", "heading", "inclination", "mag"})
      CHECK(html.find(std::string("id=\"ts-") + rec + "-" + m + "\"") != std::string::npos);
}

// Bar heights are proportional to the table's values: a linear scale from 0, heights written to 1e-4 px,
// so for bars of at least 1 px the ratio of two heights equals the ratio of the values within
// 1e-4/h1 + 1e-4/h2 <= 2e-4 < 1e-3.
TEST_CASE("bar heights are proportional to the table's values, bars grouped by recording", "[report]") {
  const std::string html = read_file(folder().out + "/report.html");
  const JsonTable t = read_table_json(folder().out + "/table.json");
  REQUIRE(t.columns.size() >= 3);
  REQUIRE(t.columns[2] == "qad");
  const auto chart = svg_by_id(svgs(html), "bar-table-qad");
  const auto rects = tags(chart.text, "<rect ", "class=\"bar\"");
  REQUIRE(rects.size() == t.rows.size());  // 4 filter configurations x (2 recordings + their mean)
  REQUIRE(t.rows.size() == 12);
  const double h0 = std::strtod(attr(rects[0], "height").c_str(), nullptr),
               v0 = std::strtod(t.rows[0][2].c_str(), nullptr);
  REQUIRE(h0 >= 1);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const double h = std::strtod(attr(rects[i], "height").c_str(), nullptr),
                 v = std::strtod(t.rows[i][2].c_str(), nullptr);
    INFO(t.rows[i][0] << " on " << t.rows[i][1] << ": " << v << " deg, " << h << " px");
    REQUIRE(v > 0);
    if (h >= 1) CHECK(std::fabs((h / h0) / (v / v0) - 1) < 1e-3);
    // Each bar's tooltip names its row.
    CHECK_THAT(title_after(chart.text, rects[i]),
               Contains(t.rows[i][0] + " · " + t.rows[i][1] + ": " + t.rows[i][2] + " deg"));
  }
  // Left to right: recordings in order, the means last; within each, the filters in table order.
  std::vector<std::string> groups = {"a_walk", "b_turn", "mean"}, series;
  for (const auto &r : t.rows)
    if (std::find(series.begin(), series.end(), r[0]) == series.end()) series.push_back(r[0]);
  std::vector<std::pair<std::pair<std::size_t, std::size_t>, double>> pos;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const std::string g = t.rows[i][1].rfind("mean (", 0) == 0 ? "mean" : t.rows[i][1];
    const auto gi = static_cast<std::size_t>(std::find(groups.begin(), groups.end(), g) - groups.begin());
    const auto si = static_cast<std::size_t>(std::find(series.begin(), series.end(), t.rows[i][0]) - series.begin());
    REQUIRE(gi < groups.size());
    pos.push_back({{gi, si}, std::strtod(attr(rects[i], "x").c_str(), nullptr)});
  }
  std::sort(pos.begin(), pos.end());
  for (std::size_t i = 1; i < pos.size(); ++i) CHECK(pos[i].second > pos[i - 1].second);
}

TEST_CASE("a filter has one color on the whole page, and filters have different colors", "[report]") {
  const std::string html = read_file(folder().out + "/report.html");
  const auto all = svgs(html);
  std::map<std::string, std::string> bar_color, line_color;
  const auto chart = svg_by_id(all, "bar-table-yaw");
  for (const auto &r : tags(chart.text, "<rect ", "class=\"bar\"")) {
    const std::string title = title_after(chart.text, r), label = title.substr(0, title.find(" · "));
    if (bar_color.count(label)) CHECK(bar_color[label] == attr(r, "fill"));
    bar_color[label] = attr(r, "fill");
  }
  for (const char *id : {"ts-a-walk-qad", "ts-b-turn-roll"}) {
    const auto plot = svg_by_id(all, id);
    for (const auto &p : tags(plot.text, "<path ", "class=\"series\"")) {
      const std::string label = title_after(plot.text, p);
      REQUIRE(bar_color.count(label));
      CHECK(attr(p, "stroke") == bar_color[label]);
      line_color[label] = attr(p, "stroke");
    }
  }
  CHECK(line_color.size() == 4);
  std::set<std::string> distinct;
  for (const auto &[l, c] : bar_color) distinct.insert(c);
  CHECK(distinct.size() == 4);
}

// The metrics table has one row per (filter, recording) and the filters' means: the highlighted cells of a
// metric column are those with the lowest value among the rows of the same recording (or of the means).
TEST_CASE("the best value of each metric column is highlighted among the filters on the same recording", "[report]") {
  const std::string html = read_file(folder().out + "/report.html");
  const JsonTable t = read_table_json(folder().out + "/table.json");
  const std::size_t tb = html.find("<table class=\"results\">"), te = html.find("</table>", tb);
  const std::string table = html.substr(tb, te - tb);
  std::vector<std::vector<std::pair<std::string, bool>>> cells;  // per body row: text, highlighted
  for (std::size_t p = table.find("<tr", table.find("<tbody>")); p != std::string::npos; p = table.find("<tr", p + 1)) {
    const std::string row = table.substr(p, table.find("</tr>", p) - p);
    std::vector<std::pair<std::string, bool>> r;
    for (std::size_t c = row.find("<td"); c != std::string::npos; c = row.find("<td", c + 1)) {
      const std::string tag = row.substr(c, row.find('>', c) - c + 1);
      const std::size_t b = c + tag.size();
      r.emplace_back(strip_tags(row.substr(b, row.find("</td>", b) - b)),
                     attr(tag, "class").find("best") != std::string::npos);
    }
    cells.push_back(r);
  }
  REQUIRE(cells.size() == t.rows.size());
  std::size_t highlighted = 0;
  for (std::size_t c = 2; c < t.columns.size(); ++c) {
    if (t.columns[c] == "n") continue;
    std::map<std::string, double> best;
    auto group = [&](std::size_t r) {
      return t.rows[r][1].rfind("mean (", 0) == 0 ? std::string("mean") : t.rows[r][1];
    };
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      const double v = std::strtod(t.rows[r][c].c_str(), nullptr);
      if (!best.count(group(r)) || v < best[group(r)]) best[group(r)] = v;
    }
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      INFO(t.columns[c] << ", " << t.rows[r][0] << " on " << t.rows[r][1]);
      CHECK(cells[r][c].first == t.rows[r][c]);
      CHECK(cells[r][c].second == (std::strtod(t.rows[r][c].c_str(), nullptr) == best[group(r)]));
      highlighted += cells[r][c].second ? 1 : 0;
    }
    CHECK_FALSE(cells[0][1].second);  // labels are never highlighted
  }
  CHECK(highlighted >= 9);  // at least one per (group, metric column): 3 x 3
}

// A line keeps, for every horizontal pixel, the extremes of the samples in it; so the line's highest and
// lowest points are the series' maximum and minimum, placed by the y axis' own ticks. The path is in tenths
// of a pixel (+-0.05 px) and the grid lines in hundredths: within 0.06 px.
TEST_CASE("a time plot's lines keep the series' extremes with at most two points per pixel", "[report]") {
  const std::string html = read_file(folder().out + "/report.html");
  const auto plot = svg_by_id(svgs(html), "ts-b-turn-qad");
  // The y axis: grid lines (one per tick, in order) and the tick labels.
  const auto grid = tags(plot.text, "<path ", "class=\"grid\"");
  REQUIRE(grid.size() == 1);
  std::vector<double> grid_y;
  const std::string gd = attr(grid[0], "d");
  for (std::size_t p = gd.find('M'); p != std::string::npos; p = gd.find('M', p + 1))
    grid_y.push_back(std::strtod(gd.c_str() + gd.find(' ', p) + 1, nullptr));
  std::vector<double> tick_v;
  for (std::size_t p = plot.text.find("class=\"tk\" text-anchor=\"end\">"); p != std::string::npos;
       p = plot.text.find("class=\"tk\" text-anchor=\"end\">", p + 1))
    tick_v.push_back(std::strtod(plot.text.c_str() + plot.text.find('>', p) + 1, nullptr));
  REQUIRE(tick_v.size() == grid_y.size());
  REQUIRE(tick_v.size() >= 2);
  auto y_of = [&](double v) {
    return grid_y.front() + (v - tick_v.front()) / (tick_v.back() - tick_v.front()) * (grid_y.back() - grid_y.front());
  };
  const auto paths = tags(plot.text, "<path ", "class=\"series\"");
  REQUIRE(paths.size() == 4);
  for (const auto &p : paths) {
    const std::string label = title_after(plot.text, p);
    INFO(label);
    std::string file = label;  // the runner's file name: characters other than [A-Za-z0-9._=,-] become '_'
    for (char &ch : file)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || std::string("-_.=,").find(ch) != std::string::npos))
        ch = '_';
    const std::vector<double> q = series_column(folder().out + "/series/b_turn/" + file + ".csv", "qad");
    REQUIRE(q.size() == 6001);
    double lo = INFINITY, hi = -INFINITY;
    for (double v : q)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    const auto pts = path_points(attr(p, "d"));
    CHECK(pts.size() <= 2 * 960);  // at most two points per pixel of the 960 px wide plot
    CHECK(pts.size() >= 100);
    double top = INFINITY, bottom = -INFINITY;
    for (const auto &[x, y] : pts) top = std::min(top, y), bottom = std::max(bottom, y);
    CHECK(std::fabs(top - y_of(hi)) <= 0.06);
    CHECK(std::fabs(bottom - y_of(lo)) <= 0.06);
  }
}

TEST_CASE("missing series files leave out their plots; malformed inputs are errors naming the file", "[report]") {
  SECTION("a recording without series files has no time plots, a filter without one no line") {
    const std::string d = copy_of_results("report-missing");
    fs::remove_all(d + "/series/a_walk");
    fs::remove(d + "/series/b_turn/gyro.csv");
    const std::string html = report_html(d);
    CHECK(html.find("id=\"ts-a-walk-") == std::string::npos);
    const auto plot = svg_by_id(svgs(html), "ts-b-turn-qad");
    CHECK(tags(plot.text, "<path ", "class=\"series\"").size() == 3);
    CHECK(count(html, "<table class=\"results\">") == 3);
    fs::remove_all(d + "/series");
    CHECK(report_html(d).find("class=\"chart line-plot\"") == std::string::npos);
  }
  SECTION("a malformed series file") {
    const std::string d = copy_of_results("report-bad-series");
    std::ofstream(d + "/series/b_turn/mahony.csv") << "t,scored,qad\n0,1,1.5\n0.01,1,abc\n";
    CHECK_THROWS_WITH(report_html(d), Contains("series/b_turn/mahony.csv:3") && Contains("qad") && Contains("abc"));
    std::ofstream(d + "/series/b_turn/mahony.csv") << "time,qad\n0,1\n";
    CHECK_THROWS_WITH(report_html(d), Contains("mahony.csv:1") && Contains("not a series file"));
    std::ofstream(d + "/series/b_turn/mahony.csv") << "t,scored,qad\n0,1,1.5\n0.01,1\n";
    CHECK_THROWS_WITH(report_html(d), Contains("mahony.csv:3: 2 fields, expected 3"));
  }
  SECTION("a malformed table file") {
    const std::string d = copy_of_results("report-bad-table");
    std::ofstream(d + "/table.json") << "{\"title\": \"x\", \"columns\": [\"filter\", \"recording\"";
    CHECK_THROWS_WITH(report_html(d), Contains("table.json") && Contains("not valid JSON"));
    std::ofstream(d + "/table.json")
        << "{\"title\": \"x\", \"columns\": [\"filter\", \"qad\"], \"rows\": [[\"a\", 1], [\"b\"]]}";
    CHECK_THROWS_WITH(report_html(d), Contains("table.json: row 2 has 1 cells, the table 2 columns"));
    // A JSON file that is not a table is not reported on.
    std::ofstream(d + "/table.json") << "{\"something\": \"else\"}";
    CHECK(count(report_html(d), "<table class=\"results\">") == 2);
  }
  SECTION("a folder without run.json, and the CLI's exit status") {
    const std::string d = copy_of_results("report-no-run");
    fs::remove(d + "/run.json");
    CHECK_THROWS_WITH(report_html(d), Contains(d + "/run.json") && Contains("missing"));
    std::string out;
    CHECK(test::run_cli("report " + d, &out) == 2);
    CHECK_THAT(out, Contains(d + "/run.json"));
    CHECK_FALSE(fs::exists(d + "/report.html.tmp"));
    std::ofstream(d + "/run.json") << "{\"format\": \"attitude-run/1\", \"experiment\": ";
    CHECK_THROWS_WITH(report_html(d), Contains("run.json") && Contains("not valid JSON"));
  }
}

TEST_CASE("the report sink: parsed with its default, and written by attitude merge from the shards", "[report][cli]") {
  {
    const std::string p = test::temp_dir("report-sink") + "/g.yaml";
    std::ofstream(p) << "experiment: x\ninputs: [{type: broad, paths: [a.csv]}]\nfilters: [gyro]\n"
                        "sinks:\n  - {type: report}\n  - {type: report, out: sub/r.html}\n";
    const Graph g = parse_graph(p);
    REQUIRE(g.sinks.size() == 2);
    CHECK(g.sinks[0].type == "report");
    CHECK(dynamic_cast<const ReportSink &>(*g.sinks[0].sink).out == "report.html");
    CHECK(dynamic_cast<const ReportSink &>(*g.sinks[1].sink).out == "sub/r.html");
    std::ofstream(p) << "experiment: x\ninputs: [{type: broad, paths: [a.csv]}]\nfilters: [gyro]\n"
                        "sinks:\n  - {type: report, dir: x}\n";
    CHECK_THROWS_WITH(parse_graph(p), Contains("g.yaml:5") && Contains("dir"));
  }
  const std::string base = test::temp_dir("report-shards");
  std::string out;
  REQUIRE(test::run_cli("run -q --shard 0/2 -o " + base + "/s0 " + folder().graph, &out) == 0);
  REQUIRE(test::run_cli("run -q --shard 1/2 -o " + base + "/s1 " + folder().graph, &out) == 0);
  CHECK_FALSE(fs::exists(base + "/s0/report.html"));  // a shard has no tables yet
  REQUIRE(test::run_cli("merge " + base + "/s0 " + base + "/s1 -o " + base + "/m", &out) == 0);
  const std::string html = read_file(base + "/m/report.html");
  CHECK(count(html, "<table class=\"results\">") == 3);
  // The series stayed in the shards' folders; the merged report finds them there.
  for (const char *id : {"ts-a-walk-qad", "ts-b-turn-qad"}) {
    const auto plot = svg_by_id(svgs(html), id);
    CHECK(tags(plot.text, "<path ", "class=\"series\"").size() == 4);
  }
}

// A cross-validated comparison (select:) gets its in-sample and out-of-fold bars side by side: two groups,
// a bar per filter in each, heights proportional to the -cv table's values.
TEST_CASE("the report draws each filter's in-sample against its out-of-fold score", "[report][selection]") {
  const std::string dir = test::temp_dir("report-cv");
  for (const char *f : {"a_walk.csv", "b_turn.csv", "a_walk.meta.json", "b_turn.meta.json"})
    fs::copy_file(folder().dir + "/" + f, dir + "/" + f, fs::copy_options::overwrite_existing);
  std::ofstream(dir + "/g.yaml") << "experiment: cv\ninputs:\n  - {type: broad, paths: [\"${GRAPH_DIR}/*.csv\"]}\n"
                                 << "filters:\n" << kFilters
                                 << "sinks:\n  - {type: metrics, metrics: [qad_mean], out: table, print: false, "
                                    "select: {by: recording}}\n  - {type: report}\n";
  PluginRegistry reg;
  reg.scan({ATTITUDE_TEST_BUILD_PLUGIN_DIR});
  Graph g = parse_graph(dir + "/g.yaml");
  resolve_graph(g, reg);
  RunOptions opt;
  opt.output_dir = dir + "/out";
  REQUIRE(run_graph(g, opt).ok());
  const JsonTable t = read_table_json(dir + "/out/table-cv.json");
  REQUIRE(t.rows.size() == 3);  // gyro, madgwick (two sets), mahony
  const auto chart = svg_by_id(svgs(read_file(dir + "/out/report.html")), "bar-table-cv-pairs");
  const auto rects = tags(chart.text, "<rect ", "class=\"bar\"");
  REQUIRE(rects.size() == 6);
  // The bars in the order of their rows: per filter, in-sample then out of fold.
  std::vector<double> values;
  for (const auto &r : t.rows) {
    values.push_back(std::strtod(r[3].c_str(), nullptr));
    values.push_back(std::strtod(r[2].c_str(), nullptr));
  }
  const double h0 = std::strtod(attr(rects[0], "height").c_str(), nullptr);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    INFO("bar " << i);
    const double h = std::strtod(attr(rects[i], "height").c_str(), nullptr);
    CHECK(std::fabs((h / h0) / (values[i] / values[0]) - 1) < 2e-3);
  }
  // The madgwick sweep's out-of-fold score is at least its in-sample one (chosen without the fold).
  CHECK(std::strtod(t.rows[1][2].c_str(), nullptr) >= std::strtod(t.rows[1][3].c_str(), nullptr));
}

TEST_CASE("more than 4 filters in a time plot become small multiples on one shared y range", "[report]") {
  const std::string trial = test::source_dir() + "/datasets/broad/01_undisturbed_slow_rotation_A.mat";
  const RunSummary s = test::run_graph_text(
      "report-multiples",
      "experiment: mult\ninputs: [{type: broad, paths: [\"" + trial +
          "\"]}]\nfilters: [gyro, madgwick, mahony, {plugin: madgwick, name: mw2, params: {beta: 0.3}}, "
          "triad]\nsinks:\n  - {type: metrics, metrics: [qad_mean], out: t, print: false}\n"
          "  - {type: series, every: 50}\n  - {type: report}\n");
  REQUIRE(s.ok());
  const std::string html =
      read_file((fs::temp_directory_path() / ("attitude-test-" + std::to_string(::getpid()) + "-report-multiples") /
                 "out" / "report.html")
                    .string());
  const auto all = svgs(html);
  std::vector<std::string> y_ticks;
  for (int i = 0; i < 5; ++i) {
    const auto &p = svg_by_id(all, "ts-01-undisturbed-slow-rotation-a-qad-" + std::to_string(i));
    CHECK(attr(p.tag, "width") == "470");
    CHECK(tags(p.text, "<path ", "class=\"series\"").size() == 1);  // one filter each
    std::string ticks;                                              // the y tick labels' text
    const std::string mark = "class=\"tk\" text-anchor=\"end\">";
    for (std::size_t q = p.text.find(mark); q != std::string::npos; q = p.text.find(mark, q + 1))
      ticks += p.text.substr(q + mark.size(), p.text.find('<', q) - q - mark.size()) + ";";
    CHECK(ticks.size() > 4);
    y_ticks.push_back(ticks);
  }
  for (const auto &t : y_ticks) CHECK(t == y_ticks[0]);  // the same y axis in every small plot
  CHECK(html.find("id=\"ts-01-undisturbed-slow-rotation-a-qad\"") == std::string::npos);  // no overlay plot
}

TEST_CASE("box plots per BROAD group: one box per filter in each of undisturbed and disturbed", "[report]") {
  // The bundled trial under two BROAD names, one per group: each box holds that group's one job per filter,
  // so its quartiles and median are that job's score (a flat box at the value).
  const std::string dir = test::temp_dir("report-boxes-data");
  const std::string trial = test::source_dir() + "/datasets/broad/01_undisturbed_slow_rotation_A.mat";
  fs::copy_file(trial, dir + "/01_undisturbed_a.mat");
  fs::copy_file(trial, dir + "/24_disturbed_b.mat");
  const RunSummary s =
      test::run_graph_text("report-boxes", "experiment: boxes\ninputs: [{type: broad, paths: [\"" + dir +
                                               "/*.mat\"]}]\nfilters: [gyro, madgwick]\nsinks:\n"
                                               "  - {type: metrics, metrics: [total_rmse], out: t, print: false}\n"
                                               "  - {type: report}\n");
  REQUIRE(s.ok());
  const std::string html =
      read_file((fs::temp_directory_path() / ("attitude-test-" + std::to_string(::getpid()) + "-report-boxes") / "out" /
                 "report.html")
                    .string());
  const auto box = svg_by_id(svgs(html), "dist-box-group");
  const auto boxes = tags(box.text, "<rect ", "class=\"boxq\"");
  REQUIRE(boxes.size() == 4);  // 2 groups x 2 filters
  CHECK_THAT(box.text, Contains("BROAD group undisturbed: median") && Contains("BROAD group disturbed: median"));
  // The same data in both groups: each filter's two boxes have the same tooltip values.
  std::map<std::string, std::vector<std::string>> by_filter;
  for (std::size_t p = box.text.find("class=\"boxq\""); p != std::string::npos;
       p = box.text.find("class=\"boxq\"", p + 1)) {
    const std::size_t b = box.text.find("<title>", p), e = box.text.find("</title>", b);
    const std::string tip = box.text.substr(b + 7, e - b - 7);
    by_filter[tip.substr(0, tip.find(" · "))].push_back(tip.substr(tip.find(": median")));
  }
  REQUIRE(by_filter.size() == 2);
  for (const auto &[f, v] : by_filter) {
    REQUIRE(v.size() == 2);
    CHECK(v[0] == v[1]);
    CHECK_THAT(v[0], Contains(", n 1"));
  }
}
