// Fuzz target: run.json reading (read_run_json, framework/experiment/src/results.cpp), the file `attitude merge` and
// `attitude report` read back. What was read is written again (run_to_json) and re-read: a run the reader
// accepted must come back from its own serialisation (no error, the same fields and counts), else the
// target fails. The same text also goes through job_from_json (how an isolated job reports to the runner).
// Seeds: corpus/run_json/ (run.json files of the project's own test runs on synthetic recordings).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/experiment/results.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  static const std::string path = attitude_fuzz::temp_dir().file("run.json");
  static const std::string again = attitude_fuzz::temp_dir().file("again.json");
  const std::string text = attitude_fuzz::as_string(data, size);
  attitude_fuzz::write_file(path, text);
  attitude::RunSummary s;
  bool accepted = false;
  try {
    s = attitude::read_run_json(path);
    accepted = true;
  } catch (const attitude::Error &) {
  }
  if (accepted) {
    attitude_fuzz::write_file(again, attitude::run_to_json(s));
    const attitude::RunSummary t = attitude::read_run_json(again);  // an Error here escapes: a finding
    if (t.recordings.size() != s.recordings.size() || t.jobs.size() != s.jobs.size() ||
        t.problems.size() != s.problems.size() || t.experiment != s.experiment || t.graph_hash != s.graph_hash ||
        t.jobs_total != s.jobs_total || t.shard != s.shard || t.shards != s.shards ||
        t.attitude_revision != s.attitude_revision || t.filters.size() != s.filters.size())
      std::abort();
    for (std::size_t i = 0; i < s.recordings.size(); ++i)
      if (!(t.recordings[i].files == s.recordings[i].files)) std::abort();
    for (std::size_t i = 0; i < s.filters.size(); ++i)
      if (t.filters[i].sha256 != s.filters[i].sha256) std::abort();
  }
  try {
    std::vector<std::string> files;
    (void)attitude::job_from_json(text, files);
  } catch (const attitude::Error &) {
  }
  return 0;
}
