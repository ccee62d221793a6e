// The output folder of a run, checked before any job runs: a run whose results cannot be written fails at
// once instead of after its last job.
#pragma once

#include <attitude/experiment/graph.hpp>
#include <string>
#include <vector>

namespace attitude {

// Creates `out_dir` (with its parents) and checks that a file can be created in it, and that every sink of
// `g` writes inside it (an absolute `out` / `dir`, or one climbing out with "..", is refused). Returns the
// problems, one line each naming the folder or the sink's file:line:col; empty if the run can write.
// Leaves nothing behind but the folder (the probe file is removed).
std::vector<std::string> check_output_dir(const Graph &g, const std::string &out_dir);

}  // namespace attitude
