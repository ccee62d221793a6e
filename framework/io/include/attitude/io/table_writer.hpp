// A table of text cells rendered as aligned text, CSV or Markdown (written with write_file_atomic).
#pragma once

#include <attitude/io/output_files.hpp>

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
  // {"title": ..., "columns": [...], "rows": [[...], ...]}; cells that are JSON numbers ("2.350", "12") are numbers,
  // written as their text.
  std::string to_json() const;
};

// Formats a double with `decimals` digits after the point; "nan" for NaN.
std::string fmt(double v, int decimals = 3);
// CSV field quoting (RFC 4180).
std::string csv_quote(const std::string &s);

}  // namespace attitude
