// The recordings and the jobs of a run: what runs where, known before anything is read.
#include "run_state.hpp"

namespace attitude {
namespace {

std::vector<ParamSet> param_sets(const FilterSpec &f) {
  std::vector<ParamSet> sets(1);
  for (const auto &p : f.params) {
    std::vector<ParamSet> next;
    for (const auto &s : sets)
      for (std::size_t a = 0; a < p.alternatives.size(); ++a) {
        ParamSet n = s;
        n.values.emplace_back(p.desc, p.alternatives[a]);
        if (p.alternatives.size() > 1) n.swept.emplace_back(p.key, p.labels[a]);
        next.push_back(std::move(n));
      }
    sets = std::move(next);
  }
  return sets;
}

std::string label(const FilterSpec &f, const ParamSet &s) {
  if (s.swept.empty()) return f.name;
  std::string l = f.name + "[";
  for (std::size_t i = 0; i < s.swept.size(); ++i) l += (i ? "," : "") + s.swept[i].first + "=" + s.swept[i].second;
  return l + "]";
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
  for (const auto &f : g.filters) run.sets.push_back(param_sets(f));
  std::size_t index = 0;
  for (std::size_t fi = 0; fi < g.filters.size(); ++fi)
    for (std::size_t ps = 0; ps < run.sets[fi].size(); ++ps)
      for (std::size_t ri = 0; ri < run.items.size(); ++ri, ++index)
        if (index % run.sum.shards == run.sum.shard)
          run.jobs.push_back({index, fi, ps, ri, &run.sets[fi][ps], label(g.filters[fi], run.sets[fi][ps])});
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

}  // namespace attitude
