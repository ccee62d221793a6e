// Cross-validated choice of a filter's parameters: how well a parameter set chosen on some recordings does on
// recordings it was not chosen on.
//
// A sweep gives each filter several parameter sets, each scored on every recording. The in-sample choice
// (BROAD's trial-agnostic good parameters, TAGP) is the set with the lowest mean over all recordings; it is
// scored on the recordings it was chosen on. Cross-validation splits the recordings into folds by one of
// their properties (user, device, motion, a BROAD group, the recording itself for leave-one-out): for each
// fold it chooses the set with the lowest mean over the other folds' recordings and scores that set on the
// fold. The out-of-fold score is the mean, over every recording, of the score of the set chosen without its
// fold; its gap to the in-sample score is how much the in-sample figure flatters the filter.
//
// Everything here is computed from the jobs' scores (a RunSummary): nothing is run again, and shards merged
// with `attitude merge` give the same selection.
#pragma once

#include <attitude/experiment/results.hpp>
#include <attitude/io/table_writer.hpp>
#include <cstddef>
#include <string>
#include <vector>

namespace attitude {

struct SelectionRule {
  std::string by;                   // the recording property naming the folds: "recording" (leave one out),
                                    // "input", or a property of the recordings (user, device, motion, ...)
  std::string metric = "qad_mean";  // the metric id chosen on (lower is better)
  bool offset_removed = false;      // choose and score on the offset-removed scores
};

// One fold: the set chosen on the other folds and its score on this one.
struct FoldChoice {
  std::string fold;            // the property's value
  std::size_t recordings = 0;  // the fold's recordings scored with the chosen set
  std::size_t param_set = 0;   // chosen on the other folds (JobResult::param_set)
  std::string params;          // its label, "beta=0.1,zeta=0"
  double train = 0.0;          // its mean over the other folds' recordings
  double score = 0.0;          // its mean over this fold's recordings (out of fold)
};

struct FilterSelection {
  std::size_t filter_index = 0;
  std::string filter;
  std::size_t sets = 0;           // parameter sets of the filter in the run
  std::size_t recordings = 0;     // recordings scored
  std::size_t in_sample_set = 0;  // the set with the lowest mean over every recording
  std::string in_sample_params;
  double in_sample = 0.0;         // its mean over every recording
  std::vector<FoldChoice> folds;  // in order of first appearance of the fold's value
  double out_of_fold = 0.0;       // mean over every recording of its fold's score
  std::string problem;            // why there is no selection ("" = there is one)
  double gap() const { return out_of_fold - in_sample; }
  bool ok() const { return problem.empty(); }
};

// The fold of a recording under `by`; throws Error naming the recording, the property and the properties
// the recording has when it lacks it.
std::string fold_of(const RecordingSummary &r, const std::string &by);

// The selection of every filter of the run (filter_names[i] names Graph::filters[i]). The candidates are the
// sets scored on every recording (as the sweep table's best set); ties go to the lower param_set. A filter with
// one parameter set gets that set everywhere (its out-of-fold score equals its in-sample score). Throws Error
// for a metric id that does not exist or a recording without the fold property.
std::vector<FilterSelection> cross_validate(const RunSummary &s, const std::vector<std::string> &filter_names,
                                            const SelectionRule &rule);

// The rule and folds of every metrics sink with a select: (for run.json); a recording without the property
// gives a record with its problem.
struct Graph;
std::vector<SelectionRecord> selection_records(const Graph &g, const RunSummary &s);

// The tables of a selection: per filter, the in-sample set, each fold's chosen set with its training and
// out-of-fold scores, the out-of-fold mean and the gap (`title` prefixes the table's title); and the
// comparison of the filters by their out-of-fold scores only.
Table selection_table(const std::string &title, const std::vector<FilterSelection> &sel, const SelectionRule &rule);
Table selection_comparison_table(const std::string &title, const std::vector<FilterSelection> &sel,
                                 const SelectionRule &rule);

}  // namespace attitude
