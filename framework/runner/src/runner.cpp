// run_graph: select the recordings, read them, run the jobs, hand the results to the sinks. Each step is a
// file of its own (run_state.hpp lists them).
#include <algorithm>
#include <attitude/io/table_writer.hpp>
#include <attitude/report/report.hpp>
#include <attitude/experiment/provenance.hpp>
#include <attitude/runner/runner.hpp>
#include <filesystem>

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
  for (const auto &j : sum.jobs)
    if (!j.ok && sum.recordings[j.recording_index].ok && j.error.rfind("not run:", 0) != 0)
      sum.problems.push_back("job failed: filter '" + j.filter_label + "' on '" + j.recording + "': " + j.error);
  if (sum.interrupted)
    sum.problems.push_back("interrupted: " + std::to_string(not_run) + " of " + std::to_string(run.jobs.size()) +
                           " jobs did not run; rerun with --resume to finish");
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
  sum.filters = filter_provenance(g);
  sum.shard = opt.shard;
  sum.shards = std::max<std::size_t>(1, opt.shards);
  sink_run = {out_dir, sum.shard, sum.shards};
  offset_removal =
      std::any_of(g.sinks.begin(), g.sinks.end(), [](const SinkSpec &s) { return s.sink->wants_offset_removed(); });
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
  // 3. Which recordings this shard reads. They are read when their first job starts and released after
  //    their last one, so that memory follows the jobs in flight, not the number of recordings.
  const std::vector<uint8_t> needed = recordings_needed(run);
  RecordingPool pool(run.items.size(), [&](std::size_t i) { return load_recording(run, i); });
  // 4. Run what a previous run did not finish.
  sum.jobs.resize(run.jobs.size());
  const std::vector<uint8_t> done = resume_jobs(run);
  const std::vector<uint8_t> ran = run_jobs(run, pool, needed, done);
  collect_problems(run, done, ran);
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
