#include <attitude/hosting/param_text.hpp>

#include <attitude/core/number_text.hpp>
#include <attitude/hosting/plugin_registry.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace attitude {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string &s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string labels_of(const att_param_desc &d) {
  std::string s;
  for (std::size_t k = 0; d.enum_labels && d.enum_labels[k]; ++k) s += (k ? ", " : "") + std::string(d.enum_labels[k]);
  return s;
}

// `v` for a message: 12 significant digits ("0.1", "10"), or 17 when 12 do not read back as `v`, so that a
// refused value is shown exactly.
std::string exact(double v) {
  const std::string s = format_number(v, 12);
  double back = 0;
  return parse_number(s, back) && back == v ? s : format_number(v);
}

}  // namespace

const char *bool_words() {
  return "true, false, yes, no, on, off, 1 or 0";
}

std::string param_value_problem(const att_param_desc &d, double v) {
  if (!std::isfinite(v)) return "value is not finite";
  if (d.type != ATT_PARAM_F64 && v != std::floor(v))
    return exact(v) + " is not an integer" +
           (d.type == ATT_PARAM_I64 ? "" : " (" + std::string(param_type_name(d.type)) + ")");
  if (v < d.min_value || v > d.max_value)
    return exact(v) + " is outside [" + exact(d.min_value) + ", " + exact(d.max_value) + "]" +
           (d.unit && *d.unit ? std::string(" ") + d.unit : std::string());
  return {};
}

std::string param_value_from_text(const att_param_desc &d, const std::string &text, double &v) {
  if (d.type == ATT_PARAM_ENUM) {
    for (std::size_t k = 0; d.enum_labels && d.enum_labels[k]; ++k)
      if (text == d.enum_labels[k]) {
        v = static_cast<double>(k);
        return param_value_problem(d, v);
      }
    return "'" + text + "' is not one of: " + labels_of(d);
  }
  if (d.type == ATT_PARAM_BOOL) {
    const std::string l = lower(text);
    if (l == "true" || l == "yes" || l == "on" || l == "1")
      v = 1.0;
    else if (l == "false" || l == "no" || l == "off" || l == "0")
      v = 0.0;
    else
      return "'" + text + "': expected true or false (" + bool_words() + ")";
    return param_value_problem(d, v);
  }
  if (!parse_number(text, v)) return "'" + text + "': expected a finite number";
  return param_value_problem(d, v);
}

std::string param_values_from_text(const att_param_desc &d, const std::string &text, std::vector<double> &v) {
  v.clear();
  std::string s = trim(text);
  if (s.size() >= 2 && s.front() == '[' && s.back() == ']') s = s.substr(1, s.size() - 2);
  std::vector<std::string> items;
  for (std::size_t b = 0;;) {
    const std::size_t e = s.find(',', b);
    items.push_back(trim(s.substr(b, e == std::string::npos ? std::string::npos : e - b)));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  if (items.size() != d.count)
    return "'" + trim(text) + "' gives " + std::to_string(items.size()) + " value(s), it has " +
           std::to_string(d.count);
  for (std::size_t i = 0; i < items.size(); ++i) {
    double x = 0.0;
    const std::string why = param_value_from_text(d, items[i], x);
    if (!why.empty()) return (d.count > 1 ? "[" + std::to_string(i) + "]: " : std::string()) + why;
    v.push_back(x);
  }
  return {};
}

std::string param_value_text(const att_param_desc &d, double v) {
  if (d.type == ATT_PARAM_ENUM && d.enum_labels) {
    std::size_t i = 0;
    while (d.enum_labels[i] && static_cast<double>(i) < v) ++i;
    return d.enum_labels[i] ? d.enum_labels[i] : "?";
  }
  if (d.type == ATT_PARAM_BOOL) return v != 0 ? "true" : "false";
  return format_number(v, 10);
}

std::string param_values_text(const att_param_desc &d, const std::vector<double> &v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + param_value_text(d, v[i]);
  return v.size() > 1 ? "[" + s + "]" : s;
}

}  // namespace attitude
