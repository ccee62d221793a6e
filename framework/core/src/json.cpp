#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/core/json.hpp>
#include <attitude/core/number_text.hpp>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace attitude {
namespace {

// nlohmann's message without its "[json.exception.parse_error.101] parse error at line 3, column 4: " prefix.
std::string detail(const std::string &what) {
  std::string s = what;
  if (s.rfind("[json.exception.", 0) == 0) s.erase(0, s.find("] ") == std::string::npos ? 0 : s.find("] ") + 2);
  const std::size_t colon = s.find(": ");
  if (s.rfind("parse error", 0) == 0 && colon != std::string::npos) s.erase(0, colon + 2);
  return s;
}

std::string type_error(const std::string &where, const char *key, const char *expected, const Json &v) {
  return where + ": field '" + key + "': " + expected + " expected, not " + v.type_name();
}

// Builds the document as nlohmann's own DOM builder does, numbers handed over as their text.
class NumbersAsText {
 public:
  explicit NumbersAsText(Json &j) : dom_(j, true) {}
  bool null() { return dom_.null(); }
  bool boolean(bool v) { return dom_.boolean(v); }
  bool number_integer(Json::number_integer_t v) { return text(std::to_string(v)); }
  bool number_unsigned(Json::number_unsigned_t v) { return text(std::to_string(v)); }
  bool number_float(Json::number_float_t, const Json::string_t &s) { return text(s); }
  bool string(Json::string_t &s) { return dom_.string(s); }
  bool binary(Json::binary_t &b) { return dom_.binary(b); }
  bool start_object(std::size_t n) { return dom_.start_object(n); }
  bool key(Json::string_t &k) { return dom_.key(k); }
  bool end_object() { return dom_.end_object(); }
  bool start_array(std::size_t n) { return dom_.start_array(n); }
  bool end_array() { return dom_.end_array(); }
  template <class Exception>
  bool parse_error(std::size_t pos, const std::string &token, const Exception &e) {
    return dom_.parse_error(pos, token, e);
  }

 private:
  bool text(Json::string_t s) { return dom_.string(s); }
  nlohmann::detail::json_sax_dom_parser<Json> dom_;
};

std::string whole_file(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw Error(path + ": cannot read");
  return s.str();
}

[[noreturn]] void rethrow_parse_error(const Json::parse_error &e, const std::string &text, const std::string &where) {
  // The line of the byte where parsing stopped (e.byte is 1-based).
  const std::size_t at = std::min<std::size_t>(e.byte ? e.byte - 1 : 0, text.size());
  std::size_t line = 1;
  for (std::size_t i = 0; i < at; ++i) line += text[i] == '\n' ? 1 : 0;
  throw Error(where + ":" + std::to_string(line) + ": not valid JSON: " + detail(e.what()));
}

}  // namespace

Json parse_json_numbers_as_text(const std::string &text, const std::string &where) {
  Json j;
  NumbersAsText sax(j);
  try {
    Json::sax_parse(text, &sax);
  } catch (const Json::parse_error &e) {
    rethrow_parse_error(e, text, where);
  } catch (const Json::exception &e) {  // e.g. out_of_range 406: a number too large for a double
    throw Error(where + ": not valid JSON: " + detail(e.what()));
  }
  return j;
}

Json read_json_file_numbers_as_text(const std::string &path) {
  return parse_json_numbers_as_text(whole_file(path), path);
}

Json parse_json(const std::string &text, const std::string &where) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error &e) {
    rethrow_parse_error(e, text, where);
  } catch (const Json::exception &e) {  // e.g. out_of_range 406: a number too large for a double
    throw Error(where + ": not valid JSON: " + detail(e.what()));
  }
}

Json read_json_file(const std::string &path) {
  return parse_json(whole_file(path), path);
}

std::string json_quote(const std::string &s) {
  return Json(s).dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string json_inline(const Json &v, const std::vector<std::pair<std::string, std::string>> &break_before) {
  switch (v.type()) {
    case Json::value_t::object: {
      std::string o = "{";
      bool first = true;
      for (const auto &[k, x] : v.items()) {
        std::string gap = " ";
        for (const auto &[key, text] : break_before)
          if (key == k) gap = text;
        o += (first ? "" : "," + gap) + json_quote(k) + ": " + json_inline(x);
        first = false;
      }
      return o + "}";
    }
    case Json::value_t::array: {
      std::string o = "[";
      for (std::size_t i = 0; i < v.size(); ++i) o += (i ? ", " : "") + json_inline(v[i]);
      return o + "]";
    }
    case Json::value_t::string:
      return json_quote(v.get_ref<const std::string &>());
    case Json::value_t::number_float: {
      const double d = v.get<double>();
      return std::isfinite(d) ? format_number(d) : "null";
    }
    default:
      return v.dump();  // null, true/false, integers
  }
}

bool is_json_number(const std::string &text) {
  // RFC 8259: -? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?
  std::size_t i = 0;
  const std::size_t n = text.size();
  auto digits = [&] {
    const std::size_t start = i;
    while (i < n && text[i] >= '0' && text[i] <= '9') ++i;
    return i > start;
  };
  if (i < n && text[i] == '-') ++i;
  if (i < n && text[i] == '0')
    ++i;
  else if (!digits())
    return false;
  if (i < n && text[i] == '.') {
    ++i;
    if (!digits()) return false;
  }
  if (i < n && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    if (i < n && (text[i] == '+' || text[i] == '-')) ++i;
    if (!digits()) return false;
  }
  return i == n && n > 0;
}

const Json &json_field(const Json &object, const char *key, const std::string &where) {
  if (!object.is_object()) throw Error(where + ": an object expected, not " + std::string(object.type_name()));
  const auto it = object.find(key);
  if (it == object.end()) throw Error(where + ": field '" + key + "': missing");
  return *it;
}

std::string json_string(const Json &object, const char *key, const std::string &where) {
  const Json &v = json_field(object, key, where);
  if (!v.is_string()) throw Error(type_error(where, key, "a string", v));
  return v.get<std::string>();
}

uint64_t json_uint(const Json &object, const char *key, const std::string &where) {
  const Json &v = json_field(object, key, where);
  if (!v.is_number_unsigned()) throw Error(type_error(where, key, "an integer >= 0", v));
  return v.get<uint64_t>();
}

bool json_bool(const Json &object, const char *key, const std::string &where) {
  const Json &v = json_field(object, key, where);
  if (!v.is_boolean()) throw Error(type_error(where, key, "true or false", v));
  return v.get<bool>();
}

double json_number_or_nan(const Json &object, const char *key, const std::string &where) {
  const Json *v = json_optional(object, key);
  if (!v) return std::numeric_limits<double>::quiet_NaN();
  if (!v->is_number()) throw Error(type_error(where, key, "a number or null", *v));
  return v->get<double>();
}

const Json *json_optional(const Json &object, const char *key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() || it->is_null() ? nullptr : &*it;
}

const Json &json_array(const Json &object, const char *key, const std::string &where) {
  const Json &v = json_field(object, key, where);
  if (!v.is_array()) throw Error(type_error(where, key, "a list", v));
  return v;
}

}  // namespace attitude
