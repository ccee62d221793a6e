// Resuming: each finished job is committed to the results journal under its identity; with --resume, a job
// whose identity is stored is not run again, its stored result is taken.
#include <set>

#include "job_identity.hpp"
#include "run_state.hpp"

namespace attitude {

void prepare_identities(Run &run) {
  run.recording_ids.assign(run.items.size(), std::string());
  run.filter_ids.assign(run.g.filters.size(), std::string());
  for (std::size_t fi = 0; fi < run.g.filters.size() && fi < run.sum.filters.size(); ++fi) {
    try {
      run.filter_ids[fi] = filter_identity_text(run.g.filters[fi], run.sum.filters[fi]);
    } catch (const std::exception &e) {  // its jobs are not journalled (nor resumed)
      run.tell(RunMessage::warning, "filter '" + run.g.filters[fi].name + "': no identity (" + e.what() +
                                        "): its jobs are not kept in " + kJournalFile);
    }
  }
  run.identities.assign(run.jobs.size(), std::string());
  run.identity_texts.assign(run.jobs.size(), std::string());
}

bool identify_job(Run &run, std::size_t k) {
  const Job &job = run.jobs[k];
  if (!run.identities[k].empty()) return true;
  const std::string &rec = run.recording_ids[job.item];
  const std::string &filter = run.filter_ids[job.filter_index];
  if (rec.empty() || filter.empty()) return false;
  const auto &sets = run.sum.filters[job.filter_index].param_sets;
  static const std::vector<std::pair<std::string, std::string>> none;
  const auto &params = job.param_set < sets.size() ? sets[job.param_set] : none;
  run.identity_texts[k] = job_identity_text(run.sum.attitude_version + " " + run.sum.attitude_revision, rec, filter,
                                            params, run.offset_removal);
  run.identities[k] = identity_hash(run.identity_texts[k]);
  return true;
}

bool reuse_stored_job(Run &run, std::size_t k, std::vector<std::string> &files) {
  if (!run.opt.resume || !run.journal || !identify_job(run, k)) return false;
  std::optional<JournalJob> stored;
  try {
    stored = run.journal->find(run.identities[k]);
  } catch (const std::exception &e) {
    run.tell(RunMessage::warning, std::string("cannot read a stored job: ") + e.what() + "; it runs again");
    return false;
  }
  if (!stored || !stored->result.ok) return false;
  JobResult &res = run.sum.jobs[k];
  res = stored->result;
  describe_job(run, run.jobs[k], res);  // its place in this run's job list
  files = stored->files;
  return true;
}

void commit_job(Run &run, std::size_t k, const std::vector<std::string> &files) {
  if (!run.journal || !identify_job(run, k)) return;
  JournalJob j;
  j.identity = run.identities[k];
  j.identity_text = run.identity_texts[k];
  j.result = run.sum.jobs[k];
  j.files = files;
  const auto &sets = run.sum.filters[run.jobs[k].filter_index].param_sets;
  if (run.jobs[k].param_set < sets.size()) j.params = sets[run.jobs[k].param_set];
  try {
    run.journal->commit(j);
  } catch (const std::exception &e) {
    std::lock_guard<std::mutex> lock(run.mutex);
    run.sum.problems.push_back(std::string("results journal: ") + e.what());
  }
}

void results_from_journal(Run &run) {
  if (!run.journal) return;
  std::set<std::string> mine;
  for (std::size_t k = 0; k < run.jobs.size(); ++k) {
    if (run.identities[k].empty()) continue;
    mine.insert(run.identities[k]);
    try {
      if (std::optional<JournalJob> stored = run.journal->find(run.identities[k])) {
        JobResult res = stored->result;
        describe_job(run, run.jobs[k], res);
        run.sum.jobs[k] = std::move(res);
      }
    } catch (const std::exception &e) {
      run.sum.problems.push_back(std::string("results journal: ") + e.what());
    }
  }
  // A finished run's journal holds its jobs alone; an interrupted one keeps what a later --resume may reuse.
  if (!run.sum.interrupted) {
    try {
      run.journal->retain(mine);
    } catch (const std::exception &e) {
      run.sum.problems.push_back(std::string("results journal: ") + e.what());
    }
  }
}

}  // namespace attitude
