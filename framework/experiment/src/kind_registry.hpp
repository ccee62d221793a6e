// The registry of input and sink kinds (attitude/experiment/kinds.hpp): what each kind registers.
#pragma once

#include <attitude/experiment/graph.hpp>
#include <memory>
#include <string>
#include <vector>

#include "graph_yaml.hpp"

namespace attitude {

struct InputKind {
  std::string type;               // the `type` that selects it
  std::vector<std::string> keys;  // its own keys, besides name, type and detectors
  // Parses the entry `e` (its keys already checked; `field` is "inputs[i]"); reports problems to `c`.
  std::shared_ptr<const InputConfig> (*parse)(graph_yaml::Ctx &c, const YAML::Node &e, const std::string &field);
  // The properties its recordings carry in Recording::info that folds and groups may name (besides
  // recording and input).
  std::vector<std::string> properties;
};

struct SinkKind {
  std::string type;
  std::vector<std::string> keys;  // every key it accepts, "type" first
  // Parses the entry `e` (its keys already checked; `field` is "sinks[i]"); reports problems to `c`.
  std::shared_ptr<const Sink> (*parse)(graph_yaml::Ctx &c, const YAML::Node &e, const std::string &field);
};

// The registered kinds, in registration order (src/kinds.cpp).
const std::vector<InputKind> &input_kinds();
const InputKind *find_input_kind(const std::string &type);
const std::vector<SinkKind> &sink_kinds();
const SinkKind *find_sink_kind(const std::string &type);

}  // namespace attitude
