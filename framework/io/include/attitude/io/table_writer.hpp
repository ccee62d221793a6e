// A table of text cells rendered as aligned text, CSV or Markdown, and atomic file output.
#pragma once

#include <string>
#include <vector>

namespace attitude {

struct Table {
  std::string title;
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> numeric;  // per column: right-aligned in text output (default: false)

  std::string to_text() const;
  std::string to_csv() const;
  std::string to_markdown() const;
  // {"title": ..., "columns": [...], "rows": [[...], ...]}; cells that parse as numbers are numbers.
  std::string to_json() const;
};

// Formats a double with `decimals` digits after the point; "nan" for NaN.
std::string fmt(double v, int decimals = 3);
// CSV field quoting (RFC 4180).
std::string csv_quote(const std::string &s);

// Writes `content` to `path` so that `path` is either absent/old or complete: the data goes to a
// temporary file in the same folder, which is renamed over `path` when complete. Creates parent folders.
// Throws Error "<path>: ..." on failure (and removes the temporary file).
void write_file_atomic(const std::string &path, const std::string &content);

}  // namespace attitude
