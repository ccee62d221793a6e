#include <attitude/core/error.hpp>
#include <attitude/hosting/filter_instance.hpp>
#include <attitude/hosting/gate.hpp>
#include <attitude/hosting/isolate.hpp>
#include <attitude/io/table_writer.hpp>
#include <attitude/report/report.hpp>
#include <attitude/runner/runner.hpp>
#include <attitude/sensors/qsf.hpp>

#include <fnmatch.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <map>
#include <mutex>
#include <thread>

namespace attitude {
namespace {

namespace fs = std::filesystem;

// The parameter combinations of one filter spec: the cartesian product of every parameter's alternatives.
struct ParamSet {
  std::vector<std::pair<const att_param_desc *, std::vector<double>>> values;
  std::vector<std::pair<std::string, std::string>> swept;  // key, label of the swept ones
};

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

// The estimates in the ground truth's frame (output_rotation applied), NaN where there is none.
std::vector<Quat> estimates(const Recording &r, const std::vector<att_output> &outs) {
  std::vector<Quat> est(outs.size());
  const bool rotate = !r.output_rotation.isApprox(Quat::Identity(), 0.0);
  for (std::size_t i = 0; i < outs.size(); ++i) {
    if (!(outs[i].valid & ATT_O_ATTITUDE)) {
      est[i] = nan_quat();
      continue;
    }
    est[i] = rotate ? (r.output_rotation * to_quat(outs[i].q)).normalized() : to_quat(outs[i].q);
  }
  return est;
}

// Progress messages, one per finished job, through the run's log.
class Progress {
 public:
  Progress(std::size_t total, const RunLog &log) : total_(total), log_(log), start_(clock::now()) {}
  void step() {
    const std::size_t d = ++done_;
    if (!log_) return;
    std::lock_guard<std::mutex> lock(m_);
    const double el = std::chrono::duration<double>(clock::now() - start_).count();
    const double eta = d ? el / static_cast<double>(d) * static_cast<double>(total_ - d) : 0.0;
    char buf[128];
    std::snprintf(buf, sizeof buf, "%zu/%zu jobs, %.1f s elapsed, ~%.1f s left", d, total_, el, eta);
    log_(RunMessage::progress, buf);
  }

 private:
  using clock = std::chrono::steady_clock;
  std::size_t total_;
  const RunLog &log_;
  clock::time_point start_;
  std::atomic<std::size_t> done_{0};
  std::mutex m_;
};

template <class Fn>
void parallel_for(std::size_t n, unsigned threads, Fn &&fn) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(n, 1)));
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next++) < n;) fn(i);
  };
  if (threads <= 1) {
    worker();
    return;
  }
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto &t : pool) t.join();
}

// The recordings of a run, each read when first asked for and released once the jobs expected to use it
// have all released it. Thread-safe: a thread asking for a recording another one is reading waits for it.
class RecordingPool {
 public:
  using Loader = std::function<std::shared_ptr<const Recording>(std::size_t)>;
  RecordingPool(std::size_t n, Loader load) : slots_(n), load_(std::move(load)) {}

  // One more job will acquire and release item i (call before any job runs).
  void expect(std::size_t i) { ++slots_[i].expected; }
  bool expected(std::size_t i) const { return slots_[i].expected > 0; }

  // The recording (read on the first call; null if it could not be read).
  std::shared_ptr<const Recording> acquire(std::size_t i) {
    Slot &s = slots_[i];
    std::lock_guard<std::mutex> lock(s.mutex);
    if (!s.read) {
      s.read = true;
      s.recording = load_(i);
    }
    return s.recording;
  }

  // A job expected on item i is finished (or will not run): the last one drops the pool's reference.
  void release(std::size_t i) {
    Slot &s = slots_[i];
    std::lock_guard<std::mutex> lock(s.mutex);
    if (s.expected > 0 && --s.expected == 0) s.recording.reset();
  }

 private:
  struct Slot {
    std::mutex mutex;
    bool read = false;
    std::size_t expected = 0;
    std::shared_ptr<const Recording> recording;
  };
  std::vector<Slot> slots_;
  Loader load_;
};

