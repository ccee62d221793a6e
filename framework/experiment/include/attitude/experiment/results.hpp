// What a run produced, and the tables made from it.
//
// A run (or one shard of it) writes <output>/run.json: the experiment, the graph it came from (path and a
// hash of its text), the shard, every recording with its properties and data statistics, and every job
// with its parameters, status, time and scores. The table sinks are computed from that alone, so
// `attitude merge` can rebuild exactly the tables of an unsharded run from the shards' run.json files.
#pragma once

#include <attitude/core/metrics.hpp>

#include <cstdint>
#include <cstdio>
#include <map>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace attitude {

struct Graph;

// A file a recording was read from, as run.json records it.
struct InputFile {
  std::string path;  // absolute
  uint64_t bytes = 0;
  bool operator==(const InputFile &o) const { return path == o.path && bytes == o.bytes; }
};

struct RecordingSummary {
  std::string name;
  std::string input;  // the graph input it came from
  std::vector<InputFile> files;  // what it was read from (empty when it was not read, or in older run files)
  std::map<std::string, std::string> info;
  RecordingStats stats;
  bool ok = true;
  std::string error;
  std::size_t samples = 0;  // of the recording as read (not part of run.json)
};

// One (filter, parameter set, recording) job and its outcome.
struct JobResult {
  std::size_t index = 0;          // in the whole run's job list (the same in every shard)
  std::size_t filter_index = 0;   // into Graph::filters
  std::string filter_label;       // "madgwick" or "madgwick[beta=0.1]"
  std::vector<std::pair<std::string, std::string>> param_labels;  // swept parameters of this set
  std::size_t param_set = 0;      // index of the parameter combination within its filter
  std::size_t recording_index = 0;
  std::string recording;
  bool ok = false;
  std::string error;
  Scores scores;
  Scores scores_offset_removed;   // scored after removing the job's mean earth-frame error
  double seconds = 0;             // wall time of the filter run alone
  std::size_t samples = 0;
};

// A metrics sink's cross-validation rule and its folds, as run.json records them (selection.hpp).
struct SelectionRecord {
  std::string by, metric;
  bool offset_removed = false;
  std::vector<std::pair<std::string, std::vector<std::string>>> folds;  // property value -> its recordings
  std::string problem;                                                  // why there are no folds ("" = fine)
};

// What a graph filter ran (run.json "filters"): enough to rerun it. Each parameter set holds every parameter
// of the filter that is not read-only, in its descriptor's order, as given or as defaulted
// (attitude/experiment/provenance.hpp).
struct FilterProvenance {
  std::string name;     // the graph's label
  std::string plugin;   // the filter id
  std::string version;  // the filter's descriptor version
  std::string file;     // the plugin file, absolute
  std::string sha256;   // of the plugin file ("" when it could not be read, or in older run files)
  std::string frame;    // "enu" or "ned"
  bool gated = false;
  bool non_causal = false;  // ATT_CAP_NON_CAUSAL: scored apart from the causal filters ("non_causal": true)
  std::vector<std::vector<std::pair<std::string, std::string>>> param_sets;  // by JobResult::param_set
};

struct RunSummary {
  std::string experiment;
  std::string graph_path;     // absolute
  std::string graph_hash;     // SHA-256 of the graph file's text (with its bases); FNV-1a in older run files
  std::string graph_text;     // the graph's text (with its bases)
  std::string attitude_version;  // of the program that ran it ("" in a run file written before it was recorded)
  std::string attitude_revision;  // its git revision (`git describe --always --dirty`; "" when not built from git)
  std::vector<FilterProvenance> filters;  // by JobResult::filter_index (empty in older run files)
  std::size_t shard = 0, shards = 1;
  std::size_t jobs_total = 0; // jobs of the whole run, all shards together
  std::vector<RecordingSummary> recordings;
  std::vector<JobResult> jobs;        // this run's jobs, by index
  std::vector<std::string> problems;  // everything that failed, one line each
  std::vector<std::string> files;     // output files written
  bool interrupted = false;           // some jobs did not run (their error says so)
  std::vector<SelectionRecord> selections;  // one per metrics sink with select: (none: not in run.json)
  bool ok() const { return problems.empty(); }
};

// The hash a run records of its graph (RunSummary::graph_hash): SHA-256 of the graph's text (bases merged),
// 64 lowercase hex digits.
std::string graph_hash(const Graph &g);
// SHA-256 of a text, as graph_hash (64 hex digits).
std::string text_hash(const std::string &text);
// The graph hash of a run file written before run.json recorded SHA-256: FNV-1a, 16 hex digits. Such a file's
// graph cannot be checked against a graph of today (resume, merge and report say so).
bool is_legacy_graph_hash(const std::string &hash);

std::string run_to_json(const RunSummary &s);
// Reads a run.json; throws Error naming the file and what is wrong.
RunSummary read_run_json(const std::string &path);

// One job as JSON (with the files it wrote), and back: how an isolated job reports to the runner.
std::string job_to_json(const JobResult &j, const std::vector<std::string> &files);
JobResult job_from_json(const std::string &text, std::vector<std::string> &files);

// Combines shards of one run: same experiment and graph hash, the same shard count, each shard exactly
// once, no job twice, every job present. Throws Error with a clear message otherwise.
RunSummary merge_runs(const std::vector<RunSummary> &shards, const std::vector<std::string> &names);

// Every table sink of the graph, printed to `out` (when the sink prints) and written under out_dir as
// <out>.csv, <out>.md and <out>.json. Appends the files to s.files and write failures to s.problems.
void write_tables(const Graph &g, RunSummary &s, const std::string &out_dir,
                  const std::function<void(const std::string &)> &print = {});

// JSON string quoting (nlohmann-json's serialiser; attitude/core/json.hpp has it with the other JSON helpers).
std::string json_quote(const std::string &s);

}  // namespace attitude
