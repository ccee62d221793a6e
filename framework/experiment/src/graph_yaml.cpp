#include "graph_yaml.hpp"

#include <algorithm>
#include <attitude/core/edit_distance.hpp>
#include <attitude/core/number_text.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace attitude::graph_yaml {

std::string join(const std::vector<std::string> &v, const char *sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string join_or(const std::vector<std::string> &v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i == 0 ? "" : i + 1 == v.size() ? " or " : ", ") + v[i];
  return s;
}

SourcePos Ctx::pos(const YAML::Node &n) const {
  SourcePos p;
  p.file = file;
  if (n.IsDefined() && !n.Mark().is_null()) {
    p.line = n.Mark().line + 1;
    p.column = n.Mark().column + 1;
  }
  return p;
}

void Ctx::error(const YAML::Node &n, const std::string &field, const std::string &msg) {
  problems.push_back(pos(n).str() + ": " + field + ": " + msg);
}

std::string Ctx::expand(const YAML::Node &n, const std::string &field, const std::string &s,
                        std::vector<std::string> *unknown) {
  bool cut = false;
  std::string out = substitute(s, vars, unknown, kMaxExpandedBytes - expanded, &cut);
  expanded += out.size();
  if (cut) {
    error(n, field,
          "substituting ${...} would make more than " + std::to_string(kMaxExpandedBytes) +
              " bytes of text in this graph (a variable that expands to itself many times?)");
    throw GraphError(problems);
  }
  return out;
}

const char *kind_name(const YAML::Node &n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Scalar:
      return "a scalar";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "nothing";
  }
}

std::string closest(const std::string &key, const std::vector<std::string> &allowed) {
  return closest_name(key, allowed, 3);
}

// Reports keys of mapping `n` that are not in `allowed`.
void check_keys(Ctx &c, const YAML::Node &n, const std::string &where, const std::vector<std::string> &allowed) {
  for (const auto &kv : n) {
    const std::string k = kv.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      const std::string hint = closest(k, allowed);
      c.error(kv.first, where.empty() ? k : where + "." + k,
              "unknown key" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)") +
                  "; expected one of: " + join(allowed, ", "));
    }
  }
}

bool get_string(Ctx &c, const YAML::Node &n, const std::string &field, std::string &out, bool substitute_vars) {
  if (!n.IsScalar()) {
    c.error(n, field, std::string("expected a string, found ") + kind_name(n));
    return false;
  }
  if (!substitute_vars) {
    out = n.Scalar();
    return true;
  }
  std::vector<std::string> unknown;
  out = c.expand(n, field, n.Scalar(), &unknown);
  for (const auto &u : unknown)
    c.error(n, field, "unknown variable ${" + u + "} (define it under 'vars' or in the environment)");
  return unknown.empty();
}

void get_string_list(Ctx &c, const YAML::Node &n, const std::string &field, std::vector<std::string> &out) {
  if (n.IsScalar()) {
    std::string s;
    if (get_string(c, n, field, s)) out.push_back(s);
    return;
  }
  if (!n.IsSequence()) {
    c.error(n, field, std::string("expected a string or a list of strings, found ") + kind_name(n));
    return;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    std::string s;
    if (get_string(c, n[i], field + "[" + std::to_string(i) + "]", s)) out.push_back(s);
  }
}

bool parse_double(const std::string &s, double &v) {
  return parse_number(s, v);
}

bool get_double(Ctx &c, const YAML::Node &n, const std::string &field, double &out, double min, double max) {
  std::string s;
  double v = 0;
  if (!n.IsScalar() || !parse_double(c.expand(n, field, n.Scalar()), v)) {
    c.error(n, field, "expected a finite number");
    return false;
  }
  if (v < min || v > max) {
    std::ostringstream o;
    o << v << " outside [" << min << ", " << max << "]";
    c.error(n, field, o.str());
    return false;
  }
  out = v;
  return true;
}

bool get_bool(Ctx &c, const YAML::Node &n, const std::string &field, bool &out) {
  if (n.IsScalar()) {
    try {
      out = n.as<bool>();
      return true;
    } catch (const YAML::Exception &) {
    }
  }
  c.error(n, field, "expected true or false");
  return false;
}

void check_output_path(Ctx &c, const YAML::Node &n, const std::string &field, const std::string &path,
                       bool may_be_empty) {
  if (!n) return;
  auto bad = [&](const std::string &why) { c.error(n, field, "'" + path + "': " + why); };
  if (path.empty()) {
    if (!may_be_empty) c.error(n, field, "empty: expected a path relative to the results folder");
    return;
  }
  for (unsigned char ch : path)
    if (ch < 0x20 || ch == 0x7f) return bad("control characters are not allowed in a file name");
  const std::filesystem::path p(path);
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory())
    return bad("expected a path relative to the results folder (absolute paths are not allowed)");
  const std::filesystem::path norm = p.lexically_normal();
  if (norm.empty() || norm == "." || norm == "./")
    return bad("names the results folder itself; expected a file or folder in it");
  if (*norm.begin() == "..") return bad("leaves the results folder; expected a path inside it");
}

}  // namespace attitude::graph_yaml
