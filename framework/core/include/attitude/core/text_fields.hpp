// The one tokeniser of the framework's text readers (CSV-like tables, the manifest, the WMM coefficients, the
// report's series files): a line split into fields, by a delimiter or by runs of white space.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace attitude {

// White space as the readers trim it: blanks of a line, and a CRLF file's '\r'.
inline constexpr std::string_view kBlanks = " \t\r";
// Every white-space character of the C locale (isspace).
inline constexpr std::string_view kWhiteSpace = " \t\n\v\f\r";

// `s` without the characters of `chars` at either end.
std::string_view trim_text(std::string_view s, std::string_view chars = kBlanks);

// The fields of `line` between each `delim` (so n delimiters give n + 1 fields, a trailing one empty), each
// trimmed of `trim` characters ("" keeps them).
std::vector<std::string_view> split_fields(std::string_view line, char delim, std::string_view trim = kBlanks);

// The fields of `line` separated by runs of `spaces` characters (none for a line of only those).
std::vector<std::string_view> split_words(std::string_view line, std::string_view spaces = kBlanks);

// The same as strings.
std::vector<std::string> as_strings(const std::vector<std::string_view> &fields);

}  // namespace attitude
