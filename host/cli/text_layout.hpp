// Text for the terminal: its width, paragraphs and tables wrapped to it (`attitude plugins`, `describe`).
#pragma once

#include <attitude/io/table_writer.hpp>
#include <cstddef>
#include <string>
#include <vector>

namespace attitude::cli {

// The width to print for: COLUMNS when it is a number (>= 20), else the terminal's (TIOCGWINSZ) when standard
// output is one, else no limit: a pipe or a file gets whole lines, so that a script finds a path unbroken.
std::size_t output_width();

// `text` as lines of at most `width` characters, broken at spaces, or after ',' '/' '|' where a word is too
// long, a word longer than a line cut; each line but the first begins with `indent` (counted in the width).
std::vector<std::string> wrap_lines(const std::string &text, std::size_t width, const std::string &indent = "");
std::string wrap_text(const std::string &text, std::size_t width, const std::string &indent = "");

// The table aligned as Table::to_text() aligns it, when it fits in `width`; otherwise the columns marked in `wrap`
// are narrowed, widest first (not below their header nor 10 characters), and their cells wrapped over
// several lines. When the last column is marked and would be left under 24 characters (or the table still
// does not fit), it is printed under each row instead, indented, across the whole width. A table that cannot
// fit even so is printed as narrow as it goes.
std::string table_text(const Table &t, std::size_t width, const std::vector<bool> &wrap);

}  // namespace attitude::cli
