// What the built-in sinks share: the table sinks' options and output, the per-recording sinks' options.
#pragma once

#include <attitude/experiment/kinds.hpp>
#include <string>
#include <vector>

#include "../graph_yaml.hpp"

namespace attitude {

// `group_by` and `print` of a table sink.
void parse_group_by(graph_yaml::Ctx &c, const YAML::Node &e, const std::string &f, std::string &group_by);
void parse_print(graph_yaml::Ctx &c, const YAML::Node &e, const std::string &f, bool &print);

// The table to the run's log (when `print`) and, when `out` is given, written whole as <out><suffix>.csv, .md
// and .json under the output folder: the files go to the summary's files and end.tables, a failure to its
// problems.
void emit_table(const Table &t, const std::string &out, bool print, const std::string &suffix, RunEnd &end);
// The files emit_table writes for `out` and each of the suffixes (relative to the output folder; none for "").
std::vector<std::string> table_files(const std::string &out, const std::vector<std::string> &suffixes);

// `dir`, `recordings` and `every` of a sink writing files per recording.
void parse_recording_files(graph_yaml::Ctx &c, const YAML::Node &e, const std::string &f, std::string &dir,
                           std::vector<std::string> &recordings, std::size_t &every);
// Whether the recording matches one of the patterns (no pattern: every recording).
bool selected(const std::vector<std::string> &patterns, const std::string &recording);

}  // namespace attitude
