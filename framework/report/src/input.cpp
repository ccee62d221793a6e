// The report's inputs: a results folder's run.json, its table .json files and its series CSV files.
#include <sys/stat.h>

#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/core/json.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/core/text_fields.hpp>
#include <attitude/experiment/builtin_kinds.hpp>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "report_internal.hpp"

namespace attitude::report {
namespace {

namespace fs = std::filesystem;

std::string read_whole(const std::string &path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path + ": cannot read: " + std::strerror(errno));
  std::ostringstream o;
  o << f.rdbuf();
  if (f.bad()) throw Error(path + ": read error");
  return o.str();
}

std::vector<std::string> split(const std::string &line, char sep) {
  return as_strings(split_fields(line, sep, ""));
}

std::string modification_time(const std::string &path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {};
  std::tm tm{};
  const std::time_t t = st.st_mtime;
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

// Table files in display order: the filters' scores first, then the others (recording statistics); by
// name, a "<x>-sweep" table right after "<x>".
bool table_before(const TableFile &a, const TableFile &b) {
  auto key = [](const TableFile &t) {
    const std::string &n = t.name, suffix = "-sweep";
    const int scores = !t.columns.empty() && t.columns[0] == "filter" ? 0 : 1;
    if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      return std::make_tuple(scores, n.substr(0, n.size() - suffix.size()), 1);
    return std::make_tuple(scores, n, 0);
  };
  return key(a) < key(b);
}

}  // namespace

const std::vector<double> *Series::column(const std::string &name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return &values[i];
  return nullptr;
}

Series read_series(const std::string &path) {
  const std::string text = read_whole(path);
  Series s;
  s.path = path;
  std::size_t pos = 0, line_no = 0;
  std::vector<std::string> header;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> f = split(line, ',');
    if (header.empty()) {
      header = f;
      if (header.size() < 3 || header[0] != "t" || header[1] != "scored")
        throw Error(path + ":" + std::to_string(line_no) +
                    ": not a series file (header t,scored,... expected, found '" + line.substr(0, 60) + "')");
      s.names.assign(header.begin() + 2, header.end());
      s.values.resize(s.names.size());
      continue;
    }
    if (f.size() != header.size())
      throw Error(path + ":" + std::to_string(line_no) + ": " + std::to_string(f.size()) + " fields, expected " +
                  std::to_string(header.size()));
    double t = 0, sc = 0;
    if (!parse_number(f[0], t, NonFinite::accepted) || !std::isfinite(t))
      throw Error(path + ":" + std::to_string(line_no) + ": t: '" + f[0] + "' is not a finite number");
    if (!parse_number(f[1], sc, NonFinite::accepted) || (sc != 0 && sc != 1))
      throw Error(path + ":" + std::to_string(line_no) + ": scored: '" + f[1] + "' is not 0 or 1");
    if (!s.t.empty() && t < s.t.back())
      throw Error(path + ":" + std::to_string(line_no) + ": t goes backwards (" + f[0] + " after " +
                  std::to_string(s.t.back()) + ")");
    s.t.push_back(t);
    s.scored.push_back(sc != 0 ? 1 : 0);
    for (std::size_t c = 2; c < f.size(); ++c) {
      double v = 0;
      if (!parse_number(f[c], v, NonFinite::accepted))
        throw Error(path + ":" + std::to_string(line_no) + ": " + header[c] + ": '" + f[c] + "' is not a number");
      s.values[c - 2].push_back(v);
    }
  }
  if (header.empty()) throw Error(path + ": empty (a series file needs a header t,scored,...)");
  return s;
}

bool read_table(const std::string &path, TableFile &t) {
  // Numbers as their text: a cell reads "2.350" as the table wrote it.
  const Json n = read_json_file_numbers_as_text(path);
  if (!n.is_object() || !n.contains("columns") || !n.contains("rows")) return false;
  t.path = path;
  if (const Json *title = json_optional(n, "title")) {
    if (!title->is_string()) throw Error(path + ": \"title\" is not a string");
    t.title = title->get<std::string>();
  }
  if (!n["columns"].is_array()) throw Error(path + ": \"columns\" is not a list");
  for (const auto &c : n["columns"]) {
    if (!c.is_string()) throw Error(path + ": a column name is not a string");
    t.columns.push_back(c.get<std::string>());
  }
  if (t.columns.empty()) throw Error(path + ": the table has no columns");
  if (!n["rows"].is_array()) throw Error(path + ": \"rows\" is not a list");
  std::size_t k = 0;
  for (const auto &r : n["rows"]) {
    ++k;
    if (!r.is_array()) throw Error(path + ": row " + std::to_string(k) + " is not a list");
    std::vector<std::string> row;
    for (const auto &c : r) {
      if (!c.is_string() && !c.is_null() && !c.is_boolean())
        throw Error(path + ": row " + std::to_string(k) + ": a cell is not a number or string");
      row.push_back(c.is_null()      ? std::string()
                    : c.is_boolean() ? (c.get<bool>() ? "true" : "false")
                                     : c.get<std::string>());
    }
    if (row.size() != t.columns.size())
      throw Error(path + ": row " + std::to_string(k) + " has " + std::to_string(row.size()) + " cells, the table " +
                  std::to_string(t.columns.size()) + " columns");
    t.rows.push_back(std::move(row));
  }
  return true;
}