void apply_detectors(Recording &r, const std::vector<QsfDetector> &detectors) {
  if (detectors.empty() || r.samples.empty()) return;
  double mag_norm = r.has_reference ? r.mag_ref.norm() : 0.0, g = r.has_reference ? r.gravity : 0.0;
  for (const att_sample &s : r.samples) {
    if (!(mag_norm > 0) && (s.valid & ATT_S_MAG)) mag_norm = to_vec(s.mag).norm();
    if (!(g > 0) && (s.valid & ATT_S_ACCEL)) g = to_vec(s.accel).norm();
  }
  apply_qsf(r.samples, detectors, mag_norm, g);
}

std::string fnv1a(const std::string &s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

RecordingStats recording_stats(const Recording &r) {
  RunningStats a, m;
  double t0 = INFINITY, t1 = -INFINITY;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (!r.score_mask.empty() && !r.score_mask[i]) continue;
    const att_sample &s = r.samples[i];
    const double t = static_cast<double>(s.t_ns) * 1e-9;
    t0 = std::min(t0, t);
    t1 = std::max(t1, t);
    if (s.valid & ATT_S_ACCEL) {
      const double n = to_vec(s.accel).norm();
      if (std::isfinite(n)) a.add(n);
    }
    if (s.valid & ATT_S_MAG) {
      const double n = to_vec(s.mag).norm();
      if (std::isfinite(n)) m.add(n);
    }
  }
  RecordingStats st;
  st.n = std::max(a.count(), m.count());
  st.acc_norm_mean = a.mean();
  st.acc_norm_std = a.stddev();
  st.mag_norm_mean = m.mean();
  st.mag_norm_std = m.stddev();
  st.duration_s = t1 >= t0 ? t1 - t0 : 0.0;
  return st;
}

