// What a run records about what it ran (run.json "attitude_version", "graph_text" and "filters"): the
// program's version, and for each filter of the graph its plugin (id, version, absolute file) and every
// parameter of every parameter set as it was applied, defaults included.
#pragma once

#include <attitude/plugin.h>

#include <attitude/experiment/results.hpp>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace attitude {

struct Graph;

// The project version this library was built as, e.g. "0.1.0".
const char *attitude_version();
// The git revision it was built from, as `git describe --always --dirty` said when it was built (e.g.
// "ac98b35-dirty"); "" when it was not built from a git checkout.
const char *attitude_revision();

// The files that `paths` name, with their sizes: a file as itself, a folder as the regular files directly in
// it (sorted by name); each path absolute, each file once. A path that is neither is left out.
std::vector<InputFile> input_files(const std::vector<std::string> &paths);

// The filters of a resolved graph (resolve_graph), with their parameter sets in the runner's order: the
// cartesian product of the written parameters' alternatives, the first parameter varying slowest.
std::vector<FilterProvenance> filter_provenance(const Graph &g);

// `path` made absolute and normalised, so that run.json names a file from anywhere (as given when empty or
// when that fails).
std::string absolute_path(const std::string &path);

// A parameter value as run.json records it: the shortest decimal text that reads back to the same double
// (integers without a decimal point), an enum's label, true/false, "[a, b, c]" for a vector.
std::string param_value_text(const att_param_desc &d, const std::vector<double> &v);

// JSON of the "filters" array, and back. Errors (Error) name `where` and the filter.
std::string filters_json(const std::vector<FilterProvenance> &filters);
std::vector<FilterProvenance> filters_from(const nlohmann::ordered_json &n, const std::string &where);

}  // namespace attitude
