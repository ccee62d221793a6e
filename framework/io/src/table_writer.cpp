#include <attitude/core/error.hpp>
#include <attitude/core/json.hpp>
#include <attitude/io/table_writer.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace attitude {

std::string fmt(double v, int decimals) {
  if (std::isnan(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string csv_quote(const std::string &s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}

std::string Table::to_text() const {
  std::vector<std::size_t> w(columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c) w[c] = columns[c].size();
  for (const auto &r : rows)
    for (std::size_t c = 0; c < r.size() && c < w.size(); ++c) w[c] = std::max(w[c], r[c].size());
  auto line = [&](const std::vector<std::string> &cells) {
    std::string s;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const std::string &v = c < cells.size() ? cells[c] : std::string();
      const bool right = c < numeric.size() && numeric[c];
      const std::string pad(w[c] - std::min(w[c], v.size()), ' ');
      s += (c ? "  " : "") + (right ? pad + v : v + (c + 1 < columns.size() ? pad : std::string()));
    }
    return s + "\n";
  };
  std::string out;
  if (!title.empty()) out += title + "\n";
  out += line(columns);
  std::size_t total = 0;
  for (std::size_t c = 0; c < w.size(); ++c) total += w[c] + (c ? 2 : 0);
  out += std::string(total, '-') + "\n";
  for (const auto &r : rows) out += line(r);
  return out;
}

std::string Table::to_csv() const {
  std::string out;
  for (std::size_t c = 0; c < columns.size(); ++c) out += (c ? "," : "") + csv_quote(columns[c]);
  out += "\n";
  for (const auto &r : rows) {
    for (std::size_t c = 0; c < columns.size(); ++c) out += (c ? "," : "") + csv_quote(c < r.size() ? r[c] : "");
    out += "\n";
  }
  return out;
}

std::string Table::to_markdown() const {
  auto esc = [](const std::string &s) {
    std::string o;
    for (char c : s) o += (c == '|') ? std::string("\\|") : std::string(1, c);
    return o;
  };
  std::string out;
  if (!title.empty()) out += "**" + esc(title) + "**\n\n";
  out += "|";
  for (const auto &c : columns) out += " " + esc(c) + " |";
  out += "\n|";
  for (std::size_t c = 0; c < columns.size(); ++c) out += (c < numeric.size() && numeric[c]) ? "---:|" : "---|";
  out += "\n";
  for (const auto &r : rows) {
    out += "|";
    for (std::size_t c = 0; c < columns.size(); ++c) out += " " + esc(c < r.size() ? r[c] : "") + " |";
    out += "\n";
  }
  return out;
}

std::string Table::to_json() const {
  const auto quote = [](const std::string &c) { return json_quote(c); };
  // A cell that is a JSON number is written as one, as its text; any other as a string.
  const auto cell = [&](const std::string &c) { return is_json_number(c) ? c : quote(c); };
  std::string o = "{\"title\": " + quote(title) + ", \"columns\": [";
  for (std::size_t c = 0; c < columns.size(); ++c) o += (c ? ", " : "") + quote(columns[c]);
  o += "], \"rows\": [";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    o += r ? ",\n  [" : "\n  [";
    for (std::size_t c = 0; c < columns.size(); ++c) o += (c ? ", " : "") + cell(c < rows[r].size() ? rows[r][c] : "");
    o += "]";
  }
  return o + "\n]}\n";
}

}  // namespace attitude
