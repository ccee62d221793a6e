// Sweeps: the parameter sets of a filter spec (the cartesian product of its parameters' alternatives) and
// the number of jobs a graph makes (filter x parameter set x recording), counted before anything is built,
// so that a graph too large to run is refused instead of exhausting memory (docs/graph.md, "Limits").
#pragma once

#include <attitude/experiment/graph.hpp>

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace attitude {

// One combination of a filter spec's parameter values.
struct ParamSet {
  std::vector<std::pair<const att_param_desc *, std::vector<double>>> values;
  std::vector<std::pair<std::string, std::string>> swept;  // key, label of the swept ones
};

// The default limit on the jobs of one run (`attitude run --max-jobs` changes it).
constexpr std::size_t kDefaultMaxJobs = 100000;

// How many parameter sets param_sets(f) makes, saturating at SIZE_MAX (never overflows).
std::size_t param_set_count(const FilterSpec &f);

// Every parameter set of a resolved filter spec, in order (the last parameter varies fastest). Throws
// GraphError when there are more than max_sets (nothing is built then).
std::vector<ParamSet> param_sets(const FilterSpec &f, std::size_t max_sets = kDefaultMaxJobs);

// "madgwick" or "madgwick[beta=0.1,zeta=0]": the filter's name and its swept values.
std::string param_set_label(const FilterSpec &f, const ParamSet &s);

// filter x parameter set x recording over `recordings` recordings, saturating at SIZE_MAX.
std::size_t job_count(const Graph &g, std::size_t recordings);

// Multiplies, saturating at SIZE_MAX.
std::size_t saturating_mul(std::size_t a, std::size_t b);

}  // namespace attitude
