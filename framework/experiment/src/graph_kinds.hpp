// A graph's `inputs` and `sinks` lists, each entry parsed by the kind its `type` names.
#pragma once

#include <attitude/experiment/graph.hpp>

#include "graph_yaml.hpp"

namespace attitude {

void parse_inputs(graph_yaml::Ctx &c, const YAML::Node &n, Graph &g);
void parse_sinks(graph_yaml::Ctx &c, const YAML::Node &n, Graph &g);

}  // namespace attitude
