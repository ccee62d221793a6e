#include "text_layout.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace attitude::cli {
namespace {

constexpr std::size_t kMinColumn = 10, kBelowUnder = 24;

// Where `word` may be cut to fit `room`: after the last ',' '/' or '|' within it, else at `room`.
std::size_t cut_at(const std::string &word, std::size_t room) {
  for (std::size_t k = std::min(room, word.size()); k > 1; --k)
    if (std::strchr(",/|", word[k - 1])) return k;
  return room;
}

}  // namespace

std::size_t output_width() {
  if (const char *c = std::getenv("COLUMNS")) {
    char *end = nullptr;
    const long v = std::strtol(c, &end, 10);
    if (end != c && *end == '\0' && v >= 20 && v <= 100000) return static_cast<std::size_t>(v);
  }
  winsize ws{};
  if (::isatty(STDOUT_FILENO)) return ::ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col >= 20 ? ws.ws_col : 80;
  return 100000;  // not a terminal: no wrapping
}

std::vector<std::string> wrap_lines(const std::string &text, std::size_t width, const std::string &indent) {
  std::vector<std::string> lines;
  std::string line;
  auto room = [&] {
    const std::size_t used = (lines.empty() ? 0 : indent.size()) + line.size();
    return width > used ? width - used : std::size_t{0};
  };
  auto flush = [&] {
    lines.push_back((lines.empty() ? "" : indent) + line);
    line.clear();
  };
  std::size_t at = 0;
  while (at < text.size()) {
    if (text[at] == ' ') {
      ++at;
      continue;
    }
    if (text[at] == '\n') {
      flush();
      ++at;
      continue;
    }
    const std::size_t end = std::min(text.find_first_of(" \n", at), text.size());
    std::string word = text.substr(at, end - at);
    at = end;
    while (!word.empty()) {
      const std::size_t need = word.size() + (line.empty() ? 0 : 1);
      if (need <= room()) {
        line += (line.empty() ? "" : " ") + word;
        break;
      }
      if (!line.empty()) {
        flush();
        continue;
      }
      // A word longer than a whole line: cut it where it breaks best.
      const std::size_t k = cut_at(word, std::max<std::size_t>(room(), 1));
      line = word.substr(0, k);
      word.erase(0, k);
      flush();
    }
  }
  if (!line.empty() || lines.empty()) flush();
  return lines;
}

std::string wrap_text(const std::string &text, std::size_t width, const std::string &indent) {
  std::string out;
  for (const auto &l : wrap_lines(text, width, indent)) out += l + "\n";
  return out;
}

namespace {

// Column widths for `t` in `width`: natural, then the wrappable columns (of the first `n`) narrowed, widest
// first, down to their floor.
std::vector<std::size_t> fitted_widths(const Table &t, std::size_t n, std::size_t width,
                                       const std::vector<bool> &wrap) {
  std::vector<std::size_t> w(n);
  for (std::size_t c = 0; c < n; ++c) w[c] = t.columns[c].size();
  for (const auto &r : t.rows)
    for (std::size_t c = 0; c < r.size() && c < n; ++c) w[c] = std::max(w[c], r[c].size());
  std::size_t total = 0;
  for (std::size_t c = 0; c < n; ++c) total += w[c] + (c ? 2 : 0);
  for (; total > width; --total) {
    std::size_t widest = n;
    for (std::size_t c = 0; c < n; ++c)
      if (c < wrap.size() && wrap[c] && w[c] > std::max(t.columns[c].size(), kMinColumn) &&
          (widest == n || w[c] > w[widest]))
        widest = c;
    if (widest == n) break;
    --w[widest];
  }
  return w;
}

std::size_t sum_width(const std::vector<std::size_t> &w) {
  std::size_t s = 0;
  for (std::size_t c = 0; c < w.size(); ++c) s += w[c] + (c ? 2 : 0);
  return s;
}

// The first w.size() cells of a row, each wrapped to its width when wrappable, side by side.
std::string row_text(const Table &t, const std::vector<std::string> &cells, const std::vector<std::size_t> &w,
                     const std::vector<bool> &wrap) {
  const std::size_t n = w.size();
  std::vector<std::vector<std::string>> parts(n);
  std::size_t height = 1;
  for (std::size_t c = 0; c < n; ++c) {
    const std::string &v = c < cells.size() ? cells[c] : std::string();
    parts[c] = (c < wrap.size() && wrap[c] && v.size() > w[c]) ? wrap_lines(v, w[c]) : std::vector<std::string>{v};
    height = std::max(height, parts[c].size());
  }
  std::string s;
  for (std::size_t line = 0; line < height; ++line) {
    std::string l;
    for (std::size_t c = 0; c < n; ++c) {
      const std::string v = line < parts[c].size() ? parts[c][line] : std::string();
      const bool right = c < t.numeric.size() && t.numeric[c];
      const std::string pad(w[c] - std::min(w[c], v.size()), ' ');
      l += (c ? "  " : "") + (right ? pad + v : v + pad);
    }
    while (!l.empty() && l.back() == ' ') l.pop_back();
    s += l + "\n";
  }
  return s;
}

}  // namespace

std::string table_text(const Table &t, std::size_t width, const std::vector<bool> &wrap) {
  const std::size_t n = t.columns.size();
  std::vector<std::size_t> w = fitted_widths(t, n, width, wrap);
  // The last column keeps at least kBelowUnder characters (or its natural width) beside the others, else it
  // goes under its row.
  std::size_t natural_last = n ? t.columns[n - 1].size() : 0;
  for (const auto &r : t.rows)
    if (n && r.size() >= n) natural_last = std::max(natural_last, r[n - 1].size());
  const bool below = n > 1 && wrap.size() >= n && wrap[n - 1] &&
                     (sum_width(w) > width || w[n - 1] < std::min(natural_last, kBelowUnder));
  if (below) w = fitted_widths(t, n - 1, width, wrap);
  std::string out;
  if (!t.title.empty()) out += t.title + "\n";
  out += row_text(t, t.columns, w, wrap);
  if (below) out += "    (" + t.columns[n - 1] + " below each row)\n";
  out += std::string(std::min(sum_width(w), width), '-') + "\n";
  for (const auto &r : t.rows) {
    out += row_text(t, r, w, wrap);
    if (below && r.size() >= n && !r[n - 1].empty())
      for (const auto &l : wrap_lines(r[n - 1], width > 24 ? width - 4 : 20)) out += "    " + l + "\n";
  }
  return out;
}

}  // namespace attitude::cli
