// JSON read and written through nlohmann-json, with the framework's errors: a file that is not JSON names its
// line, a field of the wrong type names the field and what was expected.
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace attitude {

// Objects keep their keys in the order of the text (run.json lists parameters in the descriptor's order).
using Json = nlohmann::ordered_json;

// The JSON text of `path`. Throws Error "<path>: cannot read" or "<path>:<line>: not valid JSON: <why>".
Json read_json_file(const std::string &path);
// `text` as JSON; errors as read_json_file's, `where` in place of the path.
Json parse_json(const std::string &text, const std::string &where);

// As parse_json, with every number as a string holding its text as written ("2.350" stays "2.350"): for
// tables, whose cells are text.
Json parse_json_numbers_as_text(const std::string &text, const std::string &where);
Json read_json_file_numbers_as_text(const std::string &path);

// `s` as a JSON string: quoted, with '"', '\' and control characters escaped, bytes that are not UTF-8
// replaced by U+FFFD (every JSON reader reads it back).
std::string json_quote(const std::string &s);

// `v` on one line: {"a": 1, "b": [2, 3]} (": " and ", " between items); strings as json_quote writes them,
// integers as integers, other numbers as format_number's 17 significant digits (what reads back to the same
// double), non-finite numbers as null. In the object `v` (not in those nested in it), a key listed in
// `break_before` is preceded by its text instead of the single space (run.json breaks a job's line before its
// scores).
std::string json_inline(const Json &v, const std::vector<std::pair<std::string, std::string>> &break_before = {});

// Whether `text` is a number in JSON's grammar ("2.5", "-1e-3", "7"; not "0x10", ".5", "1.", "nan").
bool is_json_number(const std::string &text);

// Typed fields of an object; each throws Error "<where>: field '<key>': missing" or "...: <type> expected".
const Json &json_field(const Json &object, const char *key, const std::string &where);
std::string json_string(const Json &object, const char *key, const std::string &where);
uint64_t json_uint(const Json &object, const char *key, const std::string &where);
bool json_bool(const Json &object, const char *key, const std::string &where);
// A number, or NaN for null or a missing field.
double json_number_or_nan(const Json &object, const char *key, const std::string &where);
// The field when present (null counts as absent); nullptr otherwise.
const Json *json_optional(const Json &object, const char *key);
// An array field (missing: an empty one is not assumed; use json_optional for that).
const Json &json_array(const Json &object, const char *key, const std::string &where);

}  // namespace attitude
