// One run of a graph as its steps share it (runner.cpp holds run_graph, which calls them in order).
#pragma once

#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/kinds.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/experiment/sweep.hpp>
#include <attitude/runner/journal.hpp>
#include <attitude/runner/runner.hpp>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "job_identity.hpp"
#include "workers.hpp"

namespace attitude {

// One recording to read: recording `index` of an input's list.
struct InputItem {
  const InputSpec *spec;
  const RecordingList *list;
  std::size_t index;
  std::string name() const { return list->name(index); }
};

struct Job {
  std::size_t index, filter_index, param_set, item;
  const ParamSet *params;
  std::string label;
};

struct Run {
  Run(const Graph &graph, const RunOptions &options);
  const Graph &g;
  const RunOptions &opt;
  std::string out_dir;
  unsigned threads = 0;  // 0 = all cores
  RunSummary sum;
  SinkRun sink_run;
  std::vector<std::unique_ptr<RecordingList>> lists;  // one per input
  std::vector<InputItem> items;                       // every recording of the run, in input order
  std::vector<std::vector<ParamSet>> sets;            // per filter
  std::vector<Job> jobs;                              // this shard's
  bool offset_removal = false;                        // a sink wants the scores without the mean error
  bool keep_estimates = false;                        // offset removal or a sink needs each job's estimates
  Journal *journal = nullptr;                         // where each finished job is committed
  FileDigests digests;                                // the input files hashed so far (job identities)
  std::vector<std::string> recording_ids;             // per item: its identity's text once read ("" = not read)
  std::vector<std::string> filter_ids;                // per filter: its identity's text
  std::vector<std::string> identities;                // per job: its identity once its recording is read
  std::vector<std::string> identity_texts;            // per job: what the identity hashes
  std::mutex mutex;                                   // sum.files and sum.problems, written by workers
  void tell(RunMessage kind, const std::string &text) const {
    if (opt.log) opt.log(kind, text);
  }
};

// 1. The recordings of every input, listed (not read), and their summaries' names (jobs.cpp).
void list_recordings(Run &run);
// 2. The jobs, filter x parameter set x recording; this shard's share by index (jobs.cpp). Counted first:
//    a graph making more than opt.max_jobs is refused (GraphError) before any is built.
void enumerate_jobs(Run &run);
// The warnings for the jobs that ran but scored no sample (their scores are null in run.json) (jobs.cpp).
std::vector<std::string> unscored_warnings(const RunSummary &sum);
// A job's result as far as it is known before it runs (jobs.cpp).
void describe_job(const Run &run, const Job &job, JobResult &res);
// 3. Which recordings this shard reads, and reading one: the detectors applied, its summary filled in,
//    the sinks told (read.cpp).
std::vector<uint8_t> recordings_needed(const Run &run);
std::shared_ptr<const Recording> load_recording(Run &run, std::size_t i);
// Resuming (resume.cpp): the filters' identities (after enumerate_jobs); job k's identity once its recording
// is read (false if the recording could not be read); whether a stored job of the same identity is reused
// (then it is in run.sum.jobs[k]); committing a finished job to the journal.
void prepare_identities(Run &run);
bool identify_job(Run &run, std::size_t k);
bool reuse_stored_job(Run &run, std::size_t k, std::vector<std::string> &files);
void commit_job(Run &run, std::size_t k, const std::vector<std::string> &files);
// The stored jobs replace the run's results at the end (what run.json and the tables are made from); a run
// that was not interrupted then drops the stored jobs that are not its own.
void results_from_journal(Run &run);
// 4. One job in this process: its result and the files its sinks wrote (execute.cpp).
void execute_job(const Run &run, RecordingPool &pool, const Job &job, JobResult &res, std::vector<std::string> &files);
// Every job, chunk by chunk, in this process or each in a child, or reused from the journal (schedule.cpp).
struct JobsDone {
  std::vector<uint8_t> ran;     // per job: it ran in this run
  std::vector<uint8_t> reused;  // per job: its stored result was reused (--resume)
};
JobsDone run_jobs(Run &run, RecordingPool &pool, const std::vector<uint8_t> &needed);

// Scoring (score.cpp): the estimates in the ground truth's frame, NaN where there is none; the QSF
// detectors of an input applied to a recording.
std::vector<Quat> estimates(const Recording &r, const std::vector<att_output> &outs);
// The same for outs[0, n), appended to `est` (a run's outputs block by block).
void append_estimates(const Recording &r, const att_output *outs, std::size_t n, std::vector<Quat> &est);
void apply_detectors(Recording &r, const std::vector<QsfDetector> &detectors);

}  // namespace attitude
