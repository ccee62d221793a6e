// YAML experiment graphs: inputs (recordings) -> filters (plugin + parameters) -> sinks.
//
// The schema is documented in docs/graph.md. Loading is two-step: parse_graph() checks the structure
// (known keys, types, required fields) and resolve_graph() checks it against the plugins found
// (filter ids, parameter keys, types, counts and ranges). Both collect every problem they find, each as
// "<file>:<line>:<col>: <path.to.field>: <what was expected>", and throw one GraphError holding all of
// them: a graph with an error never runs partly.
#pragma once

#include <attitude/experiment/selection.hpp>

#include <attitude/hosting/gate.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <attitude/sensors/qsf.hpp>
#include <attitude/experiment/kinds.hpp>

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace attitude {

class GraphError : public std::runtime_error {
 public:
  explicit GraphError(std::vector<std::string> problems);
  const std::vector<std::string> &problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

struct SourcePos {
  std::string file;
  int line = 0, column = 0;  // 1-based; 0 = unknown
  std::string str() const;   // "file:line:col"
};

struct InputSpec {
  SourcePos pos;
  std::string name;
  std::string type;                           // its kind (attitude/experiment/kinds.hpp): broad, tyrex
  std::vector<QsfDetector> detectors;         // QSF detectors run on every recording of this input
  std::shared_ptr<const InputConfig> config;  // the kind's own options, as it parsed them
  std::string text;  // its YAML entry (bases merged, ${NAME} as written): part of its jobs' identity
};

// A parameter value as written in YAML, before the plugin's descriptor gives it a type and count.
struct WrittenValue {
  enum Kind { kScalar, kList, kRange } kind = kScalar;
  SourcePos pos;
  std::string scalar;               // kScalar
  std::vector<WrittenValue> items;  // kList
  double from = 0, to = 0, step = 0;  // kRange: from, from + step, ... <= to (+ a tolerance)
};

// One parameter as a graph sets it: the key, the value as written and, once resolved against the plugin's
// descriptor (att_param_desc), its alternative values (a sweep when there are several), each of the
// parameter's count.
struct ParamSetting {
  SourcePos pos;
  std::string key;
  WrittenValue written;
  std::vector<std::vector<double>> alternatives;  // set by resolve_graph()
  std::vector<std::string> labels;                // the alternatives as text, e.g. "0.12" or "half"
  const att_param_desc *desc = nullptr;           // set by resolve_graph()
};

// The detect / wait / replay magnetometer gate around a filter (attitude/hosting/gate.hpp).
struct GateSpec {
  SourcePos pos;
  GateOptions options;              // replay_params set by resolve_graph()
  std::vector<ParamSetting> replay_params;  // as written (one value each)
};

struct FilterSpec {
  SourcePos pos;
  std::string name;    // unique label; default = plugin
  std::string plugin;  // filter id (or its last '.'-component)
  uint32_t frame = 0;  // ATT_FRAME_*
  std::vector<ParamSetting> params;
  bool gated = false;
  GateSpec gate;       // when gated
  FilterEntry entry;   // set by resolve_graph()
  std::string text;    // its YAML entry but its name and params (${NAME} as written): part of its jobs' identity
};

struct SinkSpec {
  SourcePos pos;
  std::string type;                  // its kind (attitude/experiment/kinds.hpp): metrics, recording-stats,
                                     // estimates, series, report
  std::shared_ptr<const Sink> sink;  // the kind's own options and behaviour, as it parsed them
};

struct Graph {
  std::string path;
  std::string text;  // the graph as parsed (bases merged), for hashing
  std::string experiment;
  std::string description;
  std::map<std::string, std::string> vars;
  std::vector<std::string> plugin_paths;
  std::vector<InputSpec> inputs;
  std::vector<FilterSpec> filters;
  std::vector<SinkSpec> sinks;
  unsigned threads = 0;  // worker threads the graph asks for (0 = all cores; the CLI's -j wins)
};

// Reads and checks the structure of a graph file; throws GraphError (or Error if unreadable).
Graph parse_graph(const std::string &path);
// The same from text (`name` is used as the file name in messages, `dir` as ${GRAPH_DIR}).
Graph parse_graph_text(const std::string &text, const std::string &name, const std::string &dir);

// Resolves plugin ids and parameter values against the registry; throws GraphError listing every problem.
void resolve_graph(Graph &g, const PluginRegistry &registry);

// The folder of the project's machine-wide cache (the unpacked development set, tools/dev-datasets.sh):
// ATTITUDE_CACHE, else $XDG_CACHE_HOME/attitude, else ~/.cache/attitude. Graphs see it as ${ATTITUDE_CACHE}.
std::string attitude_cache_dir();

// Limits checked before anything is built from a graph (docs/graph.md, "Limits"): the graph file and its
// bases together, and all the text ${NAME} substitution produces in one graph.
constexpr std::size_t kMaxGraphBytes = std::size_t(1) << 20;     // 1 MiB
constexpr std::size_t kMaxExpandedBytes = std::size_t(1) << 20;  // 1 MiB

// Expands ${NAME} in `s`: graph vars first, then GRAPH_DIR, then the environment. Unknown names are
// reported through `unknown` (and left empty). The result stops short of max_bytes: then *cut is set (when
// given) and the text so far is returned.
std::string substitute(const std::string &s, const std::map<std::string, std::string> &vars,
                       std::vector<std::string> *unknown = nullptr, std::size_t max_bytes = kMaxExpandedBytes,
                       bool *cut = nullptr);

}  // namespace attitude
