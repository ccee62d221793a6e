// Reading numeric text tables (CSV or whitespace-separated) with errors that name the file and line.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace attitude {

struct TextTable {
  std::vector<std::string> header;  // column names, if the table has a header line
  std::size_t cols = 0;
  std::vector<double> values;       // row-major, rows() x cols
  std::vector<std::size_t> lines;   // the 1-based line number of each row in the file
  std::size_t rows() const { return cols ? values.size() / cols : 0; }
  double at(std::size_t r, std::size_t c) const { return values[r * cols + c]; }
};

struct TextTableOptions {
  char delimiter = ',';        // ' ' means any run of spaces or tabs
  bool header = false;         // first non-empty line holds column names
  std::size_t min_cols = 1;    // every row must have between min_cols and max_cols values
  std::size_t max_cols = 0;    // 0 = same as min_cols
  bool allow_nan = true;       // "nan", "NaN" accepted (strtod); "inf" likewise
};

// Throws Error "<path>:<line>: ..." for a wrong column count or a non-numeric field, and
// "<path>: ..." if the file cannot be read. Blank lines and lines starting with '#' are skipped. Rows
// with fewer columns than the widest allowed are padded with NaN.
TextTable read_text_table(const std::string &path, const TextTableOptions &options);

// The same, on text already in memory (`name` is used in messages).
TextTable parse_text_table(const std::string &text, const std::string &name, const TextTableOptions &options);

// Reads a whole file; throws Error "<path>: cannot read ...".
std::string read_file(const std::string &path);

}  // namespace attitude
