// One job in this process: a plugin instance of its own over the recording's samples, scored against the
// ground truth, handed to the sinks.
#include <attitude/core/error.hpp>
#include <attitude/core/metrics.hpp>
#include <attitude/hosting/filter_instance.hpp>
#include <attitude/hosting/gate.hpp>
#include <chrono>

#include "run_state.hpp"

namespace attitude {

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
    std::vector<att_output> outs;
    const auto t0 = std::chrono::steady_clock::now();
    FilterInstance::RunStatus st;
    if (f.gated) {
      GateOptions gate = f.gate.options;
      if (!(gate.reference_norm_uT > 0) && r.has_reference) gate.reference_norm_uT = r.mag_ref.norm();
      st = run_gated(inst, r.samples, outs, gate, r.step_s, run.opt.job_timeout_s);
    } else {
      st = inst.run(r.samples, outs, run.opt.block, run.opt.job_timeout_s);
    }
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!st.ok) throw Error(st.message);
    std::vector<Quat> est = estimates(r, outs);
    if (r.has_truth()) {
      res.scores = score(est, r.truth, r.score_mask, r.truth_norm);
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
