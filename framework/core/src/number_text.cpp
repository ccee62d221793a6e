// The one number formatter and parser, on std::to_chars and std::from_chars: locale-independent (a program or
// a Python host that set LC_NUMERIC to a decimal-comma locale still writes and reads "2.5"), with printf's
// "%.*g" text and strtod's syntax, which the readers' messages and tests describe (leading white space, '+',
// hexadecimal "0x1p-2").
#include <locale.h>
#include <stdlib.h>

#include <attitude/core/number_text.hpp>
#include <charconv>
#include <cmath>
#include <system_error>

namespace attitude {
namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
}

// A value out of a double's range as strtod gives it (+-inf above, 0 or the nearest subnormal below), in the
// C locale whatever the program's: strtod_l over the same text. Only out-of-range texts come here.
double out_of_range(const std::string &s) {
  static const locale_t c_locale = ::newlocale(LC_ALL_MASK, "C", static_cast<locale_t>(nullptr));
  return ::strtod_l(s.c_str(), nullptr, c_locale);
}

}  // namespace

std::string format_number(double v, int digits) {
  // to_chars with a precision is printf's "%.*g" in the C locale.
  char buf[64];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  return std::string(buf, r.ptr);
}

bool parse_number(const std::string &s, double &v, NonFinite non_finite) {
  const char *p = s.data(), *end = s.data() + s.size();
  while (p < end && is_space(*p)) ++p;
  bool negative = false;
  if (p < end && (*p == '+' || *p == '-')) negative = *p++ == '-';
  if (p == end || *p == '+' || *p == '-') return false;
  std::chars_format format = std::chars_format::general;
  if (end - p > 2 && p[0] == '0' && (p[1] == 'x' || p[1] == 'X')) {
    format = std::chars_format::hex;
    p += 2;
  }
  double x = 0;
  const std::from_chars_result r = std::from_chars(p, end, x, format);
  if (r.ptr != end || r.ptr == p) return false;
  if (r.ec == std::errc::result_out_of_range)
    v = out_of_range(s);
  else if (r.ec != std::errc())
    return false;
  else
    v = negative ? -x : x;
  return non_finite == NonFinite::accepted || std::isfinite(v);
}

}  // namespace attitude
