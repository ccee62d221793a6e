// Inputs and sinks as kinds behind a registry.
//
// A graph's `inputs` and `sinks` entries each name a kind by their `type`. The kinds are registered in one
// place (framework/experiment/src/kinds.cpp); each lives in a file of its own (src/inputs/, src/sinks/).
//   - An input kind parses its YAML into an InputConfig, which lists its recordings (a RecordingList, known
//     before anything is read, so that every shard sees the same list) and reads one of them.
//   - A sink kind parses its YAML into a Sink, which receives each recording read and each finished job,
//     and finishes the run (tables, the report).
// docs/architecture.md says how to add one.
#pragma once

#include <attitude/core/recording.hpp>
#include <attitude/core/rotation.hpp>
#include <attitude/io/table_writer.hpp>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace attitude {

struct Graph;
struct InputSpec;
struct RunSummary;

// The recordings one input designates in a run.
class RecordingList {
 public:
  virtual ~RecordingList() = default;
  virtual std::size_t size() const = 0;
  // The recording's name before it is read (the name it gets once read may be more precise).
  virtual std::string name(std::size_t i) const = 0;
  // Reads recording i; thread-safe (recordings are read in parallel); throws Error naming the file.
  virtual Recording read(std::size_t i) const = 0;
  // The same recording, its samples and ground truth packed where the kind can (Recording::stream: a long
  // recording is never held whole; docs/streaming.md), else read(i).
  virtual Recording read_packed(std::size_t i) const { return read(i); }
};

// An input's own options, as its kind parsed them (InputSpec::config).
class InputConfig {
 public:
  virtual ~InputConfig() = default;
  // The recordings of the input. What makes the list empty goes to `problems` as
  // "<pos>: input '<name>': <why>", what the listing decided to `notes`.
  virtual std::unique_ptr<RecordingList> list(const InputSpec &in, std::vector<std::string> &notes,
                                              std::vector<std::string> &problems) const = 0;
};

// Where a run's sinks write, and which shard of the run this is.
struct SinkRun {
  std::string out_dir;
  std::size_t shard = 0, shards = 1;
};

// A table a sink wrote: its files' path relative to the output folder, without the extension.
struct RunTable {
  std::string name;
  Table table;
};

// The end of a run (or of a merge of shards): what the sinks finish from.
struct RunEnd {
  const Graph &graph;
  RunSummary &summary;  // files written go to summary.files, failures to summary.problems
  std::string out_dir;
  std::function<void(const std::string &)> print;  // a table's text, for the run's log (may be empty)
  std::vector<std::string> series_roots;           // further folders holding series files (a merge's shards)
  std::vector<RunTable> tables = {};               // the tables the sinks wrote so far, in order
  // The run's HTML report page (the report area's; the runner and `attitude merge` set it).
  std::function<std::string(const RunEnd &)> html_report = {};
};

// A sink, as its kind parsed it (SinkSpec::sink). Const: one sink serves every job of the run, from any
// worker thread or (isolated jobs) from a child process.
class Sink {
 public:
  virtual ~Sink() = default;
  // It needs every recording read on shard 0, whether a job of the shard reads it or not (its statistics).
  virtual bool reads_every_recording() const { return false; }
  // It needs each job's scores after removing the job's mean earth-frame error (JobResult::scores_offset_removed).
  virtual bool wants_offset_removed() const { return false; }
  // Recording `index` of the run was read. Files written go to `files`; throws Error on a write failure (a
  // problem of the run, the recording's jobs still run).
  virtual void recording(const Recording &r, std::size_t index, const SinkRun &run,
                         std::vector<std::string> &files) const;
  // It reads the estimates job() is given (a sink that does not is given none: a job then scores its
  // estimates as they come and keeps none, docs/streaming.md).
  virtual bool wants_estimates() const { return false; }
  // A job finished: its estimates in the ground truth's frame (NaN where none; empty unless a sink of the
  // run wants_estimates()), its filter label. Files
  // written go to `files`; throws Error on a write failure (the job fails).
  virtual void job(const Recording &r, const std::vector<Quat> &estimates, const std::string &label, const SinkRun &run,
                   std::vector<std::string> &files) const;
  // Finished after every other sink (it uses what they wrote: the report).
  virtual bool after_tables() const { return false; }
  // The paths it writes under the output folder, with the key that set each ({"out", "scores"}): each
  // must stay inside the folder (checked before any job runs).
  virtual std::vector<std::pair<std::string, std::string>> output_paths() const { return {}; }
  // Every file finish() may write, relative to the output folder, whether or not this run's results make
  // them all: a run removes them before its jobs start, so that an interrupted run leaves none of an earlier
  // run's beside its run.json.
  virtual std::vector<std::string> end_files() const { return {}; }
  // Every job has run (one unsharded, uninterrupted run, or a merge): tables, the report.
  virtual void finish(RunEnd &end) const;
};

// Every sink's finish, in the graph's order, those after_tables() last.
void finish_sinks(RunEnd &end);

// The registered kinds' types, in registration order ("broad", "tyrex"; "metrics", ..., "report").
std::vector<std::string> input_kind_names();
std::vector<std::string> sink_kind_names();

// A recording or filter label as a file name (safe_file_name, attitude/io/output_files.hpp: letters, digits
// and -_.=, kept, anything else '_'; no leading '.'; long names shortened with a hash).
std::string safe_name(std::string s);

}  // namespace attitude