Quat mean_error(const std::vector<Quat> &est, const std::vector<Quat> &truth, const std::vector<uint8_t> &mask) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < est.size() && i < truth.size(); ++i) {
    if ((!mask.empty() && !mask[i]) || !is_finite(est[i]) || !is_finite(truth[i])) continue;
    const Quat e = est[i] * truth[i].conjugate();
    const Eigen::Vector4d v(e.w(), e.x(), e.y(), e.z());
    M += v * v.transpose();
    ++n;
  }
  if (n == 0) return Quat::Identity();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(M);
  const Eigen::Vector4d v = es.eigenvectors().col(3);
  return Quat(v[0], v[1], v[2], v[3]).normalized();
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
  RunSummary sum;
  sum.experiment = g.experiment;
  sum.graph_path = g.path;
  sum.graph_hash = fnv1a(g.text);
  sum.shard = opt.shard;
  sum.shards = std::max<std::size_t>(1, opt.shards);
  const std::string out_dir = output_dir_of(g, opt);
  const unsigned threads = opt.threads ? opt.threads : g.threads;

  // 1. Which recordings (names are known before anything is read, so every shard sees the same list).
  std::vector<std::unique_ptr<RecordingList>> lists;
  std::vector<InputItem> items;
  std::vector<std::string> notices;
  for (const auto &in : g.inputs) {
    lists.push_back(in.config->list(in, notices, sum.problems));
    for (std::size_t i = 0; i < lists.back()->size(); ++i) items.push_back({&in, lists.back().get(), i});
  }
  auto tell = [&](RunMessage kind, const std::string &text) {
    if (opt.log) opt.log(kind, text);
  };
  for (const auto &n : notices) tell(RunMessage::note, n);

  // 2. Jobs: filter x parameter set x recording; this shard's share by index.
  std::vector<std::vector<ParamSet>> sets;
  for (const auto &f : g.filters) sets.push_back(param_sets(f));
  std::vector<Job> jobs;
  std::size_t index = 0;
  for (std::size_t fi = 0; fi < g.filters.size(); ++fi)
    for (std::size_t ps = 0; ps < sets[fi].size(); ++ps)
      for (std::size_t ri = 0; ri < items.size(); ++ri, ++index)
        if (index % sum.shards == sum.shard) jobs.push_back({index, fi, ps, ri, &sets[fi][ps], label(g.filters[fi], sets[fi][ps])});
  sum.jobs_total = index;

  // 3. Which recordings this shard reads: those its jobs (not resumed) need, and with a recording-stats sink,
  //    on shard 0, every one (for its statistics). They are read when their first job starts and released
  //    after their last one, so that memory follows the jobs in flight, not the number of recordings.
  std::vector<uint8_t> needed(items.size(), 0);
  for (const Job &j : jobs) needed[j.item] = 1;
  const bool stats_sink = std::any_of(g.sinks.begin(), g.sinks.end(), [](const SinkSpec &s) { return s.sink->reads_every_recording(); });
  if (stats_sink && sum.shard == 0) std::fill(needed.begin(), needed.end(), 1);  // shard 0 summarises every recording
  sum.recordings.resize(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    sum.recordings[i].name = items[i].name();
    sum.recordings[i].input = items[i].spec->name;
  }
  const SinkRun sink_run{out_dir, sum.shard, sum.shards};
  std::mutex shared_mutex;  // sum.files and sum.problems, written by the loaders and the jobs
  RecordingPool pool(items.size(), [&](std::size_t i) {
    RecordingSummary &rs = sum.recordings[i];
    auto rec = std::make_shared<Recording>();
    try {
      const InputItem &it = items[i];
      *rec = it.list->read(it.index);
      apply_detectors(*rec, it.spec->detectors);
      rs.name = rec->name;
      rs.info = rec->info;
      for (const auto &w : rec->warnings) rs.info["warnings"] += (rs.info["warnings"].empty() ? "" : "; ") + w;
      rs.stats = recording_stats(*rec);
      rs.samples = rec->size();
    } catch (const std::exception &e) {
      rs.ok = false;
      rs.error = e.what();
      return std::shared_ptr<const Recording>();
    }
    for (const auto &sink : g.sinks) {
      std::vector<std::string> files;
      try {
        sink.sink->recording(*rec, i, sink_run, files);
      } catch (const std::exception &e) {
        std::lock_guard<std::mutex> lock(shared_mutex);
        sum.problems.push_back(e.what());
      }
      std::lock_guard<std::mutex> lock(shared_mutex);
      sum.files.insert(sum.files.end(), files.begin(), files.end());
    }
    return std::shared_ptr<const Recording>(std::move(rec));
  });

  // 4. Run.
  const bool offset_removal =
      std::any_of(g.sinks.begin(), g.sinks.end(), [](const SinkSpec &s) { return s.sink->wants_offset_removed(); });
  // One job, in this process: its result and the files it wrote.
  auto execute = [&](const Job &job, JobResult &res, std::vector<std::string> &files) {
    const FilterSpec &f = g.filters[job.filter_index];
    res.index = job.index;
    res.filter_index = job.filter_index;
    res.filter_label = job.label;
    res.param_labels = job.params->swept;
    res.param_set = job.param_set;
    res.recording_index = job.item;
    res.recording = sum.recordings[job.item].name;
    try {
      const std::shared_ptr<const Recording> held = pool.acquire(job.item);
      if (!held) throw Error("the recording could not be read");
      const Recording &r = *held;
      res.samples = r.size();
      FilterInstance inst(f.entry, f.frame, r.rate_hz);
      for (const auto &[desc, values] : job.params->values) inst.set_param(desc->key, values);
      att_init_info init = make_init_info();
      if (r.has_reference) {
        init.valid |= ATT_I_MAG_REF | ATT_I_GRAVITY;
        init.mag_ref = to_att(r.mag_ref);
        init.gravity = r.gravity;
      }
      inst.initialize(&init);
      std::vector<att_output> outs;
      const auto t0 = std::chrono::steady_clock::now();
      FilterInstance::RunStatus st;
      if (f.gated) {
        GateOptions gate = f.gate.options;
        if (!(gate.reference_norm_uT > 0) && r.has_reference) gate.reference_norm_uT = r.mag_ref.norm();
        st = run_gated(inst, r.samples, outs, gate, r.step_s);
      } else {
        st = inst.run(r.samples, outs, opt.block, opt.job_timeout_s);
      }
      res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!st.ok) throw Error(st.message);
      std::vector<Quat> est = estimates(r, outs);
      if (r.has_truth()) {
        res.scores = score(est, r.truth, r.score_mask);
        if (offset_removal) {
          const Quat off = mean_error(est, r.truth, r.score_mask).conjugate();
          std::vector<Quat> corrected(est.size());
          for (std::size_t i = 0; i < est.size(); ++i) corrected[i] = is_finite(est[i]) ? Quat(off * est[i]) : est[i];
          res.scores_offset_removed = score(corrected, r.truth, r.score_mask);
        }
      }
      for (const auto &sink : g.sinks) sink.sink->job(r, est, job.label, sink_run, files);
      res.ok = true;
    } catch (const std::exception &e) {
      res.ok = false;
      res.error = e.what();
    }
  };

  // Resume: the jobs a previous, interrupted run of the same graph and shard finished are kept.
  sum.jobs.resize(jobs.size());
  std::vector<uint8_t> done(jobs.size(), 0);
  if (opt.resume) {
    const std::string prev_path = (fs::path(out_dir) / "run.json").string();
    std::error_code ec;
    if (fs::exists(prev_path, ec)) {
      try {
        const RunSummary prev = read_run_json(prev_path);
        if (prev.graph_hash == sum.graph_hash && prev.shard == sum.shard && prev.shards == sum.shards) {
          std::map<std::size_t, const JobResult *> by_index;
          for (const auto &j : prev.jobs) by_index[j.index] = &j;
          for (std::size_t k = 0; k < jobs.size(); ++k)
            if (auto it = by_index.find(jobs[k].index); it != by_index.end() && it->second->ok) {
              sum.jobs[k] = *it->second;
              done[k] = 1;
            }
        } else {
          tell(RunMessage::note, prev_path + " is from another graph or shard: every job runs again");
        }
      } catch (const std::exception &e) {
        tell(RunMessage::note, "cannot resume from " + prev_path + " (" + e.what() + "): every job runs again");
      }
    }
  }
  std::size_t resumed = 0;
  for (auto d : done) resumed += d;
  if (resumed)
    tell(RunMessage::note, "resuming: " + std::to_string(resumed) + " of " + std::to_string(jobs.size()) + " jobs were done");

  auto interrupted = [&] { return opt.interrupt && opt.interrupt->load(); };
  std::vector<uint8_t> ran(jobs.size(), 0);
  Progress progress(jobs.size() - resumed, opt.log);
  // Jobs run a few recordings at a time: a chunk's recordings are read in parallel, its jobs run on the pool,
  // and each recording is released after its last job. Memory holds about `chunk` recordings, whatever their
  // number; reading stays parallel.
  std::vector<std::size_t> order(jobs.size());
  for (std::size_t k = 0; k < jobs.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return jobs[a].item < jobs[b].item; });
  for (std::size_t k = 0; k < jobs.size(); ++k)
    if (!done[k]) pool.expect(jobs[k].item);
  // Recordings no job reads (the statistics of every recording on shard 0): read, summarised, released.
  {
    std::vector<std::size_t> only_stats;
    for (std::size_t i = 0; i < items.size(); ++i)
      if (needed[i] && !pool.expected(i)) only_stats.push_back(i);
    parallel_for(only_stats.size(), threads, [&](std::size_t n) {
      pool.expect(only_stats[n]);
      pool.acquire(only_stats[n]);
      pool.release(only_stats[n]);
    });
  }
  const unsigned workers = threads ? threads : std::max(1u, std::thread::hardware_concurrency());
  const std::size_t chunk = std::max<std::size_t>(2, 2 * static_cast<std::size_t>(workers));
  auto run_in_process = [&](const std::vector<std::size_t> &ks) {
    parallel_for(ks.size(), threads, [&](std::size_t n) {
      const std::size_t k = ks[n];
      if (interrupted()) {
        pool.release(jobs[k].item);
        return;
      }
      std::vector<std::string> files;
      execute(jobs[k], sum.jobs[k], files);
      pool.release(jobs[k].item);
      ran[k] = 1;
      std::lock_guard<std::mutex> lock(shared_mutex);
      sum.files.insert(sum.files.end(), files.begin(), files.end());
      progress.step();
    });
  };
  // Each job in a child process (forked from this single thread: no other thread runs here), so that a
  // plugin that crashes, aborts or hangs costs only its own job. The chunk's recordings are read before the
  // children are forked (they inherit them).
  IsolatedPool children(workers, opt.job_timeout_s);
  auto run_isolated = [&](const std::vector<std::size_t> &ks) {
    children.run(ks.size(),
             [&](std::size_t n) {
               if (!interrupted()) return true;
               pool.release(jobs[ks[n]].item);
               return false;
             },
             [&](std::size_t n, std::string &payload) {
               JobResult r;
               std::vector<std::string> files;
               execute(jobs[ks[n]], r, files);
               payload = job_to_json(r, files);
             },
             [&](std::size_t n, const IsolatedPool::Outcome &o) {
               const std::size_t k = ks[n];
               pool.release(jobs[k].item);
               JobResult &res = sum.jobs[k];
               ran[k] = 1;
               if (o.completed) {
                 try {
                   std::vector<std::string> files;
                   res = job_from_json(o.payload, files);
                   sum.files.insert(sum.files.end(), files.begin(), files.end());
                 } catch (const std::exception &e) {
                   res.ok = false;
                   res.error = std::string("the job's child process sent an unreadable result: ") + e.what();
                 }
               } else {
                 res.index = jobs[k].index;
                 res.filter_index = jobs[k].filter_index;
                 res.filter_label = jobs[k].label;
                 res.param_labels = jobs[k].params->swept;
                 res.param_set = jobs[k].param_set;
                 res.recording_index = jobs[k].item;
                 res.recording = sum.recordings[jobs[k].item].name;
                 res.samples = sum.recordings[jobs[k].item].ok ? sum.recordings[jobs[k].item].samples : 0;
                 res.ok = false;
                 res.error = std::string(g.filters[jobs[k].filter_index].entry.desc->id) + ": " + o.failure;
               }
               progress.step();
             });
  };
  for (std::size_t begin = 0; begin < order.size();) {
    // The next chunk: the jobs (not resumed) of the next `chunk` recordings.
    std::vector<std::size_t> ks, chunk_items;
    std::size_t end = begin;
    for (; end < order.size(); ++end) {
      const std::size_t item = jobs[order[end]].item;
      if (chunk_items.empty() || chunk_items.back() != item) {
        if (chunk_items.size() == chunk) break;
        chunk_items.push_back(item);
      }
      if (!done[order[end]]) ks.push_back(order[end]);
    }
    begin = end;
    if (ks.empty()) continue;
    parallel_for(chunk_items.size(), threads, [&](std::size_t n) {
      if (pool.expected(chunk_items[n]) && !interrupted()) pool.acquire(chunk_items[n]);
    });
    if (opt.isolate) run_isolated(ks);
    else run_in_process(ks);
  }
  std::size_t not_run = 0;
  for (std::size_t k = 0; k < jobs.size(); ++k)
    if (!done[k] && !ran[k]) {
      ++not_run;
      JobResult &res = sum.jobs[k];
      res.index = jobs[k].index;
      res.filter_index = jobs[k].filter_index;
      res.filter_label = jobs[k].label;
      res.param_labels = jobs[k].params->swept;
      res.param_set = jobs[k].param_set;
      res.recording_index = jobs[k].item;
      res.recording = sum.recordings[jobs[k].item].name;
      res.ok = false;
      res.error = "not run: the run was interrupted";
    }
  sum.interrupted = not_run > 0;
  for (const auto &rs : sum.recordings) {
    if (!rs.ok) sum.problems.push_back("recording skipped: " + rs.error);
    if (auto it = rs.info.find("warnings"); it != rs.info.end()) tell(RunMessage::warning, rs.name + ": " + it->second);
  }
  for (const auto &j : sum.jobs)
    if (!j.ok && sum.recordings[j.recording_index].ok && j.error.rfind("not run:", 0) != 0)
      sum.problems.push_back("job failed: filter '" + j.filter_label + "' on '" + j.recording + "': " + j.error);
  if (sum.interrupted)
    sum.problems.push_back("interrupted: " + std::to_string(not_run) + " of " + std::to_string(jobs.size()) +
                           " jobs did not run; rerun with --resume to finish");

  // 5. run.json, then the tables (from the summary alone, as `attitude merge` does).
  try {
    const std::string path = (fs::path(out_dir) / "run.json").string();
    write_file_atomic(path, run_to_json(sum));
    sum.files.push_back(path);
  } catch (const std::exception &e) {
    sum.problems.push_back(e.what());
  }
  if (sum.shards == 1 && !sum.interrupted)
    finish_run(g, sum, out_dir, [&](const std::string &text) { tell(RunMessage::table, text); });
  std::sort(sum.files.begin(), sum.files.end());
  return sum;
}

}  // namespace attitude
