// Reading a graph's YAML fields: the problems collected while walking the tree, and the readers of
// strings, lists, numbers and booleans that the graph and every input and sink kind use (each reports
// "<file>:<line>:<col>: <field>: <what was expected>").
#pragma once

#include <yaml-cpp/yaml.h>

#include <attitude/experiment/graph.hpp>
#include <map>
#include <string>
#include <vector>

namespace attitude::graph_yaml {

std::string join(const std::vector<std::string> &v, const char *sep = "\n");
// "a, b or c"
std::string join_or(const std::vector<std::string> &v);

// Collects problems while walking the YAML tree.
struct Ctx {
  std::string file;
  std::vector<std::string> problems;
  std::map<std::string, std::string> vars;
  // The recording properties every input of the graph provides (InputKind::properties, with recording and
  // input first), known once the inputs are parsed: what a sink's select.by may name.
  std::vector<std::string> recording_properties;
  std::size_t expanded = 0;  // bytes produced by ${NAME} substitution so far (capped: kMaxExpandedBytes)

  SourcePos pos(const YAML::Node &n) const;
  void error(const YAML::Node &n, const std::string &field, const std::string &msg);
  // `s` with ${NAME} substituted, within what is left of the graph's expansion budget. Past the budget the
  // graph is refused at once (at `n`, `field`, with the problems found so far): nothing after it is read.
  std::string expand(const YAML::Node &n, const std::string &field, const std::string &s,
                     std::vector<std::string> *unknown = nullptr);
};

const char *kind_name(const YAML::Node &n);
// The allowed word closest to `key` (edit distance below 3), or "".
std::string closest(const std::string &key, const std::vector<std::string> &allowed);
// Reports keys of mapping `n` that are not in `allowed`.
void check_keys(Ctx &c, const YAML::Node &n, const std::string &where, const std::vector<std::string> &allowed);
bool get_string(Ctx &c, const YAML::Node &n, const std::string &field, std::string &out, bool substitute_vars = true);
void get_string_list(Ctx &c, const YAML::Node &n, const std::string &field, std::vector<std::string> &out);
bool parse_double(const std::string &s, double &v);
bool get_double(Ctx &c, const YAML::Node &n, const std::string &field, double &out, double min, double max);
bool get_bool(Ctx &c, const YAML::Node &n, const std::string &field, bool &out);
// A sink's file or folder: relative, inside the results folder after normalisation ("a/../b" is "b"),
// without control characters; "" only where `may_be_empty`. Reports the field otherwise.
void check_output_path(Ctx &c, const YAML::Node &n, const std::string &field, const std::string &path,
                       bool may_be_empty);

}  // namespace attitude::graph_yaml
