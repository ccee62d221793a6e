// Running a resolved graph: list the recordings, enumerate the jobs (filter x parameter set x recording,
// in that order), take this shard's slice, read the recordings those jobs need, run the jobs on a thread
// pool (each job owns its plugin instance), score each against the ground truth and feed the sinks.
//
// Nothing is lost: a recording that cannot be read, or a filter that fails on a recording, is reported
// and every other job still runs; output files are written whole (temporary file + rename) or not at all.
#pragma once

#include <attitude/core/metrics.hpp>
#include <attitude/core/recording.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/experiment/sweep.hpp>

#include <atomic>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace attitude {

// What a run tells while it works. The runner prints nothing itself: it hands each message to
// RunOptions::log (the command-line program prints notes and warnings on stderr, progress on a terminal,
// tables on stdout). Called from the thread running the graph, or (progress) from a worker thread, one call
// at a time.
enum class RunMessage {
  note,      // what the run found or decided ("84 of the 126 selected recordings are present under ...")
  warning,   // "<recording>: <what its readers did>" (gaps held, times in file order, ...)
  progress,  // "12/84 jobs, 3.1 s elapsed, ~18.2 s left" (each finished job)
  table,     // a table sink's text rendering, and the best parameter sets of a sweep
};
using RunLog = std::function<void(RunMessage, const std::string &)>;

struct RunOptions {
  std::string output_dir;    // "" = results/<experiment> (a shard: results/<experiment>/shard-K-of-N)
  unsigned threads = 0;      // 0 = the graph's `threads`, else all cores
  std::size_t block = 4096;  // samples per update_batch call
  RunLog log;                // where notes, warnings, progress and tables go (empty: nowhere)
  std::size_t shard = 0, shards = 1;  // run jobs with index % shards == shard
  bool isolate = false;      // each job in a child process: a crashing or hanging plugin fails only its job
  double job_timeout_s = 0;  // > 0: a job running longer fails (isolate: the child is killed; in process: the
                             // run stops at the next block of samples)
  bool resume = false;       // reuse the finished jobs of the output folder's run.json (same graph and shard)
  const std::atomic<bool> *interrupt = nullptr;  // set (e.g. by SIGINT): start no new job; finished ones are kept
  std::size_t max_jobs = kDefaultMaxJobs;        // more jobs (over all shards) and the run is refused (GraphError)
};

// Statistics of a recording's data over its scored samples.
RecordingStats recording_stats(const Recording &r);

// The constant earth-frame rotation that best explains the errors est (x) truth* over the mask (their
// average, Markley's eigenvector method), or identity if there is nothing to average.
Quat mean_error(const std::vector<Quat> &est, const std::vector<Quat> &truth, const std::vector<uint8_t> &mask);

// Runs the graph, writes run.json and the table sinks under the output folder, and returns the summary.
// Throws, before any job runs: GraphError when the graph makes more than options.max_jobs jobs
// (attitude/runner/job_limit.hpp); OutputBusy when another run holds the output folder's lock
// (attitude/io/output_files.hpp).
RunSummary run_graph(const Graph &g, const RunOptions &options);

// Every sink's end of a run (tables, then the report) over its summary: what `run_graph` does once every
// job has run, and `attitude merge` over the merged shards (whose series files stay in `series_roots`).
void finish_run(const Graph &g, RunSummary &s, const std::string &out_dir,
                const std::function<void(const std::string &)> &print = {},
                const std::vector<std::string> &series_roots = {});

// The output folder a run with these options uses.
std::string output_dir_of(const Graph &g, const RunOptions &options);

}  // namespace attitude
