// What a table of a results folder holds, for its HTML table and its charts: which columns are labels
// and which are numbers, how rows group, the units of the columns, and the best cells.
#include <algorithm>
#include <attitude/core/metrics.hpp>
#include <attitude/core/number_text.hpp>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "report_internal.hpp"

namespace attitude::report {
namespace {

bool is_count(const std::string &header) {
  return header == "n" || header == "recordings" || header == "sets";
}

// "mean (6)" rows (a filter's mean over its recordings) form one group, shown last.
std::string group_key(const std::string &cell) {
  return cell.rfind("mean (", 0) == 0 ? std::string("mean") : cell;
}

bool is_missing(const std::string &s) {
  return s.empty() || s == "-" || s == "nan" || s == "FAILED";
}

}  // namespace

CellValue parse_cell(const std::string &s) {
  CellValue c;
  std::string v = s;
  if (!v.empty() && v.back() == '*') {
    v.pop_back();
    c.partial = true;
  }
  if (v.empty()) return c;
  double x = 0;
  if (!parse_number(v, x)) return c;
  c.has = true;
  c.value = x;
  return c;
}

TableModel model_of(const TableFile &t) {
  TableModel m;
  const std::size_t nc = t.columns.size();
  m.numeric.assign(nc, false);
  for (std::size_t c = 1; c < nc; ++c) {
    bool all = true, any = false;
    for (const auto &r : t.rows) {
      const CellValue v = parse_cell(r[c]);
      if (v.has)
        any = true;
      else if (!is_missing(r[c]))
        all = false;
    }
    m.numeric[c] = all && any;
  }
  m.label_columns = 1;
  while (m.label_columns < 2 && m.label_columns < nc && !m.numeric[m.label_columns]) ++m.label_columns;
  for (std::size_t c = m.label_columns; c < nc; ++c)
    if (m.numeric[c] && !is_count(t.columns[c])) m.metric_columns.push_back(c);
  m.scores = t.columns[0] == "filter";

  auto add = [](std::vector<std::string> &v, const std::string &s) {
    if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
  };
  if (m.label_columns >= 2) {
    bool mean = false;
    for (const auto &r : t.rows) {
      const std::string g = group_key(r[1]);
      m.row_group.push_back(g);
      if (g == "mean")
        mean = true;
      else
        add(m.groups, g);
      add(m.series, r[0]);
    }
    if (mean) m.groups.push_back("mean");
    std::map<std::string, std::size_t> per_group;
    for (const auto &g : m.row_group) ++per_group[g];
    const bool one_each =
        std::all_of(per_group.begin(), per_group.end(), [](const auto &kv) { return kv.second == 1; });
    m.layout = m.groups.size() <= 1 ? TableModel::kSingle : one_each ? TableModel::kFlat : TableModel::kGrouped;
  } else {
    m.layout = TableModel::kPlain;
    for (const auto &r : t.rows) {
      m.row_group.push_back(r[0]);
      add(m.groups, r[0]);
    }
  }

  m.best.assign(t.rows.size(), std::vector<bool>(nc, false));
  if (!m.scores) return m;
  for (std::size_t c : m.metric_columns) {
    // The rows compared together.
    std::map<std::string, std::vector<std::size_t>> sets;
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      const std::string key = m.layout == TableModel::kGrouped ? m.row_group[r]
                              : m.layout == TableModel::kFlat  ? t.rows[r][0]
                                                               : "";
      sets[key].push_back(r);
    }
    for (const auto &[key, rows] : sets) {
      double best = std::numeric_limits<double>::infinity();
      std::size_t candidates = 0;
      for (std::size_t r : rows) {
        const CellValue v = parse_cell(t.rows[r][c]);
        if (v.has && !v.partial) {
          best = std::min(best, v.value);
          ++candidates;
        }
      }
      if (candidates < 2) continue;
      for (std::size_t r : rows) {
        const CellValue v = parse_cell(t.rows[r][c]);
        if (v.has && !v.partial && v.value == best) m.best[r][c] = true;
      }
    }
  }
  return m;
}

std::string unit_of(const std::string &header) {
  for (const auto &mi : metric_catalog())
    if (header == mi.header) return "deg";
  for (const auto &st : recording_stat_catalog())
    if (header == st.header) {
      // The descriptions end with ", <unit>" or ", <unit> (<meaning>)".
      std::string d = st.description;
      const std::size_t comma = d.rfind(", ");
      if (comma == std::string::npos) return "";
      std::string u = d.substr(comma + 2);
      if (const std::size_t sp = u.find(' '); sp != std::string::npos) u.resize(sp);
      if (u == "m/s^2") return "m/s²";
      if (u == "uT") return "µT";
      return u;
    }
  if (header == "us/sample") return "µs";
  if (header == "relative") return "×";
  return "";
}

std::string description_of(const std::string &header) {
  for (const auto &mi : metric_catalog())
    if (header == mi.header) return mi.description;
  for (const auto &st : recording_stat_catalog())
    if (header == st.header) {
      std::string d = st.description;  // the units as the axes write them
      for (const auto &[from, to] : {std::pair<std::string, std::string>{"m/s^2", "m/s²"}, {" uT", " µT"}})
        for (std::size_t p; (p = d.find(from)) != std::string::npos;) d.replace(p, from.size(), to);
      return d;
    }
  if (header == "us/sample") return "filter time per sample, µs";
  if (header == "relative") return "time per sample relative to the fastest filter";
  return "";
}

}  // namespace attitude::report