namespace {

void collect_filter_labels(ReportData &d) {
  for (const auto &j : d.run.jobs)
    if (std::find(d.filter_labels.begin(), d.filter_labels.end(), j.filter_label) == d.filter_labels.end())
      d.filter_labels.push_back(j.filter_label);
}

// Series files: <root>/<series dir>/<recording>/{recording,<filter>}.csv, in the results folder or the others
// given.
void read_series_files(ReportData &d, const ReportOptions &opt) {
  std::error_code ec;
  std::string series_dir = opt.series_dir;
  if (series_dir.empty() && d.graph)
    for (const auto &s : d.graph->sinks)
      if (const auto *series = dynamic_cast<const SeriesSink *>(s.sink.get())) series_dir = series->dir;
  if (series_dir.empty()) series_dir = "series";
  std::vector<std::string> roots = {d.dir};
  roots.insert(roots.end(), opt.series_roots.begin(), opt.series_roots.end());
  auto find = [&](const std::string &rec, const std::string &file) -> std::string {
    for (const auto &r : roots) {
      const fs::path p = fs::path(r) / series_dir / safe_name(rec) / file;
      if (fs::is_regular_file(p, ec)) return p.string();
    }
    return {};
  };
  for (std::size_t i = 0; i < d.run.recordings.size(); ++i) {
    const RecordingSummary &r = d.run.recordings[i];
    if (!r.ok) continue;
    RecordingSeries rs;
    rs.recording = i;
    if (const std::string p = find(r.name, "recording.csv"); !p.empty())
      rs.data = std::make_unique<Series>(read_series(p));
    for (const auto &label : d.filter_labels)
      if (const std::string p = find(r.name, safe_name(label) + ".csv"); !p.empty())
        rs.filters.emplace_back(label, read_series(p));
    if (rs.data || !rs.filters.empty()) d.series.push_back(std::move(rs));
  }
}

}  // namespace

ReportData load_report_data(const std::string &dir, const ReportOptions &opt) {
  ReportData d;
  d.dir = dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir + ": not a folder");
  d.run_file = (fs::path(dir) / "run.json").string();
  if (!fs::exists(d.run_file, ec))
    throw Error(d.run_file + ": missing (not a results folder written by `attitude run`)");
  d.run = read_run_json(d.run_file);
  d.run_date = modification_time(d.run_file);
  collect_filter_labels(d);

  // The graph: the caller's, else the file run.json names if it has not changed since.
  if (opt.graph) {
    d.graph = opt.graph;
  } else if (is_legacy_graph_hash(d.run.graph_hash)) {
    d.graph_note = d.run_file +
                   " was written by an older attitude (its graph hash is FNV-1a, not SHA-256): its graph "
                   "cannot be checked";
  } else {
    try {
      auto g = std::make_shared<Graph>(parse_graph(d.run.graph_path));
      if (graph_hash(*g) == d.run.graph_hash) {
        d.owned_graph = g;
        d.graph = g.get();
      } else {
        d.graph_note = "the graph file " + d.run.graph_path + " has changed since the run";
      }
    } catch (const std::exception &) {
      d.graph_note = "the graph file " + d.run.graph_path + " could not be read from here";
    }
    // Else the graph's text as run.json recorded it.
    if (!d.graph && !d.run.graph_text.empty() && text_hash(d.run.graph_text) == d.run.graph_hash) {
      try {
        auto g = std::make_shared<Graph>(
            parse_graph_text(d.run.graph_text, d.run.graph_path, fs::path(d.run.graph_path).parent_path().string()));
        d.owned_graph = g;
        d.graph = g.get();
        d.graph_note.clear();
      } catch (const std::exception &) {
        // a graph that no longer parses (e.g. a base file gone): the header says why it is not shown
      }
    }
  }

  // Tables: every .json file but run.json that holds {"columns", "rows"}.
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path &p = it->path();
    if (!it->is_regular_file(ec) || p.extension() != ".json") continue;
    if (p.filename().string().find(".tmp-") != std::string::npos) continue;  // another writer's temporary file
    if (fs::equivalent(p, d.run_file, ec)) continue;
    TableFile t;
    if (!read_table(p.string(), t)) continue;
    t.name = fs::relative(p, dir, ec).replace_extension().string();
    d.tables.push_back(std::move(t));
  }
  std::sort(d.tables.begin(), d.tables.end(), table_before);
  read_series_files(d, opt);
  return d;
}

ReportData report_data_of(const RunEnd &end, const ReportOptions &opt) {
  ReportData d;
  d.dir = end.out_dir;
  d.run_file = (fs::path(end.out_dir) / "run.json").string();
  d.run = end.summary;
  d.run_date = now_utc();  // the run's end
  collect_filter_labels(d);
  d.graph = &end.graph;
  for (const RunTable &rt : end.tables) {
    TableFile t;
    t.path = (fs::path(end.out_dir) / (rt.name + ".json")).string();
    t.name = rt.name;
    t.title = rt.table.title;
    t.columns = rt.table.columns;
    t.rows = rt.table.rows;
    for (auto &row : t.rows) row.resize(t.columns.size());  // as its .json file holds it
    d.tables.push_back(std::move(t));
  }
  std::sort(d.tables.begin(), d.tables.end(), table_before);
  read_series_files(d, opt);
  return d;
}

}  // namespace attitude::report
