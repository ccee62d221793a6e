// Running the jobs: a few recordings at a time, each job in this process on the worker threads, or each in
// a child process of its own.
#include <algorithm>
#include <attitude/hosting/isolate.hpp>
#include <thread>

#include "run_state.hpp"

namespace attitude {
namespace {

struct Schedule {
  Run &run;
  RecordingPool &pool;
  Progress progress;
  std::vector<uint8_t> ran;
  bool interrupted() const { return run.opt.interrupt && run.opt.interrupt->load(); }
};

void run_in_process(Schedule &s, const std::vector<std::size_t> &ks) {
  Run &run = s.run;
  parallel_for(ks.size(), run.threads, [&](std::size_t n) {
    const std::size_t k = ks[n];
    if (s.interrupted()) {
      s.pool.release(run.jobs[k].item);
      return;
    }
    std::vector<std::string> files;
    execute_job(run, s.pool, run.jobs[k], run.sum.jobs[k], files);
    s.pool.release(run.jobs[k].item);
    s.ran[k] = 1;
    commit_job(run, k, files);
    std::lock_guard<std::mutex> lock(run.mutex);
    run.sum.files.insert(run.sum.files.end(), files.begin(), files.end());
    s.progress.step();
  });
}

// Each job in a child process (forked from this single thread: no other thread runs here), so that a
// plugin that crashes, aborts or hangs costs only its own job. The chunk's recordings are read before the
// children are forked (they inherit them).
void run_isolated(Schedule &s, IsolatedPool &children, const std::vector<std::size_t> &ks) {
  Run &run = s.run;
  const auto &jobs = run.jobs;
  children.run(
      ks.size(),
      [&](std::size_t n) {
        if (!s.interrupted()) return true;
        s.pool.release(jobs[ks[n]].item);
        return false;
      },
      [&](std::size_t n, std::string &payload) {
        JobResult r;
        std::vector<std::string> files;
        execute_job(run, s.pool, jobs[ks[n]], r, files);
        payload = job_to_json(r, files);
      },
      [&](std::size_t n, const IsolatedPool::Outcome &o) {
        const std::size_t k = ks[n];
        s.pool.release(jobs[k].item);
        JobResult &res = run.sum.jobs[k];
        s.ran[k] = 1;
        std::vector<std::string> files;
        if (o.completed) {
          try {
            res = job_from_json(o.payload, files);
            run.sum.files.insert(run.sum.files.end(), files.begin(), files.end());
          } catch (const std::exception &e) {
            res.ok = false;
            res.error = std::string("the job's child process sent an unreadable result: ") + e.what();
          }
        } else {
          describe_job(run, jobs[k], res);
          const RecordingSummary &rs = run.sum.recordings[jobs[k].item];
          res.samples = rs.ok ? rs.samples : 0;
          res.ok = false;
          res.error = std::string(run.g.filters[jobs[k].filter_index].entry.desc->id) + ": " + o.failure;
        }
        commit_job(run, k, files);
        s.progress.step();
      });
}

// The chunk's jobs whose stored result is reused (--resume): taken from the journal, their recording
// released; the others are returned.
std::vector<std::size_t> reuse_stored(Schedule &s, const std::vector<std::size_t> &ks, std::vector<uint8_t> &reused) {
  Run &run = s.run;
  std::vector<std::size_t> rest;
  for (const std::size_t k : ks) {
    std::vector<std::string> files;
    if (!reuse_stored_job(run, k, files)) {
      rest.push_back(k);
      continue;
    }
    reused[k] = 1;
    s.pool.release(run.jobs[k].item);
    s.progress.skip();
    run.sum.files.insert(run.sum.files.end(), files.begin(), files.end());
  }
  return rest;
}

}  // namespace

JobsDone run_jobs(Run &run, RecordingPool &pool, const std::vector<uint8_t> &needed) {
  const auto &jobs = run.jobs;
  Schedule s{run, pool, Progress(jobs.size(), run.opt.log), std::vector<uint8_t>(jobs.size(), 0)};
  std::vector<uint8_t> reused(jobs.size(), 0);
  // Jobs run a few recordings at a time: a chunk's recordings are read in parallel, its jobs run on the pool,
  // and each recording is released after its last job. Memory holds about `chunk` recordings, whatever their
  // number; reading stays parallel.
  std::vector<std::size_t> order(jobs.size());
  for (std::size_t k = 0; k < jobs.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return jobs[a].item < jobs[b].item; });
  for (std::size_t k = 0; k < jobs.size(); ++k) pool.expect(jobs[k].item);
  // Recordings no job reads (the statistics of every recording on shard 0): read, summarised, released.
  {
    std::vector<std::size_t> only_stats;
    for (std::size_t i = 0; i < run.items.size(); ++i)
      if (needed[i] && !pool.expected(i)) only_stats.push_back(i);
    parallel_for(only_stats.size(), run.threads, [&](std::size_t n) {
      pool.expect(only_stats[n]);
      pool.acquire(only_stats[n]);
      pool.release(only_stats[n]);
    });
  }
  const unsigned workers = run.threads ? run.threads : std::max(1u, std::thread::hardware_concurrency());
  const std::size_t chunk = std::max<std::size_t>(2, 2 * static_cast<std::size_t>(workers));
  IsolatedPool children(workers, run.opt.job_timeout_s);
  for (std::size_t begin = 0; begin < order.size();) {
    // The next chunk: the jobs of the next `chunk` recordings.
    std::vector<std::size_t> ks, chunk_items;
    std::size_t end = begin;
    for (; end < order.size(); ++end) {
      const std::size_t item = jobs[order[end]].item;
      if (chunk_items.empty() || chunk_items.back() != item) {
        if (chunk_items.size() == chunk) break;
        chunk_items.push_back(item);
      }
      ks.push_back(order[end]);
    }
    begin = end;
    if (ks.empty()) continue;
    parallel_for(chunk_items.size(), run.threads, [&](std::size_t n) {
      if (pool.expected(chunk_items[n]) && !s.interrupted()) pool.acquire(chunk_items[n]);
    });
    ks = reuse_stored(s, ks, reused);
    if (ks.empty()) continue;
    if (run.opt.isolate)
      run_isolated(s, children, ks);
    else
      run_in_process(s, ks);
  }
  return {std::move(s.ran), std::move(reused)};
}

}  // namespace attitude
