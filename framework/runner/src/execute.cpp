// One job in this process: a plugin instance of its own over the recording's samples, scored against the
// ground truth, handed to the sinks.
#include <attitude/core/error.hpp>
#include <attitude/core/metrics.hpp>
#include <attitude/hosting/filter_instance.hpp>
#include <attitude/hosting/gate.hpp>
#include <chrono>

#include "run_state.hpp"

namespace attitude {
namespace {

// A job's estimates as the filter's outputs come, block by block: scored as they come, and kept only when
// the run needs them whole (offset removal, a sink that writes them); the outputs themselves are never
// kept (docs/streaming.md).
struct JobEstimates {
  JobEstimates(const Recording &rec, bool keep_all) : r(rec), keep(keep_all) {}
  const Recording &r;
  bool keep;
  std::vector<Quat> est, block, truth;
  ScoreSum sum;
  std::size_t next = 0;  // the index of the next sample's estimate

  void add(const att_output *out, std::size_t n) {
    std::vector<Quat> &to = keep ? est : block;
    if (!keep) block.clear();
    const std::size_t first = to.size();
    append_estimates(r, out, n, to);
    if (r.has_truth()) {
      const Quat *g = r.truth.data() + (r.stream ? 0 : next);
      if (r.stream) {  // the block's ground truth, unpacked
        truth.resize(n);
        r.stream->read(next, n, nullptr, truth.data());
        g = truth.data();
      }
      for (std::size_t k = 0; k < n; ++k) sum.add(next + k, to[first + k], g[k], r.score_mask, r.truth_norm);
    }
    next += n;
  }
};

void run_filter(const Run &run, const FilterSpec &f, FilterInstance &inst, const Recording &r, JobEstimates &je,
                JobResult &res) {
  FilterInstance::RunStatus st;
  if (f.gated) {
    GateOptions gate = f.gate.options;
    if (!(gate.reference_norm_uT > 0) && r.has_reference) gate.reference_norm_uT = r.mag_ref.norm();
    std::vector<att_output> outs;
    // The gate runs over the whole recording's vectors: a packed recording is unpacked for it.
    const std::vector<att_sample> unpacked = r.stream ? materialized(r).samples : std::vector<att_sample>();
    const auto t0 = std::chrono::steady_clock::now();
    st = run_gated(inst, r.stream ? unpacked : r.samples, outs, gate, r.step_s, run.opt.job_timeout_s);
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (st.ok) je.add(outs.data(), outs.size());
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    // The job's time is the filter's: the scoring between its blocks is not counted.
    std::chrono::steady_clock::duration scoring{};
    const FilterInstance::OutputBlock each = [&](std::size_t, const att_output *out, std::size_t n) {
      const auto s0 = std::chrono::steady_clock::now();
      je.add(out, n);
      scoring += std::chrono::steady_clock::now() - s0;
    };
    st = r.stream ? inst.run_each(*r.stream, each, run.opt.block, run.opt.job_timeout_s)
                  : inst.run_each(r.samples, each, run.opt.block, run.opt.job_timeout_s);
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0 - scoring).count();
  }
  if (!st.ok) throw Error(st.message);
}

}  // namespace

void execute_job(const Run &run, RecordingPool &pool, const Job &job, JobResult &res, std::vector<std::string> &files) {
  const FilterSpec &f = run.g.filters[job.filter_index];
  describe_job(run, job, res);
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
    JobEstimates je(r, run.keep_estimates);
    if (je.keep) je.est.reserve(r.size());
    run_filter(run, f, inst, r, je, res);
    const std::vector<Quat> &est = je.est;
    if (r.has_truth()) {
      res.scores = je.sum.scores();
      if (run.offset_removal) {
        const Quat off = mean_error(est, r.truth, r.score_mask).conjugate();
        std::vector<Quat> corrected(est.size());
        for (std::size_t i = 0; i < est.size(); ++i) corrected[i] = is_finite(est[i]) ? Quat(off * est[i]) : est[i];
        res.scores_offset_removed = score(corrected, r.truth, r.score_mask, r.truth_norm);
      }
    }
    for (const auto &sink : run.g.sinks) sink.sink->job(r, est, job.label, run.sink_run, files);
    res.ok = true;
  } catch (const std::exception &e) {
    res.ok = false;
    res.error = e.what();
  }
}

}  // namespace attitude
