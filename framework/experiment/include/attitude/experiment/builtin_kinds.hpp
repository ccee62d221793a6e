// The options of the built-in input and sink kinds, for the code that needs them beyond the kind itself
// (tests, the report). The kinds themselves are in framework/experiment/src/inputs/ and src/sinks/.
#pragma once

#include <attitude/experiment/kinds.hpp>
#include <attitude/experiment/selection.hpp>
#include <attitude/smartphone/pipeline.hpp>
#include <string>
#include <vector>

namespace attitude {

// {type: broad, paths, fallback}: BROAD .mat files (docs/graph.md).
struct BroadInput : InputConfig {
  std::vector<std::string> paths;     // glob patterns, variables substituted
  std::vector<std::string> fallback;  // used when `paths` match no file
  std::unique_ptr<RecordingList> list(const InputSpec &in, std::vector<std::string> &notes,
                                      std::vector<std::string> &problems) const override;
};

// {type: tyrex, root, manifest, wmm, ...}: the smartphone benchmark's recordings (docs/graph.md).
struct TyrexInput : InputConfig {
  TyrexOptions options;  // root, selection, rate, calibration, ...
  std::unique_ptr<RecordingList> list(const InputSpec &in, std::vector<std::string> &notes,
                                      std::vector<std::string> &problems) const override;
};

// {type: metrics}: the filters' scores, one row per filter and group, and the sweep table.
struct MetricsSink : Sink {
  std::vector<std::string> metrics;    // metric ids (groups such as broad and paper expanded)
  std::string out;                     // base name of the table files (.csv, .md, .json); "" = printed only
  bool print = true;                   // the table's text to the run's log
  std::string group_by = "recording";  // recording | input | motion | device | platform | user |
                                       // mag_perturbation | calibration | dataset
  bool remove_offset = false;          // each job's mean earth-frame error removed before scoring
  bool timing = false;                 // time per sample and its ratio to the fastest filter
  // select: {by, metric}: each filter's parameter set chosen by cross-validation (empty `by` = none); the
  // sink then also writes <out>-selection and <out>-cv (attitude/experiment/selection.hpp).
  SelectionRule select;
  bool wants_offset_removed() const override { return remove_offset; }
  std::vector<std::pair<std::string, std::string>> output_paths() const override { return {{"out", out}}; }
  std::vector<std::string> end_files() const override;  // <out>, -sweep, -selection, -cv, and -offline* of each
  void finish(RunEnd &end) const override;
};

// {type: recording-stats}: statistics of the recordings' own data.
struct RecordingStatsSink : Sink {
  std::vector<std::string> stats;  // statistic ids
  std::string out;                 // as MetricsSink's
  bool print = true;
  std::string group_by = "recording";
  bool reads_every_recording() const override { return true; }
  std::vector<std::pair<std::string, std::string>> output_paths() const override { return {{"out", out}}; }
  std::vector<std::string> end_files() const override;
  void finish(RunEnd &end) const override;
};

// {type: estimates}: each job's estimated quaternions, <dir>/<recording>/<filter>.csv.
struct EstimatesSink : Sink {
  bool wants_estimates() const override { return true; }
  std::string dir = "estimates";        // relative to the output folder
  std::vector<std::string> recordings;  // name patterns (default: all)
  std::vector<std::pair<std::string, std::string>> output_paths() const override { return {{"dir", dir}}; }
  void job(const Recording &r, const std::vector<Quat> &estimates, const std::string &label, const SinkRun &run,
           std::vector<std::string> &files) const override;
};

// {type: series}: each job's errors over time, <dir>/<recording>/<filter>.csv, and the recording's own
// data, <dir>/<recording>/recording.csv (the report's time plots).
struct SeriesSink : Sink {
  bool wants_estimates() const override { return true; }
  std::string dir = "series";
  std::vector<std::string> recordings;
  std::size_t every = 1;  // keep every n-th sample
  std::vector<std::pair<std::string, std::string>> output_paths() const override { return {{"dir", dir}}; }
  void recording(const Recording &r, std::size_t index, const SinkRun &run,
                 std::vector<std::string> &files) const override;
  void job(const Recording &r, const std::vector<Quat> &estimates, const std::string &label, const SinkRun &run,
           std::vector<std::string> &files) const override;
};

// {type: report}: the run as one HTML page (attitude/report/report.hpp), written after the tables.
struct ReportSink : Sink {
  std::string out = "report.html";  // relative to the output folder
  bool after_tables() const override { return true; }
  std::vector<std::pair<std::string, std::string>> output_paths() const override { return {{"out", out}}; }
  std::vector<std::string> end_files() const override { return {out.empty() ? "report.html" : out}; }
  void finish(RunEnd &end) const override;
};

}  // namespace attitude
