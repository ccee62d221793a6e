// The recordings and the jobs of a run: what runs where, known before anything is read.
#include <algorithm>
#include <attitude/runner/job_limit.hpp>
#include <map>
#include <thread>

#include "run_state.hpp"

namespace attitude {
namespace {

// Each input's recordings, and the samples of its first one (read to count them; 0 if it cannot be read).
std::vector<InputSize> input_sizes(const Run &run) {
  std::vector<InputSize> sizes;
  for (const auto &in : run.g.inputs) {
    InputSize s;
    s.name = in.name;
    for (const auto &it : run.items) {
      if (it.spec != &in) continue;
      if (s.recordings++ > 0) continue;
      s.first = it.name();
      try {
        s.first_samples = it.list->read(it.index).size();
      } catch (const std::exception &) {
        s.first_samples = 0;
      }
    }
    sizes.push_back(s);
  }
  return sizes;
}

}  // namespace

void list_recordings(Run &run) {
  // Names are known before anything is read, so every shard sees the same list.
  std::vector<std::string> notices;
  for (const auto &in : run.g.inputs) {
    run.lists.push_back(in.config->list(in, notices, run.sum.problems));
    for (std::size_t i = 0; i < run.lists.back()->size(); ++i) run.items.push_back({&in, run.lists.back().get(), i});
  }
  for (const auto &n : notices) run.tell(RunMessage::note, n);
  run.sum.recordings.resize(run.items.size());
  for (std::size_t i = 0; i < run.items.size(); ++i) {
    run.sum.recordings[i].name = run.items[i].name();
    run.sum.recordings[i].input = run.items[i].spec->name;
  }
}

void enumerate_jobs(Run &run) {
  const Graph &g = run.g;
  if (const std::size_t n = job_count(g, run.items.size()); n > run.opt.max_jobs) {
    const unsigned workers = run.threads ? run.threads : std::max(1u, std::thread::hardware_concurrency());
    throw GraphError({job_limit_message(g, input_sizes(run), n, run.opt.max_jobs, workers)});
  }
  for (const auto &f : g.filters) run.sets.push_back(param_sets(f, run.opt.max_jobs));
  std::size_t index = 0;
  for (std::size_t fi = 0; fi < g.filters.size(); ++fi)
    for (std::size_t ps = 0; ps < run.sets[fi].size(); ++ps)
      for (std::size_t ri = 0; ri < run.items.size(); ++ri, ++index)
        if (index % run.sum.shards == run.sum.shard)
          run.jobs.push_back({index, fi, ps, ri, &run.sets[fi][ps], param_set_label(g.filters[fi], run.sets[fi][ps])});
  run.sum.jobs_total = index;
}

void describe_job(const Run &run, const Job &job, JobResult &res) {
  res.index = job.index;
  res.filter_index = job.filter_index;
  res.filter_label = job.label;
  res.param_labels = job.params->swept;
  res.param_set = job.param_set;
  res.recording_index = job.item;
  res.recording = run.sum.recordings[job.item].name;
}

std::vector<std::string> unscored_warnings(const RunSummary &sum) {
  std::vector<std::string> labels, out;
  std::map<std::string, std::vector<std::string>> recordings;
  std::map<std::string, std::size_t> ran;
  for (const auto &j : sum.jobs) {
    if (!j.ok) continue;
    if (!ran.count(j.filter_label)) labels.push_back(j.filter_label);
    ++ran[j.filter_label];
    if (j.scores.n == 0) recordings[j.filter_label].push_back(j.recording);
  }
  for (const auto &l : labels) {
    const auto it = recordings.find(l);
    if (it == recordings.end()) continue;
    const auto &r = it->second;
    std::string names;
    for (std::size_t k = 0; k < r.size() && k < 3; ++k) names += (k ? ", " : "") + r[k];
    if (r.size() > 3) names += ", ...";
    out.push_back("filter '" + l + "': nothing to score on " + std::to_string(r.size()) + " of " +
                  std::to_string(ran[l]) + " recording(s) (" + names +
                  "): no scored sample has both an estimate and finite ground truth; " +
                  "not scored (null in run.json)");
  }
  return out;
}

}  // namespace attitude
