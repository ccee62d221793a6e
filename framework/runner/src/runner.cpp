// run_graph: select the recordings, read them, run the jobs, hand the results to the sinks. Each step is a
// file of its own (run_state.hpp lists them).
#include <algorithm>
#include <attitude/io/output_files.hpp>
#include <attitude/io/table_writer.hpp>
#include <attitude/report/report.hpp>
#include <attitude/experiment/provenance.hpp>
#include <attitude/runner/runner.hpp>
#include <filesystem>

#include <memory>

#include "run_state.hpp"

namespace attitude {
namespace {

namespace fs = std::filesystem;

// Jobs that did not run (an interruption) are failed as such; every failure becomes one problem line.
void collect_problems(Run &run, const std::vector<uint8_t> &done, const std::vector<uint8_t> &ran) {
  RunSummary &sum = run.sum;
  std::size_t not_run = 0;
  for (std::size_t k = 0; k < run.jobs.size(); ++k)
    if (!done[k] && !ran[k]) {
      ++not_run;
      JobResult &res = sum.jobs[k];
      describe_job(run, run.jobs[k], res);
      res.ok = false;
      res.error = "not run: the run was interrupted";
    }
  sum.interrupted = not_run > 0;
  for (const auto &rs : sum.recordings) {
    if (!rs.ok) sum.problems.push_back("recording skipped: " + rs.error);
    if (auto it = rs.info.find("warnings"); it != rs.info.end())
      run.tell(RunMessage::warning, rs.name + ": " + it->second);
  }
  for (const std::string &w : unscored_warnings(sum)) run.tell(RunMessage::warning, w);
  for (const auto &j : sum.jobs)
    if (!j.ok && sum.recordings[j.recording_index].ok && j.error.rfind("not run:", 0) != 0)
      sum.problems.push_back("job failed: filter '" + j.filter_label + "' on '" + j.recording + "': " + j.error);
  if (sum.interrupted)
    sum.problems.push_back("interrupted: " + std::to_string(not_run) + " of " + std::to_string(run.jobs.size()) +
                           " jobs did not run; rerun with --resume to finish");
}

// The output folder's journal: kept with --resume, emptied otherwise; the run's header recorded. A journal
// that cannot be resumed from is set aside (a note says so) and the run starts a fresh one.
std::unique_ptr<Journal> open_journal(Run &run) {
  std::unique_ptr<Journal> j;
  try {
    if (run.opt.resume) {
      try {
        j = std::make_unique<Journal>(run.out_dir, true);
        run.tell(RunMessage::note, "resuming from " + j->path() + ": " + std::to_string(j->size()) +
                                       " finished job(s) stored; those whose identity is unchanged are reused");
      } catch (const std::exception &e) {
        run.tell(RunMessage::note, std::string(e.what()) + ": every job runs again");
      }
    }
    if (!j) j = std::make_unique<Journal>(run.out_dir, false);
    j->set_run(journal_run(run.sum));
  } catch (const std::exception &e) {  // the jobs still run; nothing is kept for a resume
    run.sum.problems.push_back(std::string("results journal: ") + e.what());
    j.reset();
  }
  return j;
}

void report_reused(const Run &run, const std::vector<uint8_t> &reused) {
  if (!run.opt.resume) return;
  std::size_t n = 0;
  for (auto r : reused) n += r;
  run.tell(RunMessage::note, "resumed: " + std::to_string(n) + " of " + std::to_string(run.jobs.size()) +
                                 " jobs reused (identity unchanged), " + std::to_string(run.jobs.size() - n) +
                                 " run");
}

}  // namespace

Run::Run(const Graph &graph, const RunOptions &options)
    : g(graph),
      opt(options),
      out_dir(output_dir_of(graph, options)),
      threads(options.threads ? options.threads : graph.threads) {
  sum.experiment = g.experiment;
  sum.graph_path = absolute_path(g.path);
  sum.graph_hash = graph_hash(g);
  sum.graph_text = g.text;
  sum.attitude_version = attitude_version();
  sum.attitude_revision = attitude_revision();
  sum.shard = opt.shard;
  sum.shards = std::max<std::size_t>(1, opt.shards);
  sink_run = {out_dir, sum.shard, sum.shards};
  offset_removal =
      std::any_of(g.sinks.begin(), g.sinks.end(), [](const SinkSpec &s) { return s.sink->wants_offset_removed(); });
  keep_estimates = offset_removal ||
                   std::any_of(g.sinks.begin(), g.sinks.end(), [](const SinkSpec &s) { return s.sink->wants_estimates(); });
}

std::string output_dir_of(const Graph &g, const RunOptions &opt) {
  std::string dir = opt.output_dir.empty() ? (fs::path("results") / g.experiment).string() : opt.output_dir;
  if (opt.shards > 1 && opt.output_dir.empty())
    dir = (fs::path(dir) / ("shard-" + std::to_string(opt.shard) + "-of-" + std::to_string(opt.shards))).string();
  return dir;
}

void finish_run(const Graph &g, RunSummary &s, const std::string &out_dir,
                const std::function<void(const std::string &)> &print, const std::vector<std::string> &series_roots) {
  RunEnd end{g, s, out_dir, print, series_roots};
  end.html_report = [](const RunEnd &e) { return report_html(e); };
  finish_sinks(end);
}

RunSummary run_graph(const Graph &g, const RunOptions &opt) {
  Run run(g, opt);
  RunSummary &sum = run.sum;
  // 1. Which recordings, and 2. which jobs (filter x parameter set x recording, this shard's share).
  list_recordings(run);
  enumerate_jobs(run);
  sum.filters = filter_provenance(g);  // lists every parameter set: after the job limit
  // The results folder is this run's alone from here on; the temporaries a killed run left are removed,
  // and so are the tables and reports an earlier run wrote (written again at the end: an interrupted run
  // leaves none of an earlier run beside its run.json).
  const OutputLock folder_lock(run.out_dir);
  if (const std::size_t n = remove_stale_temporaries(run.out_dir))
    run.tell(RunMessage::note,
             "removed " + std::to_string(n) + " temporary file(s) a killed run left under " + run.out_dir);
  for (const auto &sink : g.sinks)
    for (const std::string &f : sink.sink->end_files()) {
      std::error_code ec;
      fs::remove(fs::path(run.out_dir) / f, ec);
    }
  // 3. Which recordings this shard reads. They are read when their first job starts and released after
  //    their last one, so that memory follows the jobs in flight, not the number of recordings.
  const std::vector<uint8_t> needed = recordings_needed(run);
  RecordingPool pool(run.items.size(), [&](std::size_t i) { return load_recording(run, i); });
  // 4. Run the jobs, each committed to the results journal once finished; with --resume, a job whose
  //    identity the journal holds is taken from it instead.
  sum.jobs.resize(run.jobs.size());
  std::unique_ptr<Journal> journal = open_journal(run);
  run.journal = journal.get();
  prepare_identities(run);
  const JobsDone done = run_jobs(run, pool, needed);
  collect_problems(run, done.reused, done.ran);
  report_reused(run, done.reused);
  results_from_journal(run);  // run.json and the tables are made from the stored jobs
  if (journal) sum.files.push_back(journal->path());
  // 5. run.json, then the sinks' end of the run (from the summary alone, as `attitude merge` does).
  try {
    const std::string path = (fs::path(run.out_dir) / "run.json").string();
    if (sum.shards == 1) sum.selections = selection_records(g, sum);  // a shard holds only some recordings
    write_file_atomic(path, run_to_json(sum));
    sum.files.push_back(path);
  } catch (const std::exception &e) {
    sum.problems.push_back(e.what());
  }
  if (sum.shards == 1 && !sum.interrupted)
    finish_run(g, sum, run.out_dir, [&](const std::string &text) { run.tell(RunMessage::table, text); });
  std::sort(sum.files.begin(), sum.files.end());
  return std::move(sum);
}

}  // namespace attitude
