// The registry of input and sink kinds: one line per kind. A kind is a file of its own (src/inputs/,
// src/sinks/) that defines the function registered here.
#include <algorithm>
#include <attitude/experiment/graph.hpp>
#include <cctype>

#include "kind_registry.hpp"

namespace attitude {

InputKind broad_input_kind();  // inputs/broad.cpp
InputKind tyrex_input_kind();  // inputs/tyrex.cpp

SinkKind metrics_sink_kind();          // sinks/metrics.cpp
SinkKind recording_stats_sink_kind();  // sinks/recording_stats.cpp
SinkKind estimates_sink_kind();        // sinks/estimates.cpp
SinkKind series_sink_kind();           // sinks/series.cpp
SinkKind report_sink_kind();           // sinks/report.cpp

const std::vector<InputKind> &input_kinds() {
  static const std::vector<InputKind> kinds = {broad_input_kind(), tyrex_input_kind()};
  return kinds;
}

const InputKind *find_input_kind(const std::string &type) {
  for (const auto &k : input_kinds())
    if (k.type == type) return &k;
  return nullptr;
}

std::vector<std::string> input_kind_names() {
  std::vector<std::string> v;
  for (const auto &k : input_kinds()) v.push_back(k.type);
  return v;
}

const std::vector<SinkKind> &sink_kinds() {
  static const std::vector<SinkKind> kinds = {metrics_sink_kind(), recording_stats_sink_kind(), estimates_sink_kind(),
                                              series_sink_kind(), report_sink_kind()};
  return kinds;
}

const SinkKind *find_sink_kind(const std::string &type) {
  for (const auto &k : sink_kinds())
    if (k.type == type) return &k;
  return nullptr;
}

std::vector<std::string> sink_kind_names() {
  std::vector<std::string> v;
  for (const auto &k : sink_kinds()) v.push_back(k.type);
  return v;
}

void Sink::recording(const Recording &, std::size_t, const SinkRun &, std::vector<std::string> &) const {}
void Sink::job(const Recording &, const std::vector<Quat> &, const std::string &, const SinkRun &,
               std::vector<std::string> &) const {}
void Sink::finish(RunEnd &) const {}

void finish_sinks(RunEnd &end) {
  for (const bool last : {false, true})
    for (const auto &s : end.graph.sinks)
      if (s.sink->after_tables() == last) s.sink->finish(end);
}

std::string safe_name(std::string s) { return safe_file_name(s); }

}  // namespace attitude
