// Resuming: the jobs a previous, interrupted run of the same graph and shard finished are kept.
#include <filesystem>
#include <map>

#include "run_state.hpp"

namespace attitude {

std::vector<uint8_t> resume_jobs(Run &run) {
  namespace fs = std::filesystem;
  const auto &jobs = run.jobs;
  std::vector<uint8_t> done(jobs.size(), 0);
  if (run.opt.resume) {
    const std::string prev_path = (fs::path(run.out_dir) / "run.json").string();
    std::error_code ec;
    if (fs::exists(prev_path, ec)) {
      try {
        const RunSummary prev = read_run_json(prev_path);
        if (is_legacy_graph_hash(prev.graph_hash)) {
          run.tell(RunMessage::note, prev_path +
                                         " was written by an older attitude (its graph hash is FNV-1a, not SHA-256): "
                                         "every job runs again");
        } else if (prev.graph_hash == run.sum.graph_hash && prev.shard == run.sum.shard &&
                   prev.shards == run.sum.shards) {
          std::map<std::size_t, const JobResult *> by_index;
          for (const auto &j : prev.jobs) by_index[j.index] = &j;
          for (std::size_t k = 0; k < jobs.size(); ++k)
            if (auto it = by_index.find(jobs[k].index); it != by_index.end() && it->second->ok) {
              run.sum.jobs[k] = *it->second;
              done[k] = 1;
            }
        } else {
          run.tell(RunMessage::note, prev_path + " is from another graph or shard: every job runs again");
        }
      } catch (const std::exception &e) {
        run.tell(RunMessage::note, "cannot resume from " + prev_path + " (" + e.what() + "): every job runs again");
      }
    }
  }
  std::size_t resumed = 0;
  for (auto d : done) resumed += d;
  if (resumed)
    run.tell(RunMessage::note,
             "resuming: " + std::to_string(resumed) + " of " + std::to_string(jobs.size()) + " jobs were done");
  return done;
}

}  // namespace attitude
