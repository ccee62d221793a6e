#include <attitude/core/number_text.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace attitude {

std::string format_number(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

bool parse_number(const std::string &s, double &v, NonFinite non_finite) {
  if (s.empty()) return false;
  char *end = nullptr;
  v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return false;
  return non_finite == NonFinite::accepted || std::isfinite(v);
}

}  // namespace attitude
